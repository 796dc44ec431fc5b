# stacktamp datagen tasks --seed 2024: task 22 (draft 1), a random push-planning task.
# Checked as written: it loads, it is stable when settled (alone and with the robot),
# its goal is false at the start, the head camera sees every object.
name: random-task-022
robot: armar3
seed: 0
table:
  size: [1.2, 1.6, 0.04]
  top_z: 0.85
  pos: [0.75, 0.0]
objects:
- name: blue_box
  shape: box
  size: [0.088, 0.06, 0.055]
  pos: [0.467, -0.247]
  yaw: -0.681
  mass: 0.062
  friction: 0.76
  color: [0.15, 0.4, 0.75, 1.0]
- name: red_box
  shape: box
  size: [0.07, 0.094, 0.062]
  pos: [0.626, 0.239]
  yaw: 0.975
  mass: 0.073
  friction: 0.44
  color: [0.8, 0.15, 0.12, 1.0]
- name: green_box
  shape: box
  size: [0.065, 0.13, 0.09]
  pos: [0.583, -0.154]
  yaw: -0.443
  mass: 0.107
  friction: 0.58
  color: [0.25, 0.6, 0.3, 1.0]
- name: purple_box
  shape: box
  size: [0.092, 0.109, 0.065]
  pos: [0.524, 0.021]
  yaw: -0.255
  mass: 0.162
  friction: 0.57
  color: [0.55, 0.3, 0.6, 1.0]
perception: {mode: camera, noise: kinect, support_samples: 100}
task: {domain: push-planning, goal: (on-side blue_box red_box front)}
planner: {samples_per_action: 256, max_replans: 3}
