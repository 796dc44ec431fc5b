# stacktamp datagen tasks --seed 2024: task 46 (draft 1), a random push-planning task.
# Checked as written: it loads, it is stable when settled (alone and with the robot),
# its goal is false at the start, the head camera sees every object.
name: random-task-046
robot: armar6
seed: 0
table:
  size: [1.2, 1.6, 0.04]
  top_z: 0.85
  pos: [0.75, 0.0]
objects:
- name: red_box
  shape: box
  size: [0.07, 0.081, 0.076]
  pos: [0.651, -0.175]
  yaw: 1.557
  mass: 0.22
  friction: 0.57
  color: [0.8, 0.15, 0.12, 1.0]
- name: green_cylinder
  shape: cylinder
  size: [0.041, 0.123]
  pos: [0.618, 0.096]
  mass: 0.493
  friction: 0.56
  color: [0.25, 0.6, 0.3, 1.0]
- name: orange_box
  shape: box
  size: [0.051, 0.129, 0.049]
  pos: [0.74, 0.175]
  yaw: 0.397
  mass: 0.038
  friction: 0.59
  color: [0.95, 0.55, 0.15, 1.0]
- name: purple_cylinder
  shape: cylinder
  size: [0.04, 0.099]
  pos: [0.59, 0.229]
  mass: 0.138
  friction: 0.45
  color: [0.55, 0.3, 0.6, 1.0]
- name: yellow_box
  shape: box
  size: [0.157, 0.123, 0.045]
  pos: [0.489, -0.196]
  yaw: 0.292
  mass: 0.29
  friction: 0.62
  color: [0.95, 0.8, 0.15, 1.0]
perception: {mode: camera, noise: kinect, support_samples: 100}
task: {domain: push-planning, goal: (on-side purple_cylinder yellow_box left)}
planner: {samples_per_action: 256, max_replans: 3}
