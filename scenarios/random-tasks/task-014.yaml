# stacktamp datagen tasks --seed 2024: task 14 (draft 1), a random push-planning task.
# Checked as written: it loads, it is stable when settled (alone and with the robot),
# its goal is false at the start, the head camera sees every object.
name: random-task-014
robot: armar6
seed: 0
table:
  size: [1.2, 1.6, 0.04]
  top_z: 0.85
  pos: [0.75, 0.0]
objects:
- name: blue_box
  shape: box
  size: [0.127, 0.084, 0.098]
  pos: [0.642, 0.193]
  yaw: -0.895
  mass: 0.204
  friction: 0.63
  color: [0.15, 0.4, 0.75, 1.0]
- name: yellow_box
  shape: box
  size: [0.057, 0.051, 0.048]
  pos: [0.489, -0.163]
  yaw: 0.487
  mass: 0.052
  friction: 0.74
  color: [0.95, 0.8, 0.15, 1.0]
- name: brown_box
  shape: box
  size: [0.139, 0.145, 0.044]
  pos: [0.632, -0.11]
  yaw: 1.521
  mass: 0.3
  friction: 0.72
  color: [0.55, 0.35, 0.2, 1.0]
- name: red_cylinder
  shape: cylinder
  size: [0.035, 0.082]
  pos: [0.681, 0.024]
  mass: 0.043
  friction: 0.64
  color: [0.8, 0.15, 0.12, 1.0]
perception: {mode: camera, noise: kinect, support_samples: 100}
task: {domain: push-planning, goal: (on-side red_cylinder yellow_box right)}
planner: {samples_per_action: 256, max_replans: 3}
