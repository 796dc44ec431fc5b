# stacktamp datagen tasks --seed 2024: task 47 (draft 1), a random push-planning task.
# Checked as written: it loads, it is stable when settled (alone and with the robot),
# its goal is false at the start, the head camera sees every object.
name: random-task-047
robot: armar6
seed: 0
table:
  size: [1.2, 1.6, 0.04]
  top_z: 0.85
  pos: [0.75, 0.0]
objects:
- name: purple_cylinder
  shape: cylinder
  size: [0.049, 0.086]
  pos: [0.514, 0.271]
  mass: 0.332
  friction: 0.64
  color: [0.55, 0.3, 0.6, 1.0]
- name: red_box
  shape: box
  size: [0.076, 0.154, 0.061]
  pos: [0.666, -0.222]
  yaw: 1.089
  mass: 0.102
  friction: 0.44
  color: [0.8, 0.15, 0.12, 1.0]
- name: brown_box
  shape: box
  size: [0.149, 0.089, 0.101]
  pos: [0.738, 0.13]
  yaw: 0.072
  mass: 0.428
  friction: 0.42
  color: [0.55, 0.35, 0.2, 1.0]
perception: {mode: camera, noise: kinect, support_samples: 100}
task: {domain: push-planning, goal: (on-side red_box purple_cylinder behind)}
planner: {samples_per_action: 256, max_replans: 3}
