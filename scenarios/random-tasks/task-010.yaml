# stacktamp datagen tasks --seed 2024: task 10 (draft 1), a random push-planning task.
# Checked as written: it loads, it is stable when settled (alone and with the robot),
# its goal is false at the start, the head camera sees every object.
name: random-task-010
robot: armar3
seed: 0
table:
  size: [1.2, 1.6, 0.04]
  top_z: 0.85
  pos: [0.75, 0.0]
objects:
- name: orange_cylinder
  shape: cylinder
  size: [0.04, 0.072]
  pos: [0.562, 0.097]
  mass: 0.045
  friction: 0.5
  color: [0.95, 0.55, 0.15, 1.0]
- name: yellow_cylinder
  shape: cylinder
  size: [0.043, 0.066]
  pos: [0.534, 0.247]
  mass: 0.189
  friction: 0.62
  color: [0.95, 0.8, 0.15, 1.0]
- name: brown_box
  shape: box
  size: [0.106, 0.081, 0.087]
  pos: [0.605, -0.191]
  yaw: 1.093
  mass: 0.8
  friction: 0.69
  color: [0.55, 0.35, 0.2, 1.0]
- name: purple_cylinder
  shape: cylinder
  size: [0.046, 0.12]
  pos: [0.475, -0.186]
  mass: 0.405
  friction: 0.46
  color: [0.55, 0.3, 0.6, 1.0]
perception: {mode: camera, noise: kinect, support_samples: 100}
task: {domain: push-planning, goal: (on-side yellow_cylinder purple_cylinder left)}
planner: {samples_per_action: 256, max_replans: 3}
