# stacktamp datagen tasks --seed 2024: task 36 (draft 1), a random push-planning task.
# Checked as written: it loads, it is stable when settled (alone and with the robot),
# its goal is false at the start, the head camera sees every object.
name: random-task-036
robot: armar6
seed: 0
table:
  size: [1.2, 1.6, 0.04]
  top_z: 0.85
  pos: [0.75, 0.0]
objects:
- name: brown_cylinder
  shape: cylinder
  size: [0.039, 0.102]
  pos: [0.515, 0.187]
  mass: 0.183
  friction: 0.66
  color: [0.55, 0.35, 0.2, 1.0]
- name: orange_cylinder
  shape: cylinder
  size: [0.038, 0.118]
  pos: [0.729, 0.107]
  mass: 0.056
  friction: 0.67
  color: [0.95, 0.55, 0.15, 1.0]
- name: green_box
  shape: box
  size: [0.126, 0.087, 0.111]
  pos: [0.665, -0.202]
  yaw: -0.893
  mass: 0.432
  friction: 0.4
  color: [0.25, 0.6, 0.3, 1.0]
perception: {mode: camera, noise: kinect, support_samples: 100}
task: {domain: push-planning, goal: (on-side brown_cylinder orange_cylinder left)}
planner: {samples_per_action: 256, max_replans: 3}
