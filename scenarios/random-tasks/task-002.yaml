# stacktamp datagen tasks --seed 2024: task 2 (draft 1), a random push-planning task.
# Checked as written: it loads, it is stable when settled (alone and with the robot),
# its goal is false at the start, the head camera sees every object.
name: random-task-002
robot: armar6
seed: 0
table:
  size: [1.2, 1.6, 0.04]
  top_z: 0.85
  pos: [0.75, 0.0]
objects:
- name: red_box
  shape: box
  size: [0.114, 0.141, 0.098]
  pos: [0.539, -0.224]
  yaw: 1.303
  mass: 0.8
  friction: 0.58
  color: [0.8, 0.15, 0.12, 1.0]
- name: orange_box
  shape: box
  size: [0.051, 0.134, 0.04]
  pos: [0.565, 0.11]
  yaw: 1.409
  mass: 0.093
  friction: 0.75
  color: [0.95, 0.55, 0.15, 1.0]
- name: yellow_cylinder
  shape: cylinder
  size: [0.032, 0.064]
  pos: [0.494, 0.016]
  mass: 0.106
  friction: 0.53
  color: [0.95, 0.8, 0.15, 1.0]
- name: brown_cylinder
  shape: cylinder
  size: [0.03, 0.064]
  pos: [0.713, 0.261]
  mass: 0.272
  friction: 0.76
  color: [0.55, 0.35, 0.2, 1.0]
- name: green_box
  shape: box
  size: [0.094, 0.078, 0.058]
  pos: [0.687, -0.103]
  yaw: -1.29
  mass: 0.102
  friction: 0.5
  color: [0.25, 0.6, 0.3, 1.0]
perception: {mode: camera, noise: kinect, support_samples: 100}
task: {domain: push-planning, goal: (on-side yellow_cylinder green_box left)}
planner: {samples_per_action: 256, max_replans: 3}
