# stacktamp datagen tasks --seed 2024: task 26 (draft 1), a random push-planning task.
# Checked as written: it loads, it is stable when settled (alone and with the robot),
# its goal is false at the start, the head camera sees every object.
name: random-task-026
robot: armar3
seed: 0
table:
  size: [1.2, 1.6, 0.04]
  top_z: 0.85
  pos: [0.75, 0.0]
objects:
- name: brown_cylinder
  shape: cylinder
  size: [0.04, 0.069]
  pos: [0.509, -0.181]
  mass: 0.059
  friction: 0.62
  color: [0.55, 0.35, 0.2, 1.0]
- name: blue_box
  shape: box
  size: [0.068, 0.144, 0.08]
  pos: [0.613, -0.242]
  yaw: -0.01
  mass: 0.199
  friction: 0.43
  color: [0.15, 0.4, 0.75, 1.0]
- name: yellow_cylinder
  shape: cylinder
  size: [0.05, 0.081]
  pos: [0.626, -0.042]
  mass: 0.42
  friction: 0.64
  color: [0.95, 0.8, 0.15, 1.0]
perception: {mode: camera, noise: kinect, support_samples: 100}
task: {domain: push-planning, goal: (on-side brown_cylinder yellow_cylinder left)}
planner: {samples_per_action: 256, max_replans: 3}
