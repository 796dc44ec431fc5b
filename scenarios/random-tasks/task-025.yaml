# stacktamp datagen tasks --seed 2024: task 25 (draft 1), a random push-planning task.
# Checked as written: it loads, it is stable when settled (alone and with the robot),
# its goal is false at the start, the head camera sees every object.
name: random-task-025
robot: armar3
seed: 0
table:
  size: [1.2, 1.6, 0.04]
  top_z: 0.85
  pos: [0.75, 0.0]
objects:
- name: orange_cylinder
  shape: cylinder
  size: [0.043, 0.091]
  pos: [0.564, -0.165]
  mass: 0.205
  friction: 0.62
  color: [0.95, 0.55, 0.15, 1.0]
- name: purple_cylinder
  shape: cylinder
  size: [0.031, 0.119]
  pos: [0.568, 0.1]
  mass: 0.046
  friction: 0.46
  color: [0.55, 0.3, 0.6, 1.0]
- name: brown_cylinder
  shape: cylinder
  size: [0.031, 0.075]
  pos: [0.482, 0.038]
  mass: 0.069
  friction: 0.7
  color: [0.55, 0.35, 0.2, 1.0]
perception: {mode: camera, noise: kinect, support_samples: 100}
task: {domain: push-planning, goal: (on-side orange_cylinder brown_cylinder left)}
planner: {samples_per_action: 256, max_replans: 3}
