# stacktamp datagen tasks --seed 2024: task 29 (draft 1), a random push-planning task.
# Checked as written: it loads, it is stable when settled (alone and with the robot),
# its goal is false at the start, the head camera sees every object.
name: random-task-029
robot: armar3
seed: 0
table:
  size: [1.2, 1.6, 0.04]
  top_z: 0.85
  pos: [0.75, 0.0]
objects:
- name: brown_box
  shape: box
  size: [0.106, 0.052, 0.058]
  pos: [0.483, -0.158]
  yaw: -0.872
  mass: 0.087
  friction: 0.42
  color: [0.55, 0.35, 0.2, 1.0]
- name: yellow_box
  shape: box
  size: [0.134, 0.083, 0.104]
  pos: [0.592, 0.218]
  yaw: 1.038
  mass: 0.773
  friction: 0.65
  color: [0.95, 0.8, 0.15, 1.0]
- name: purple_cylinder
  shape: cylinder
  size: [0.044, 0.126]
  pos: [0.486, 0.004]
  mass: 0.135
  friction: 0.42
  color: [0.55, 0.3, 0.6, 1.0]
perception: {mode: camera, noise: kinect, support_samples: 100}
task: {domain: push-planning, goal: (on-side yellow_box purple_cylinder right)}
planner: {samples_per_action: 256, max_replans: 3}
