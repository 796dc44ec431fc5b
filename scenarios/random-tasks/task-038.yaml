# stacktamp datagen tasks --seed 2024: task 38 (draft 1), a random push-planning task.
# Checked as written: it loads, it is stable when settled (alone and with the robot),
# its goal is false at the start, the head camera sees every object.
name: random-task-038
robot: armar3
seed: 0
table:
  size: [1.2, 1.6, 0.04]
  top_z: 0.85
  pos: [0.75, 0.0]
objects:
- name: brown_box
  shape: box
  size: [0.122, 0.086, 0.066]
  pos: [0.511, 0.088]
  yaw: 0.013
  mass: 0.356
  friction: 0.47
  color: [0.55, 0.35, 0.2, 1.0]
- name: blue_box
  shape: box
  size: [0.061, 0.052, 0.073]
  pos: [0.489, -0.126]
  yaw: -0.779
  mass: 0.154
  friction: 0.56
  color: [0.15, 0.4, 0.75, 1.0]
- name: green_box
  shape: box
  size: [0.147, 0.064, 0.1]
  pos: [0.571, -0.242]
  yaw: 0.153
  mass: 0.281
  friction: 0.59
  color: [0.25, 0.6, 0.3, 1.0]
perception: {mode: camera, noise: kinect, support_samples: 100}
task: {domain: push-planning, goal: (on-side brown_box blue_box right)}
planner: {samples_per_action: 256, max_replans: 3}
