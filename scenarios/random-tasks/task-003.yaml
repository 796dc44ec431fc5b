# stacktamp datagen tasks --seed 2024: task 3 (draft 1), a random push-planning task.
# Checked as written: it loads, it is stable when settled (alone and with the robot),
# its goal is false at the start, the head camera sees every object.
name: random-task-003
robot: armar6
seed: 0
table:
  size: [1.2, 1.6, 0.04]
  top_z: 0.85
  pos: [0.75, 0.0]
objects:
- name: purple_box
  shape: box
  size: [0.132, 0.159, 0.083]
  pos: [0.585, 0.029]
  yaw: -1.364
  mass: 0.8
  friction: 0.5
  color: [0.55, 0.3, 0.6, 1.0]
- name: blue_cylinder
  shape: cylinder
  size: [0.045, 0.101]
  pos: [0.654, 0.207]
  mass: 0.579
  friction: 0.8
  color: [0.15, 0.4, 0.75, 1.0]
- name: brown_box
  shape: box
  size: [0.145, 0.075, 0.052]
  pos: [0.709, -0.085]
  yaw: 0.676
  mass: 0.347
  friction: 0.42
  color: [0.55, 0.35, 0.2, 1.0]
perception: {mode: camera, noise: kinect, support_samples: 100}
task: {domain: push-planning, goal: (on-side blue_cylinder brown_box right)}
planner: {samples_per_action: 256, max_replans: 3}
