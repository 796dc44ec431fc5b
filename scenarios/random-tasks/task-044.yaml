# stacktamp datagen tasks --seed 2024: task 44 (draft 1), a random push-planning task.
# Checked as written: it loads, it is stable when settled (alone and with the robot),
# its goal is false at the start, the head camera sees every object.
name: random-task-044
robot: armar3
seed: 0
table:
  size: [1.2, 1.6, 0.04]
  top_z: 0.85
  pos: [0.75, 0.0]
objects:
- name: purple_box
  shape: box
  size: [0.055, 0.144, 0.11]
  pos: [0.612, 0.208]
  yaw: 0.084
  mass: 0.427
  friction: 0.4
  color: [0.55, 0.3, 0.6, 1.0]
- name: orange_box
  shape: box
  size: [0.052, 0.065, 0.093]
  pos: [0.638, 0.027]
  yaw: -0.768
  mass: 0.105
  friction: 0.49
  color: [0.95, 0.55, 0.15, 1.0]
- name: yellow_box
  shape: box
  size: [0.154, 0.136, 0.047]
  pos: [0.618, -0.23]
  yaw: 0.242
  mass: 0.104
  friction: 0.46
  color: [0.95, 0.8, 0.15, 1.0]
- name: red_cylinder
  shape: cylinder
  size: [0.036, 0.073]
  pos: [0.454, -0.2]
  mass: 0.143
  friction: 0.67
  color: [0.8, 0.15, 0.12, 1.0]
- name: brown_box
  shape: box
  size: [0.101, 0.055, 0.064]
  pos: [0.47, 0.049]
  yaw: -1.13
  mass: 0.329
  friction: 0.43
  color: [0.55, 0.35, 0.2, 1.0]
perception: {mode: camera, noise: kinect, support_samples: 100}
task: {domain: push-planning, goal: (on-side brown_box orange_box left)}
planner: {samples_per_action: 256, max_replans: 3}
