# stacktamp datagen tasks --seed 2024: task 15 (draft 1), a random push-planning task.
# Checked as written: it loads, it is stable when settled (alone and with the robot),
# its goal is false at the start, the head camera sees every object.
name: random-task-015
robot: armar3
seed: 0
table:
  size: [1.2, 1.6, 0.04]
  top_z: 0.85
  pos: [0.75, 0.0]
objects:
- name: yellow_box
  shape: box
  size: [0.156, 0.069, 0.104]
  pos: [0.619, 0.116]
  yaw: 0.623
  mass: 0.425
  friction: 0.61
  color: [0.95, 0.8, 0.15, 1.0]
- name: green_box
  shape: box
  size: [0.074, 0.101, 0.086]
  pos: [0.606, -0.033]
  yaw: -0.762
  mass: 0.061
  friction: 0.46
  color: [0.25, 0.6, 0.3, 1.0]
- name: blue_box
  shape: box
  size: [0.052, 0.123, 0.113]
  pos: [0.516, -0.192]
  yaw: -0.218
  mass: 0.237
  friction: 0.43
  color: [0.15, 0.4, 0.75, 1.0]
- name: orange_cylinder
  shape: cylinder
  size: [0.047, 0.071]
  pos: [0.461, 0.243]
  mass: 0.106
  friction: 0.72
  color: [0.95, 0.55, 0.15, 1.0]
perception: {mode: camera, noise: kinect, support_samples: 100}
task: {domain: push-planning, goal: (on-side blue_box orange_cylinder right)}
planner: {samples_per_action: 256, max_replans: 3}
