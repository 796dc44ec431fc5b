# stacktamp datagen tasks --seed 2024: task 35 (draft 2), a random push-planning task.
# Checked as written: it loads, it is stable when settled (alone and with the robot),
# its goal is false at the start, the head camera sees every object.
name: random-task-035
robot: armar6
seed: 0
table:
  size: [1.2, 1.6, 0.04]
  top_z: 0.85
  pos: [0.75, 0.0]
objects:
- name: purple_box
  shape: box
  size: [0.136, 0.135, 0.071]
  pos: [0.648, -0.167]
  yaw: -0.077
  mass: 0.727
  friction: 0.47
  color: [0.55, 0.3, 0.6, 1.0]
- name: orange_box
  shape: box
  size: [0.133, 0.159, 0.116]
  pos: [0.517, 0.274]
  yaw: -0.174
  mass: 0.701
  friction: 0.67
  color: [0.95, 0.55, 0.15, 1.0]
- name: red_cylinder
  shape: cylinder
  size: [0.037, 0.114]
  pos: [0.485, 0.125]
  mass: 0.208
  friction: 0.76
  color: [0.8, 0.15, 0.12, 1.0]
- name: green_box
  shape: box
  size: [0.056, 0.076, 0.085]
  pos: [0.516, -0.051]
  yaw: 1.36
  mass: 0.306
  friction: 0.5
  color: [0.25, 0.6, 0.3, 1.0]
- name: yellow_box
  shape: box
  size: [0.142, 0.097, 0.084]
  pos: [0.736, 0.243]
  yaw: -0.424
  mass: 0.206
  friction: 0.45
  color: [0.95, 0.8, 0.15, 1.0]
perception: {mode: camera, noise: kinect, support_samples: 100}
task: {domain: push-planning, goal: (on-side red_cylinder green_box right)}
planner: {samples_per_action: 256, max_replans: 3}
