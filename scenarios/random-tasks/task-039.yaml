# stacktamp datagen tasks --seed 2024: task 39 (draft 1), a random push-planning task.
# Checked as written: it loads, it is stable when settled (alone and with the robot),
# its goal is false at the start, the head camera sees every object.
name: random-task-039
robot: armar3
seed: 0
table:
  size: [1.2, 1.6, 0.04]
  top_z: 0.85
  pos: [0.75, 0.0]
objects:
- name: orange_cylinder
  shape: cylinder
  size: [0.042, 0.101]
  pos: [0.601, -0.063]
  mass: 0.251
  friction: 0.49
  color: [0.95, 0.55, 0.15, 1.0]
- name: brown_box
  shape: box
  size: [0.098, 0.138, 0.105]
  pos: [0.46, -0.186]
  yaw: -0.898
  mass: 0.557
  friction: 0.51
  color: [0.55, 0.35, 0.2, 1.0]
- name: green_box
  shape: box
  size: [0.092, 0.124, 0.113]
  pos: [0.631, -0.237]
  yaw: -0.467
  mass: 0.417
  friction: 0.55
  color: [0.25, 0.6, 0.3, 1.0]
perception: {mode: camera, noise: kinect, support_samples: 100}
task: {domain: push-planning, goal: (on-side brown_box green_box left)}
planner: {samples_per_action: 256, max_replans: 3}
