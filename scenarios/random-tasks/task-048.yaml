# stacktamp datagen tasks --seed 2024: task 48 (draft 1), a random push-planning task.
# Checked as written: it loads, it is stable when settled (alone and with the robot),
# its goal is false at the start, the head camera sees every object.
name: random-task-048
robot: armar3
seed: 0
table:
  size: [1.2, 1.6, 0.04]
  top_z: 0.85
  pos: [0.75, 0.0]
objects:
- name: red_cylinder
  shape: cylinder
  size: [0.049, 0.115]
  pos: [0.497, 0.161]
  mass: 0.558
  friction: 0.74
  color: [0.8, 0.15, 0.12, 1.0]
- name: yellow_cylinder
  shape: cylinder
  size: [0.039, 0.098]
  pos: [0.516, -0.024]
  mass: 0.176
  friction: 0.6
  color: [0.95, 0.8, 0.15, 1.0]
- name: brown_box
  shape: box
  size: [0.11, 0.102, 0.042]
  pos: [0.635, 0.246]
  yaw: 1.194
  mass: 0.246
  friction: 0.53
  color: [0.55, 0.35, 0.2, 1.0]
perception: {mode: camera, noise: kinect, support_samples: 100}
task: {domain: push-planning, goal: (on-side yellow_cylinder brown_box front)}
planner: {samples_per_action: 256, max_replans: 3}
