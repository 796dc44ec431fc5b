# stacktamp datagen tasks --seed 2024: task 42 (draft 1), a random push-planning task.
# Checked as written: it loads, it is stable when settled (alone and with the robot),
# its goal is false at the start, the head camera sees every object.
name: random-task-042
robot: armar6
seed: 0
table:
  size: [1.2, 1.6, 0.04]
  top_z: 0.85
  pos: [0.75, 0.0]
objects:
- name: yellow_box
  shape: box
  size: [0.06, 0.118, 0.068]
  pos: [0.742, 0.251]
  yaw: 0.465
  mass: 0.185
  friction: 0.46
  color: [0.95, 0.8, 0.15, 1.0]
- name: green_box
  shape: box
  size: [0.059, 0.053, 0.102]
  pos: [0.649, 0.044]
  yaw: -0.867
  mass: 0.078
  friction: 0.64
  color: [0.25, 0.6, 0.3, 1.0]
- name: brown_box
  shape: box
  size: [0.143, 0.144, 0.118]
  pos: [0.531, -0.05]
  yaw: 1.101
  mass: 0.171
  friction: 0.74
  color: [0.55, 0.35, 0.2, 1.0]
- name: purple_box
  shape: box
  size: [0.119, 0.075, 0.103]
  pos: [0.712, -0.137]
  yaw: -0.235
  mass: 0.438
  friction: 0.6
  color: [0.55, 0.3, 0.6, 1.0]
perception: {mode: camera, noise: kinect, support_samples: 100}
task: {domain: push-planning, goal: (on-side purple_box green_box left)}
planner: {samples_per_action: 256, max_replans: 3}
