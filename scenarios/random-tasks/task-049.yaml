# stacktamp datagen tasks --seed 2024: task 49 (draft 1), a random push-planning task.
# Checked as written: it loads, it is stable when settled (alone and with the robot),
# its goal is false at the start, the head camera sees every object.
name: random-task-049
robot: armar6
seed: 0
table:
  size: [1.2, 1.6, 0.04]
  top_z: 0.85
  pos: [0.75, 0.0]
objects:
- name: green_box
  shape: box
  size: [0.112, 0.119, 0.059]
  pos: [0.686, 0.105]
  yaw: -1.078
  mass: 0.088
  friction: 0.62
  color: [0.25, 0.6, 0.3, 1.0]
- name: blue_cylinder
  shape: cylinder
  size: [0.041, 0.122]
  pos: [0.549, -0.098]
  mass: 0.206
  friction: 0.47
  color: [0.15, 0.4, 0.75, 1.0]
- name: brown_cylinder
  shape: cylinder
  size: [0.034, 0.124]
  pos: [0.538, 0.151]
  mass: 0.331
  friction: 0.67
  color: [0.55, 0.35, 0.2, 1.0]
perception: {mode: camera, noise: kinect, support_samples: 100}
task: {domain: push-planning, goal: (on-side brown_cylinder green_box right)}
planner: {samples_per_action: 256, max_replans: 3}
