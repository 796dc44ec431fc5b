# stacktamp datagen tasks --seed 2024: task 1 (draft 1), a random push-planning task.
# Checked as written: it loads, it is stable when settled (alone and with the robot),
# its goal is false at the start, the head camera sees every object.
name: random-task-001
robot: armar3
seed: 0
table:
  size: [1.2, 1.6, 0.04]
  top_z: 0.85
  pos: [0.75, 0.0]
objects:
- name: yellow_cylinder
  shape: cylinder
  size: [0.049, 0.06]
  pos: [0.551, -0.061]
  mass: 0.208
  friction: 0.76
  color: [0.95, 0.8, 0.15, 1.0]
- name: orange_box
  shape: box
  size: [0.073, 0.118, 0.066]
  pos: [0.588, 0.176]
  yaw: -0.101
  mass: 0.1
  friction: 0.44
  color: [0.95, 0.55, 0.15, 1.0]
- name: red_cylinder
  shape: cylinder
  size: [0.046, 0.087]
  pos: [0.49, -0.176]
  mass: 0.153
  friction: 0.77
  color: [0.8, 0.15, 0.12, 1.0]
perception: {mode: camera, noise: kinect, support_samples: 100}
task: {domain: push-planning, goal: (on-side red_cylinder orange_box front)}
planner: {samples_per_action: 256, max_replans: 3}
