# stacktamp datagen tasks --seed 2024: task 4 (draft 1), a random push-planning task.
# Checked as written: it loads, it is stable when settled (alone and with the robot),
# its goal is false at the start, the head camera sees every object.
name: random-task-004
robot: armar6
seed: 0
table:
  size: [1.2, 1.6, 0.04]
  top_z: 0.85
  pos: [0.75, 0.0]
objects:
- name: orange_box
  shape: box
  size: [0.077, 0.07, 0.058]
  pos: [0.744, -0.227]
  yaw: 0.865
  mass: 0.121
  friction: 0.77
  color: [0.95, 0.55, 0.15, 1.0]
- name: brown_box
  shape: box
  size: [0.06, 0.075, 0.097]
  pos: [0.694, 0.241]
  yaw: 0.763
  mass: 0.043
  friction: 0.6
  color: [0.55, 0.35, 0.2, 1.0]
- name: blue_box
  shape: box
  size: [0.059, 0.056, 0.075]
  pos: [0.664, 0.039]
  yaw: 0.036
  mass: 0.493
  friction: 0.53
  color: [0.15, 0.4, 0.75, 1.0]
- name: purple_cylinder
  shape: cylinder
  size: [0.036, 0.074]
  pos: [0.582, 0.268]
  mass: 0.04
  friction: 0.6
  color: [0.55, 0.3, 0.6, 1.0]
- name: green_box
  shape: box
  size: [0.087, 0.119, 0.046]
  pos: [0.496, -0.193]
  yaw: -1.019
  mass: 0.486
  friction: 0.74
  color: [0.25, 0.6, 0.3, 1.0]
perception: {mode: camera, noise: kinect, support_samples: 100}
task: {domain: push-planning, goal: (on-side brown_box blue_box front)}
planner: {samples_per_action: 256, max_replans: 3}
