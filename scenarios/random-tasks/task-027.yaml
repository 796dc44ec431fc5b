# stacktamp datagen tasks --seed 2024: task 27 (draft 1), a random push-planning task.
# Checked as written: it loads, it is stable when settled (alone and with the robot),
# its goal is false at the start, the head camera sees every object.
name: random-task-027
robot: armar3
seed: 0
table:
  size: [1.2, 1.6, 0.04]
  top_z: 0.85
  pos: [0.75, 0.0]
objects:
- name: yellow_cylinder
  shape: cylinder
  size: [0.035, 0.1]
  pos: [0.605, 0.133]
  mass: 0.178
  friction: 0.55
  color: [0.95, 0.8, 0.15, 1.0]
- name: blue_box
  shape: box
  size: [0.154, 0.056, 0.089]
  pos: [0.455, -0.115]
  yaw: -0.065
  mass: 0.303
  friction: 0.53
  color: [0.15, 0.4, 0.75, 1.0]
- name: green_cylinder
  shape: cylinder
  size: [0.041, 0.114]
  pos: [0.483, 0.118]
  mass: 0.044
  friction: 0.59
  color: [0.25, 0.6, 0.3, 1.0]
- name: brown_cylinder
  shape: cylinder
  size: [0.033, 0.129]
  pos: [0.514, -0.219]
  mass: 0.321
  friction: 0.42
  color: [0.55, 0.35, 0.2, 1.0]
perception: {mode: camera, noise: kinect, support_samples: 100}
task: {domain: push-planning, goal: (on-side green_cylinder yellow_cylinder left)}
planner: {samples_per_action: 256, max_replans: 3}
