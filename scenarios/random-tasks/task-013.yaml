# stacktamp datagen tasks --seed 2024: task 13 (draft 1), a random push-planning task.
# Checked as written: it loads, it is stable when settled (alone and with the robot),
# its goal is false at the start, the head camera sees every object.
name: random-task-013
robot: armar6
seed: 0
table:
  size: [1.2, 1.6, 0.04]
  top_z: 0.85
  pos: [0.75, 0.0]
objects:
- name: blue_box
  shape: box
  size: [0.071, 0.051, 0.062]
  pos: [0.551, -0.003]
  yaw: -0.315
  mass: 0.03
  friction: 0.41
  color: [0.15, 0.4, 0.75, 1.0]
- name: red_box
  shape: box
  size: [0.069, 0.157, 0.05]
  pos: [0.542, -0.196]
  yaw: -0.839
  mass: 0.165
  friction: 0.4
  color: [0.8, 0.15, 0.12, 1.0]
- name: brown_box
  shape: box
  size: [0.086, 0.139, 0.114]
  pos: [0.535, 0.212]
  yaw: -0.568
  mass: 0.039
  friction: 0.72
  color: [0.55, 0.35, 0.2, 1.0]
perception: {mode: camera, noise: kinect, support_samples: 100}
task: {domain: push-planning, goal: (on-side brown_box red_box behind)}
planner: {samples_per_action: 256, max_replans: 3}
