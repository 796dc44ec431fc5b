# stacktamp datagen tasks --seed 2024: task 40 (draft 1), a random push-planning task.
# Checked as written: it loads, it is stable when settled (alone and with the robot),
# its goal is false at the start, the head camera sees every object.
name: random-task-040
robot: armar6
seed: 0
table:
  size: [1.2, 1.6, 0.04]
  top_z: 0.85
  pos: [0.75, 0.0]
objects:
- name: brown_cylinder
  shape: cylinder
  size: [0.034, 0.128]
  pos: [0.508, 0.072]
  mass: 0.28
  friction: 0.52
  color: [0.55, 0.35, 0.2, 1.0]
- name: yellow_box
  shape: box
  size: [0.158, 0.078, 0.108]
  pos: [0.63, -0.23]
  yaw: -0.9
  mass: 0.255
  friction: 0.53
  color: [0.95, 0.8, 0.15, 1.0]
- name: purple_box
  shape: box
  size: [0.068, 0.075, 0.047]
  pos: [0.482, -0.265]
  yaw: -1.014
  mass: 0.042
  friction: 0.53
  color: [0.55, 0.3, 0.6, 1.0]
perception: {mode: camera, noise: kinect, support_samples: 100}
task: {domain: push-planning, goal: (on-side yellow_box brown_cylinder behind)}
planner: {samples_per_action: 256, max_replans: 3}
