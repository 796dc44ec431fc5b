# stacktamp datagen tasks --seed 2024: task 5 (draft 1), a random push-planning task.
# Checked as written: it loads, it is stable when settled (alone and with the robot),
# its goal is false at the start, the head camera sees every object.
name: random-task-005
robot: armar6
seed: 0
table:
  size: [1.2, 1.6, 0.04]
  top_z: 0.85
  pos: [0.75, 0.0]
objects:
- name: green_box
  shape: box
  size: [0.102, 0.119, 0.053]
  pos: [0.547, -0.131]
  yaw: 1.473
  mass: 0.338
  friction: 0.53
  color: [0.25, 0.6, 0.3, 1.0]
- name: yellow_box
  shape: box
  size: [0.072, 0.157, 0.059]
  pos: [0.52, 0.026]
  yaw: 1.02
  mass: 0.713
  friction: 0.42
  color: [0.95, 0.8, 0.15, 1.0]
- name: red_box
  shape: box
  size: [0.076, 0.107, 0.072]
  pos: [0.48, 0.19]
  yaw: 0.04
  mass: 0.326
  friction: 0.7
  color: [0.8, 0.15, 0.12, 1.0]
perception: {mode: camera, noise: kinect, support_samples: 100}
task: {domain: push-planning, goal: (on-side yellow_box red_box behind)}
planner: {samples_per_action: 256, max_replans: 3}
