# stacktamp datagen tasks --seed 2024: task 9 (draft 1), a random push-planning task.
# Checked as written: it loads, it is stable when settled (alone and with the robot),
# its goal is false at the start, the head camera sees every object.
name: random-task-009
robot: armar3
seed: 0
table:
  size: [1.2, 1.6, 0.04]
  top_z: 0.85
  pos: [0.75, 0.0]
objects:
- name: brown_box
  shape: box
  size: [0.069, 0.085, 0.08]
  pos: [0.488, 0.158]
  yaw: -0.77
  mass: 0.253
  friction: 0.6
  color: [0.55, 0.35, 0.2, 1.0]
- name: red_box
  shape: box
  size: [0.095, 0.129, 0.083]
  pos: [0.484, -0.174]
  yaw: 0.431
  mass: 0.8
  friction: 0.76
  color: [0.8, 0.15, 0.12, 1.0]
- name: blue_cylinder
  shape: cylinder
  size: [0.048, 0.118]
  pos: [0.51, 0.004]
  mass: 0.146
  friction: 0.55
  color: [0.15, 0.4, 0.75, 1.0]
perception: {mode: camera, noise: kinect, support_samples: 100}
task: {domain: push-planning, goal: (on-side brown_box blue_cylinder right)}
planner: {samples_per_action: 256, max_replans: 3}
