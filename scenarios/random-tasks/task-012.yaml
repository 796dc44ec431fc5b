# stacktamp datagen tasks --seed 2024: task 12 (draft 1), a random push-planning task.
# Checked as written: it loads, it is stable when settled (alone and with the robot),
# its goal is false at the start, the head camera sees every object.
name: random-task-012
robot: armar6
seed: 0
table:
  size: [1.2, 1.6, 0.04]
  top_z: 0.85
  pos: [0.75, 0.0]
objects:
- name: purple_box
  shape: box
  size: [0.074, 0.141, 0.088]
  pos: [0.715, -0.167]
  yaw: 1.323
  mass: 0.342
  friction: 0.66
  color: [0.55, 0.3, 0.6, 1.0]
- name: green_box
  shape: box
  size: [0.127, 0.11, 0.118]
  pos: [0.593, 0.004]
  yaw: -0.803
  mass: 0.164
  friction: 0.76
  color: [0.25, 0.6, 0.3, 1.0]
- name: orange_box
  shape: box
  size: [0.141, 0.089, 0.088]
  pos: [0.492, 0.269]
  yaw: 0.394
  mass: 0.46
  friction: 0.52
  color: [0.95, 0.55, 0.15, 1.0]
- name: yellow_box
  shape: box
  size: [0.066, 0.139, 0.087]
  pos: [0.738, 0.155]
  yaw: 0.271
  mass: 0.236
  friction: 0.5
  color: [0.95, 0.8, 0.15, 1.0]
- name: brown_box
  shape: box
  size: [0.096, 0.096, 0.043]
  pos: [0.507, -0.249]
  yaw: -1.153
  mass: 0.467
  friction: 0.4
  color: [0.55, 0.35, 0.2, 1.0]
perception: {mode: camera, noise: kinect, support_samples: 100}
task: {domain: push-planning, goal: (on-side purple_box orange_box right)}
planner: {samples_per_action: 256, max_replans: 3}
