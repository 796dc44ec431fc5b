# stacktamp datagen tasks --seed 2024: task 18 (draft 1), a random push-planning task.
# Checked as written: it loads, it is stable when settled (alone and with the robot),
# its goal is false at the start, the head camera sees every object.
name: random-task-018
robot: armar3
seed: 0
table:
  size: [1.2, 1.6, 0.04]
  top_z: 0.85
  pos: [0.75, 0.0]
objects:
- name: yellow_box
  shape: box
  size: [0.061, 0.124, 0.047]
  pos: [0.571, 0.087]
  yaw: 0.535
  mass: 0.472
  friction: 0.4
  color: [0.95, 0.8, 0.15, 1.0]
- name: orange_box
  shape: box
  size: [0.083, 0.109, 0.086]
  pos: [0.49, -0.047]
  yaw: 1.494
  mass: 0.191
  friction: 0.78
  color: [0.95, 0.55, 0.15, 1.0]
- name: green_cylinder
  shape: cylinder
  size: [0.046, 0.113]
  pos: [0.604, -0.165]
  mass: 0.13
  friction: 0.7
  color: [0.25, 0.6, 0.3, 1.0]
- name: red_cylinder
  shape: cylinder
  size: [0.034, 0.069]
  pos: [0.612, -0.041]
  mass: 0.045
  friction: 0.6
  color: [0.8, 0.15, 0.12, 1.0]
perception: {mode: camera, noise: kinect, support_samples: 100}
task: {domain: push-planning, goal: (on-side yellow_box green_cylinder front)}
planner: {samples_per_action: 256, max_replans: 3}
