# stacktamp datagen tasks --seed 2024: task 24 (draft 1), a random push-planning task.
# Checked as written: it loads, it is stable when settled (alone and with the robot),
# its goal is false at the start, the head camera sees every object.
name: random-task-024
robot: armar6
seed: 0
table:
  size: [1.2, 1.6, 0.04]
  top_z: 0.85
  pos: [0.75, 0.0]
objects:
- name: red_box
  shape: box
  size: [0.079, 0.082, 0.056]
  pos: [0.584, 0.146]
  yaw: -0.108
  mass: 0.094
  friction: 0.67
  color: [0.8, 0.15, 0.12, 1.0]
- name: blue_box
  shape: box
  size: [0.127, 0.158, 0.108]
  pos: [0.703, -0.069]
  yaw: -0.096
  mass: 0.8
  friction: 0.68
  color: [0.15, 0.4, 0.75, 1.0]
- name: purple_box
  shape: box
  size: [0.076, 0.103, 0.049]
  pos: [0.515, -0.039]
  yaw: -0.425
  mass: 0.261
  friction: 0.68
  color: [0.55, 0.3, 0.6, 1.0]
perception: {mode: camera, noise: kinect, support_samples: 100}
task: {domain: push-planning, goal: (on-side red_box purple_box behind)}
planner: {samples_per_action: 256, max_replans: 3}
