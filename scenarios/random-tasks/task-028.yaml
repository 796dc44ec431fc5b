# stacktamp datagen tasks --seed 2024: task 28 (draft 1), a random push-planning task.
# Checked as written: it loads, it is stable when settled (alone and with the robot),
# its goal is false at the start, the head camera sees every object.
name: random-task-028
robot: armar6
seed: 0
table:
  size: [1.2, 1.6, 0.04]
  top_z: 0.85
  pos: [0.75, 0.0]
objects:
- name: blue_box
  shape: box
  size: [0.144, 0.123, 0.098]
  pos: [0.527, -0.206]
  yaw: 1.388
  mass: 0.725
  friction: 0.64
  color: [0.15, 0.4, 0.75, 1.0]
- name: orange_cylinder
  shape: cylinder
  size: [0.049, 0.082]
  pos: [0.746, -0.122]
  mass: 0.049
  friction: 0.53
  color: [0.95, 0.55, 0.15, 1.0]
- name: red_box
  shape: box
  size: [0.116, 0.096, 0.09]
  pos: [0.671, 0.111]
  yaw: -1.11
  mass: 0.287
  friction: 0.79
  color: [0.8, 0.15, 0.12, 1.0]
- name: brown_cylinder
  shape: cylinder
  size: [0.049, 0.11]
  pos: [0.695, -0.26]
  mass: 0.346
  friction: 0.48
  color: [0.55, 0.35, 0.2, 1.0]
- name: yellow_box
  shape: box
  size: [0.059, 0.146, 0.055]
  pos: [0.566, 0.261]
  yaw: 0.758
  mass: 0.104
  friction: 0.69
  color: [0.95, 0.8, 0.15, 1.0]
perception: {mode: camera, noise: kinect, support_samples: 100}
task: {domain: push-planning, goal: (on-side yellow_box orange_cylinder left)}
planner: {samples_per_action: 256, max_replans: 3}
