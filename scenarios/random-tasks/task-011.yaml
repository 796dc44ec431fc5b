# stacktamp datagen tasks --seed 2024: task 11 (draft 1), a random push-planning task.
# Checked as written: it loads, it is stable when settled (alone and with the robot),
# its goal is false at the start, the head camera sees every object.
name: random-task-011
robot: armar6
seed: 0
table:
  size: [1.2, 1.6, 0.04]
  top_z: 0.85
  pos: [0.75, 0.0]
objects:
- name: orange_box
  shape: box
  size: [0.095, 0.094, 0.09]
  pos: [0.541, -0.193]
  yaw: 0.814
  mass: 0.142
  friction: 0.67
  color: [0.95, 0.55, 0.15, 1.0]
- name: red_box
  shape: box
  size: [0.16, 0.153, 0.087]
  pos: [0.661, 0.24]
  yaw: -1.161
  mass: 0.8
  friction: 0.52
  color: [0.8, 0.15, 0.12, 1.0]
- name: blue_cylinder
  shape: cylinder
  size: [0.05, 0.102]
  pos: [0.74, -0.217]
  mass: 0.254
  friction: 0.62
  color: [0.15, 0.4, 0.75, 1.0]
perception: {mode: camera, noise: kinect, support_samples: 100}
task: {domain: push-planning, goal: (on-side red_box blue_cylinder front)}
planner: {samples_per_action: 256, max_replans: 3}
