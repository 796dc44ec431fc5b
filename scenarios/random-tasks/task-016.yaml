# stacktamp datagen tasks --seed 2024: task 16 (draft 1), a random push-planning task.
# Checked as written: it loads, it is stable when settled (alone and with the robot),
# its goal is false at the start, the head camera sees every object.
name: random-task-016
robot: armar6
seed: 0
table:
  size: [1.2, 1.6, 0.04]
  top_z: 0.85
  pos: [0.75, 0.0]
objects:
- name: yellow_box
  shape: box
  size: [0.13, 0.156, 0.092]
  pos: [0.566, -0.02]
  yaw: 0.283
  mass: 0.527
  friction: 0.62
  color: [0.95, 0.8, 0.15, 1.0]
- name: purple_cylinder
  shape: cylinder
  size: [0.033, 0.099]
  pos: [0.513, -0.197]
  mass: 0.269
  friction: 0.76
  color: [0.55, 0.3, 0.6, 1.0]
- name: orange_cylinder
  shape: cylinder
  size: [0.031, 0.064]
  pos: [0.731, -0.032]
  mass: 0.03
  friction: 0.56
  color: [0.95, 0.55, 0.15, 1.0]
perception: {mode: camera, noise: kinect, support_samples: 100}
task: {domain: push-planning, goal: (on-side yellow_box orange_cylinder left)}
planner: {samples_per_action: 256, max_replans: 3}
