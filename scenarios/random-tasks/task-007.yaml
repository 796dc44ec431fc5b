# stacktamp datagen tasks --seed 2024: task 7 (draft 1), a random push-planning task.
# Checked as written: it loads, it is stable when settled (alone and with the robot),
# its goal is false at the start, the head camera sees every object.
name: random-task-007
robot: armar6
seed: 0
table:
  size: [1.2, 1.6, 0.04]
  top_z: 0.85
  pos: [0.75, 0.0]
objects:
- name: brown_box
  shape: box
  size: [0.062, 0.14, 0.049]
  pos: [0.538, 0.122]
  yaw: -1.417
  mass: 0.136
  friction: 0.46
  color: [0.55, 0.35, 0.2, 1.0]
- name: yellow_box
  shape: box
  size: [0.091, 0.093, 0.102]
  pos: [0.578, -0.144]
  yaw: 0.275
  mass: 0.11
  friction: 0.55
  color: [0.95, 0.8, 0.15, 1.0]
- name: purple_cylinder
  shape: cylinder
  size: [0.038, 0.073]
  pos: [0.576, -0.018]
  mass: 0.13
  friction: 0.7
  color: [0.55, 0.3, 0.6, 1.0]
perception: {mode: camera, noise: kinect, support_samples: 100}
task: {domain: push-planning, goal: (on-side yellow_box brown_box left)}
planner: {samples_per_action: 256, max_replans: 3}
