# stacktamp datagen tasks --seed 2024: task 17 (draft 1), a random push-planning task.
# Checked as written: it loads, it is stable when settled (alone and with the robot),
# its goal is false at the start, the head camera sees every object.
name: random-task-017
robot: armar3
seed: 0
table:
  size: [1.2, 1.6, 0.04]
  top_z: 0.85
  pos: [0.75, 0.0]
objects:
- name: red_box
  shape: box
  size: [0.149, 0.098, 0.051]
  pos: [0.615, 0.242]
  yaw: 1.494
  mass: 0.104
  friction: 0.7
  color: [0.8, 0.15, 0.12, 1.0]
- name: green_cylinder
  shape: cylinder
  size: [0.045, 0.074]
  pos: [0.571, -0.183]
  mass: 0.176
  friction: 0.6
  color: [0.25, 0.6, 0.3, 1.0]
- name: yellow_cylinder
  shape: cylinder
  size: [0.048, 0.073]
  pos: [0.601, -0.047]
  mass: 0.217
  friction: 0.62
  color: [0.95, 0.8, 0.15, 1.0]
- name: orange_box
  shape: box
  size: [0.064, 0.057, 0.08]
  pos: [0.562, 0.073]
  yaw: -1.514
  mass: 0.039
  friction: 0.63
  color: [0.95, 0.55, 0.15, 1.0]
- name: blue_cylinder
  shape: cylinder
  size: [0.036, 0.118]
  pos: [0.496, 0.205]
  mass: 0.148
  friction: 0.55
  color: [0.15, 0.4, 0.75, 1.0]
perception: {mode: camera, noise: kinect, support_samples: 100}
task: {domain: push-planning, goal: (on-side orange_box yellow_cylinder right)}
planner: {samples_per_action: 256, max_replans: 3}
