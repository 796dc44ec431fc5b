# stacktamp datagen tasks --seed 2024: task 21 (draft 1), a random push-planning task.
# Checked as written: it loads, it is stable when settled (alone and with the robot),
# its goal is false at the start, the head camera sees every object.
name: random-task-021
robot: armar3
seed: 0
table:
  size: [1.2, 1.6, 0.04]
  top_z: 0.85
  pos: [0.75, 0.0]
objects:
- name: orange_box
  shape: box
  size: [0.112, 0.056, 0.118]
  pos: [0.484, -0.08]
  yaw: 0.283
  mass: 0.376
  friction: 0.53
  color: [0.95, 0.55, 0.15, 1.0]
- name: purple_cylinder
  shape: cylinder
  size: [0.05, 0.078]
  pos: [0.608, 0.192]
  mass: 0.443
  friction: 0.7
  color: [0.55, 0.3, 0.6, 1.0]
- name: green_box
  shape: box
  size: [0.074, 0.064, 0.116]
  pos: [0.482, -0.24]
  yaw: 0.829
  mass: 0.061
  friction: 0.43
  color: [0.25, 0.6, 0.3, 1.0]
- name: red_box
  shape: box
  size: [0.061, 0.082, 0.042]
  pos: [0.456, 0.234]
  yaw: 1.025
  mass: 0.045
  friction: 0.77
  color: [0.8, 0.15, 0.12, 1.0]
- name: brown_cylinder
  shape: cylinder
  size: [0.05, 0.069]
  pos: [0.623, -0.145]
  mass: 0.493
  friction: 0.62
  color: [0.55, 0.35, 0.2, 1.0]
perception: {mode: camera, noise: kinect, support_samples: 100}
task: {domain: push-planning, goal: (on-side green_box red_box right)}
planner: {samples_per_action: 256, max_replans: 3}
