# stacktamp datagen tasks --seed 2024: task 19 (draft 1), a random push-planning task.
# Checked as written: it loads, it is stable when settled (alone and with the robot),
# its goal is false at the start, the head camera sees every object.
name: random-task-019
robot: armar6
seed: 0
table:
  size: [1.2, 1.6, 0.04]
  top_z: 0.85
  pos: [0.75, 0.0]
objects:
- name: purple_box
  shape: box
  size: [0.052, 0.076, 0.103]
  pos: [0.518, -0.2]
  yaw: 0.491
  mass: 0.249
  friction: 0.54
  color: [0.55, 0.3, 0.6, 1.0]
- name: orange_box
  shape: box
  size: [0.099, 0.097, 0.082]
  pos: [0.653, 0.033]
  yaw: 1.367
  mass: 0.153
  friction: 0.56
  color: [0.95, 0.55, 0.15, 1.0]
- name: green_cylinder
  shape: cylinder
  size: [0.036, 0.072]
  pos: [0.62, -0.135]
  mass: 0.093
  friction: 0.53
  color: [0.25, 0.6, 0.3, 1.0]
perception: {mode: camera, noise: kinect, support_samples: 100}
task: {domain: push-planning, goal: (on-side orange_box purple_box behind)}
planner: {samples_per_action: 256, max_replans: 3}
