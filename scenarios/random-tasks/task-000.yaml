# stacktamp datagen tasks --seed 2024: task 0 (draft 1), a random push-planning task.
# Checked as written: it loads, it is stable when settled (alone and with the robot),
# its goal is false at the start, the head camera sees every object.
name: random-task-000
robot: armar6
seed: 0
table:
  size: [1.2, 1.6, 0.04]
  top_z: 0.85
  pos: [0.75, 0.0]
objects:
- name: purple_cylinder
  shape: cylinder
  size: [0.037, 0.102]
  pos: [0.636, -0.209]
  mass: 0.271
  friction: 0.58
  color: [0.55, 0.3, 0.6, 1.0]
- name: brown_box
  shape: box
  size: [0.105, 0.118, 0.107]
  pos: [0.722, -0.091]
  yaw: 0.923
  mass: 0.508
  friction: 0.41
  color: [0.55, 0.35, 0.2, 1.0]
- name: red_box
  shape: box
  size: [0.098, 0.126, 0.04]
  pos: [0.557, 0.222]
  yaw: 0.543
  mass: 0.248
  friction: 0.74
  color: [0.8, 0.15, 0.12, 1.0]
- name: yellow_box
  shape: box
  size: [0.099, 0.071, 0.049]
  pos: [0.533, -0.006]
  yaw: 0.684
  mass: 0.117
  friction: 0.59
  color: [0.95, 0.8, 0.15, 1.0]
perception: {mode: camera, noise: kinect, support_samples: 100}
task: {domain: push-planning, goal: (on-side yellow_box purple_cylinder right)}
planner: {samples_per_action: 256, max_replans: 3}
