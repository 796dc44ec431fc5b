# stacktamp datagen tasks --seed 2024: task 8 (draft 1), a random push-planning task.
# Checked as written: it loads, it is stable when settled (alone and with the robot),
# its goal is false at the start, the head camera sees every object.
name: random-task-008
robot: armar3
seed: 0
table:
  size: [1.2, 1.6, 0.04]
  top_z: 0.85
  pos: [0.75, 0.0]
objects:
- name: orange_box
  shape: box
  size: [0.142, 0.122, 0.068]
  pos: [0.619, -0.11]
  yaw: 0.202
  mass: 0.249
  friction: 0.67
  color: [0.95, 0.55, 0.15, 1.0]
- name: red_cylinder
  shape: cylinder
  size: [0.034, 0.108]
  pos: [0.496, 0.056]
  mass: 0.076
  friction: 0.71
  color: [0.8, 0.15, 0.12, 1.0]
- name: yellow_box
  shape: box
  size: [0.16, 0.081, 0.102]
  pos: [0.589, 0.18]
  yaw: -0.477
  mass: 0.611
  friction: 0.53
  color: [0.95, 0.8, 0.15, 1.0]
perception: {mode: camera, noise: kinect, support_samples: 100}
task: {domain: push-planning, goal: (on-side orange_box red_cylinder left)}
planner: {samples_per_action: 256, max_replans: 3}
