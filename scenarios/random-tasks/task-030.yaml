# stacktamp datagen tasks --seed 2024: task 30 (draft 1), a random push-planning task.
# Checked as written: it loads, it is stable when settled (alone and with the robot),
# its goal is false at the start, the head camera sees every object.
name: random-task-030
robot: armar6
seed: 0
table:
  size: [1.2, 1.6, 0.04]
  top_z: 0.85
  pos: [0.75, 0.0]
objects:
- name: red_box
  shape: box
  size: [0.061, 0.07, 0.116]
  pos: [0.738, -0.085]
  yaw: 1.27
  mass: 0.514
  friction: 0.68
  color: [0.8, 0.15, 0.12, 1.0]
- name: blue_box
  shape: box
  size: [0.066, 0.079, 0.105]
  pos: [0.64, -0.275]
  yaw: -0.236
  mass: 0.049
  friction: 0.66
  color: [0.15, 0.4, 0.75, 1.0]
- name: yellow_box
  shape: box
  size: [0.142, 0.13, 0.044]
  pos: [0.582, 0.099]
  yaw: -0.447
  mass: 0.554
  friction: 0.57
  color: [0.95, 0.8, 0.15, 1.0]
- name: purple_cylinder
  shape: cylinder
  size: [0.04, 0.076]
  pos: [0.533, -0.221]
  mass: 0.037
  friction: 0.61
  color: [0.55, 0.3, 0.6, 1.0]
- name: brown_box
  shape: box
  size: [0.07, 0.136, 0.115]
  pos: [0.562, -0.1]
  yaw: 1.373
  mass: 0.8
  friction: 0.55
  color: [0.55, 0.35, 0.2, 1.0]
perception: {mode: camera, noise: kinect, support_samples: 100}
task: {domain: push-planning, goal: (on-side yellow_box brown_box right)}
planner: {samples_per_action: 256, max_replans: 3}
