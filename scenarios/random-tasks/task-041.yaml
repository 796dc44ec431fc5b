# stacktamp datagen tasks --seed 2024: task 41 (draft 1), a random push-planning task.
# Checked as written: it loads, it is stable when settled (alone and with the robot),
# its goal is false at the start, the head camera sees every object.
name: random-task-041
robot: armar6
seed: 0
table:
  size: [1.2, 1.6, 0.04]
  top_z: 0.85
  pos: [0.75, 0.0]
objects:
- name: red_box
  shape: box
  size: [0.096, 0.11, 0.114]
  pos: [0.591, -0.168]
  yaw: -0.777
  mass: 0.174
  friction: 0.71
  color: [0.8, 0.15, 0.12, 1.0]
- name: blue_box
  shape: box
  size: [0.104, 0.124, 0.073]
  pos: [0.689, 0.053]
  yaw: 0.219
  mass: 0.35
  friction: 0.46
  color: [0.15, 0.4, 0.75, 1.0]
- name: brown_box
  shape: box
  size: [0.125, 0.125, 0.06]
  pos: [0.516, 0.107]
  yaw: 0.062
  mass: 0.8
  friction: 0.44
  color: [0.55, 0.35, 0.2, 1.0]
perception: {mode: camera, noise: kinect, support_samples: 100}
task: {domain: push-planning, goal: (on-side brown_box blue_box right)}
planner: {samples_per_action: 256, max_replans: 3}
