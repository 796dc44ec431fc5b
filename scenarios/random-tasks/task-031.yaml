# stacktamp datagen tasks --seed 2024: task 31 (draft 1), a random push-planning task.
# Checked as written: it loads, it is stable when settled (alone and with the robot),
# its goal is false at the start, the head camera sees every object.
name: random-task-031
robot: armar6
seed: 0
table:
  size: [1.2, 1.6, 0.04]
  top_z: 0.85
  pos: [0.75, 0.0]
objects:
- name: green_box
  shape: box
  size: [0.077, 0.151, 0.115]
  pos: [0.54, -0.027]
  yaw: 0.933
  mass: 0.206
  friction: 0.46
  color: [0.25, 0.6, 0.3, 1.0]
- name: red_box
  shape: box
  size: [0.119, 0.108, 0.105]
  pos: [0.53, -0.222]
  yaw: 0.93
  mass: 0.8
  friction: 0.71
  color: [0.8, 0.15, 0.12, 1.0]
- name: brown_box
  shape: box
  size: [0.114, 0.06, 0.094]
  pos: [0.748, -0.125]
  yaw: 1.158
  mass: 0.116
  friction: 0.59
  color: [0.55, 0.35, 0.2, 1.0]
- name: purple_cylinder
  shape: cylinder
  size: [0.039, 0.065]
  pos: [0.569, 0.214]
  mass: 0.21
  friction: 0.48
  color: [0.55, 0.3, 0.6, 1.0]
perception: {mode: camera, noise: kinect, support_samples: 100}
task: {domain: push-planning, goal: (on-side brown_box green_box right)}
planner: {samples_per_action: 256, max_replans: 3}
