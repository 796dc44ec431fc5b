# stacktamp datagen tasks --seed 2024: task 37 (draft 1), a random push-planning task.
# Checked as written: it loads, it is stable when settled (alone and with the robot),
# its goal is false at the start, the head camera sees every object.
name: random-task-037
robot: armar6
seed: 0
table:
  size: [1.2, 1.6, 0.04]
  top_z: 0.85
  pos: [0.75, 0.0]
objects:
- name: green_box
  shape: box
  size: [0.136, 0.106, 0.113]
  pos: [0.588, 0.143]
  yaw: 0.434
  mass: 0.509
  friction: 0.64
  color: [0.25, 0.6, 0.3, 1.0]
- name: blue_box
  shape: box
  size: [0.124, 0.087, 0.104]
  pos: [0.745, -0.092]
  yaw: 1.02
  mass: 0.428
  friction: 0.67
  color: [0.15, 0.4, 0.75, 1.0]
- name: brown_box
  shape: box
  size: [0.067, 0.122, 0.1]
  pos: [0.745, 0.207]
  yaw: 0.191
  mass: 0.596
  friction: 0.44
  color: [0.55, 0.35, 0.2, 1.0]
perception: {mode: camera, noise: kinect, support_samples: 100}
task: {domain: push-planning, goal: (on-side brown_box green_box right)}
planner: {samples_per_action: 256, max_replans: 3}
