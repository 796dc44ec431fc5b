# stacktamp datagen tasks --seed 2024: task 43 (draft 1), a random push-planning task.
# Checked as written: it loads, it is stable when settled (alone and with the robot),
# its goal is false at the start, the head camera sees every object.
name: random-task-043
robot: armar3
seed: 0
table:
  size: [1.2, 1.6, 0.04]
  top_z: 0.85
  pos: [0.75, 0.0]
objects:
- name: purple_box
  shape: box
  size: [0.11, 0.095, 0.041]
  pos: [0.565, 0.05]
  yaw: 0.83
  mass: 0.186
  friction: 0.41
  color: [0.55, 0.3, 0.6, 1.0]
- name: red_box
  shape: box
  size: [0.083, 0.096, 0.11]
  pos: [0.628, -0.155]
  yaw: 1.414
  mass: 0.175
  friction: 0.79
  color: [0.8, 0.15, 0.12, 1.0]
- name: green_cylinder
  shape: cylinder
  size: [0.035, 0.122]
  pos: [0.454, -0.052]
  mass: 0.072
  friction: 0.64
  color: [0.25, 0.6, 0.3, 1.0]
- name: blue_box
  shape: box
  size: [0.1, 0.123, 0.07]
  pos: [0.504, 0.223]
  yaw: -0.969
  mass: 0.532
  friction: 0.77
  color: [0.15, 0.4, 0.75, 1.0]
perception: {mode: camera, noise: kinect, support_samples: 100}
task: {domain: push-planning, goal: (on-side purple_box red_box front)}
planner: {samples_per_action: 256, max_replans: 3}
