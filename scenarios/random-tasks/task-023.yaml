# stacktamp datagen tasks --seed 2024: task 23 (draft 1), a random push-planning task.
# Checked as written: it loads, it is stable when settled (alone and with the robot),
# its goal is false at the start, the head camera sees every object.
name: random-task-023
robot: armar3
seed: 0
table:
  size: [1.2, 1.6, 0.04]
  top_z: 0.85
  pos: [0.75, 0.0]
objects:
- name: red_box
  shape: box
  size: [0.133, 0.111, 0.097]
  pos: [0.597, 0.208]
  yaw: 1.327
  mass: 0.216
  friction: 0.72
  color: [0.8, 0.15, 0.12, 1.0]
- name: orange_cylinder
  shape: cylinder
  size: [0.048, 0.09]
  pos: [0.472, 0.002]
  mass: 0.364
  friction: 0.58
  color: [0.95, 0.55, 0.15, 1.0]
- name: yellow_cylinder
  shape: cylinder
  size: [0.047, 0.063]
  pos: [0.455, -0.163]
  mass: 0.061
  friction: 0.69
  color: [0.95, 0.8, 0.15, 1.0]
perception: {mode: camera, noise: kinect, support_samples: 100}
task: {domain: push-planning, goal: (on-side orange_cylinder yellow_cylinder behind)}
planner: {samples_per_action: 256, max_replans: 3}
