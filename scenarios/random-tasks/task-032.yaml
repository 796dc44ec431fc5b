# stacktamp datagen tasks --seed 2024: task 32 (draft 1), a random push-planning task.
# Checked as written: it loads, it is stable when settled (alone and with the robot),
# its goal is false at the start, the head camera sees every object.
name: random-task-032
robot: armar3
seed: 0
table:
  size: [1.2, 1.6, 0.04]
  top_z: 0.85
  pos: [0.75, 0.0]
objects:
- name: purple_box
  shape: box
  size: [0.052, 0.059, 0.067]
  pos: [0.48, 0.211]
  yaw: 1.399
  mass: 0.03
  friction: 0.53
  color: [0.55, 0.3, 0.6, 1.0]
- name: red_cylinder
  shape: cylinder
  size: [0.044, 0.061]
  pos: [0.579, 0.162]
  mass: 0.179
  friction: 0.43
  color: [0.8, 0.15, 0.12, 1.0]
- name: yellow_box
  shape: box
  size: [0.072, 0.157, 0.08]
  pos: [0.595, -0.102]
  yaw: 1.538
  mass: 0.306
  friction: 0.48
  color: [0.95, 0.8, 0.15, 1.0]
- name: brown_box
  shape: box
  size: [0.079, 0.075, 0.096]
  pos: [0.571, -0.229]
  yaw: 0.215
  mass: 0.048
  friction: 0.51
  color: [0.55, 0.35, 0.2, 1.0]
perception: {mode: camera, noise: kinect, support_samples: 100}
task: {domain: push-planning, goal: (on-side brown_box red_cylinder right)}
planner: {samples_per_action: 256, max_replans: 3}
