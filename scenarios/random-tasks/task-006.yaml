# stacktamp datagen tasks --seed 2024: task 6 (draft 1), a random push-planning task.
# Checked as written: it loads, it is stable when settled (alone and with the robot),
# its goal is false at the start, the head camera sees every object.
name: random-task-006
robot: armar3
seed: 0
table:
  size: [1.2, 1.6, 0.04]
  top_z: 0.85
  pos: [0.75, 0.0]
objects:
- name: red_box
  shape: box
  size: [0.073, 0.125, 0.075]
  pos: [0.5, 0.228]
  yaw: 0.854
  mass: 0.257
  friction: 0.8
  color: [0.8, 0.15, 0.12, 1.0]
- name: blue_box
  shape: box
  size: [0.121, 0.111, 0.111]
  pos: [0.568, -0.002]
  yaw: -0.775
  mass: 0.401
  friction: 0.64
  color: [0.15, 0.4, 0.75, 1.0]
- name: yellow_cylinder
  shape: cylinder
  size: [0.042, 0.062]
  pos: [0.457, -0.237]
  mass: 0.119
  friction: 0.42
  color: [0.95, 0.8, 0.15, 1.0]
- name: brown_box
  shape: box
  size: [0.067, 0.052, 0.048]
  pos: [0.637, 0.211]
  yaw: -1.496
  mass: 0.03
  friction: 0.53
  color: [0.55, 0.35, 0.2, 1.0]
- name: purple_box
  shape: box
  size: [0.11, 0.099, 0.05]
  pos: [0.622, -0.199]
  yaw: 1.153
  mass: 0.163
  friction: 0.41
  color: [0.55, 0.3, 0.6, 1.0]
perception: {mode: camera, noise: kinect, support_samples: 100}
task: {domain: push-planning, goal: (on-side brown_box purple_box front)}
planner: {samples_per_action: 256, max_replans: 3}
