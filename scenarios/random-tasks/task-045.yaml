# stacktamp datagen tasks --seed 2024: task 45 (draft 1), a random push-planning task.
# Checked as written: it loads, it is stable when settled (alone and with the robot),
# its goal is false at the start, the head camera sees every object.
name: random-task-045
robot: armar6
seed: 0
table:
  size: [1.2, 1.6, 0.04]
  top_z: 0.85
  pos: [0.75, 0.0]
objects:
- name: green_cylinder
  shape: cylinder
  size: [0.046, 0.106]
  pos: [0.559, -0.215]
  mass: 0.067
  friction: 0.61
  color: [0.25, 0.6, 0.3, 1.0]
- name: red_box
  shape: box
  size: [0.132, 0.06, 0.053]
  pos: [0.485, -0.027]
  yaw: 0.951
  mass: 0.122
  friction: 0.76
  color: [0.8, 0.15, 0.12, 1.0]
- name: brown_box
  shape: box
  size: [0.137, 0.14, 0.048]
  pos: [0.636, 0.246]
  yaw: -1.442
  mass: 0.381
  friction: 0.55
  color: [0.55, 0.35, 0.2, 1.0]
perception: {mode: camera, noise: kinect, support_samples: 100}
task: {domain: push-planning, goal: (on-side brown_box green_cylinder left)}
planner: {samples_per_action: 256, max_replans: 3}
