# stacktamp datagen tasks --seed 2024: task 33 (draft 1), a random push-planning task.
# Checked as written: it loads, it is stable when settled (alone and with the robot),
# its goal is false at the start, the head camera sees every object.
name: random-task-033
robot: armar3
seed: 0
table:
  size: [1.2, 1.6, 0.04]
  top_z: 0.85
  pos: [0.75, 0.0]
objects:
- name: yellow_cylinder
  shape: cylinder
  size: [0.031, 0.1]
  pos: [0.488, 0.244]
  mass: 0.096
  friction: 0.68
  color: [0.95, 0.8, 0.15, 1.0]
- name: blue_cylinder
  shape: cylinder
  size: [0.033, 0.123]
  pos: [0.518, -0.109]
  mass: 0.069
  friction: 0.68
  color: [0.15, 0.4, 0.75, 1.0]
- name: green_cylinder
  shape: cylinder
  size: [0.04, 0.12]
  pos: [0.536, -0.243]
  mass: 0.377
  friction: 0.49
  color: [0.25, 0.6, 0.3, 1.0]
perception: {mode: camera, noise: kinect, support_samples: 100}
task: {domain: push-planning, goal: (on-side green_cylinder yellow_cylinder right)}
planner: {samples_per_action: 256, max_replans: 3}
