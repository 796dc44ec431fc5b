# stacktamp datagen tasks --seed 2024: task 34 (draft 1), a random push-planning task.
# Checked as written: it loads, it is stable when settled (alone and with the robot),
# its goal is false at the start, the head camera sees every object.
name: random-task-034
robot: armar6
seed: 0
table:
  size: [1.2, 1.6, 0.04]
  top_z: 0.85
  pos: [0.75, 0.0]
objects:
- name: orange_cylinder
  shape: cylinder
  size: [0.043, 0.121]
  pos: [0.635, -0.162]
  mass: 0.566
  friction: 0.73
  color: [0.95, 0.55, 0.15, 1.0]
- name: yellow_box
  shape: box
  size: [0.055, 0.127, 0.068]
  pos: [0.487, 0.16]
  yaw: 0.942
  mass: 0.39
  friction: 0.65
  color: [0.95, 0.8, 0.15, 1.0]
- name: green_cylinder
  shape: cylinder
  size: [0.032, 0.071]
  pos: [0.519, -0.202]
  mass: 0.098
  friction: 0.75
  color: [0.25, 0.6, 0.3, 1.0]
- name: blue_box
  shape: box
  size: [0.098, 0.129, 0.075]
  pos: [0.665, 0.109]
  yaw: -0.97
  mass: 0.654
  friction: 0.66
  color: [0.15, 0.4, 0.75, 1.0]
perception: {mode: camera, noise: kinect, support_samples: 100}
task: {domain: push-planning, goal: (on-side green_cylinder blue_box front)}
planner: {samples_per_action: 256, max_replans: 3}
