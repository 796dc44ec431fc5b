# stacktamp datagen tasks --seed 2024: task 20 (draft 1), a random push-planning task.
# Checked as written: it loads, it is stable when settled (alone and with the robot),
# its goal is false at the start, the head camera sees every object.
name: random-task-020
robot: armar3
seed: 0
table:
  size: [1.2, 1.6, 0.04]
  top_z: 0.85
  pos: [0.75, 0.0]
objects:
- name: yellow_cylinder
  shape: cylinder
  size: [0.047, 0.112]
  pos: [0.625, -0.16]
  mass: 0.244
  friction: 0.46
  color: [0.95, 0.8, 0.15, 1.0]
- name: red_box
  shape: box
  size: [0.057, 0.088, 0.097]
  pos: [0.605, 0.181]
  yaw: -1.489
  mass: 0.085
  friction: 0.68
  color: [0.8, 0.15, 0.12, 1.0]
- name: orange_box
  shape: box
  size: [0.072, 0.07, 0.083]
  pos: [0.453, -0.012]
  yaw: 1.031
  mass: 0.34
  friction: 0.66
  color: [0.95, 0.55, 0.15, 1.0]
perception: {mode: camera, noise: kinect, support_samples: 100}
task: {domain: push-planning, goal: (on-side yellow_cylinder orange_box right)}
planner: {samples_per_action: 256, max_replans: 3}
