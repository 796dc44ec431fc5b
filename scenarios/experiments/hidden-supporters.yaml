# Issue 21: a wall near the robot hides two boxes that carry a plank. From the head camera
# the plank seems to rest on the table (the resting prior fills the space under it); a
# second look from a leaning ARMAR-III sees under the plank. `stacktamp bench look` times it.
# The file is for the perception commands: no lift of the plank is found, with one view or two.
name: hidden-supporters
robot: armar3
seed: 0
table: {size: [1.2, 1.6, 0.04], top_z: 0.85, pos: [0.75, 0.0]}
objects:
  - {name: wall, shape: box, size: [0.05, 0.4, 0.2], pos: [0.42, 0.0], mass: 1.0,
     color: [0.2, 0.6, 0.3, 1]}
  - {name: hidden, shape: box, size: [0.08, 0.08, 0.08], pos: [0.58, 0.1], mass: 0.3,
     color: [0.9, 0.2, 0.2, 1]}
  - {name: pillar, shape: box, size: [0.08, 0.08, 0.08], pos: [0.58, -0.1], mass: 0.3,
     color: [0.15, 0.4, 0.75, 1]}
  - {name: plank, shape: box, size: [0.12, 0.36, 0.02], pos: [0.58, 0.0, 0.94], mass: 0.2,
     color: [0.95, 0.8, 0.15, 1]}
task:
  domain: robot-actions
  goal: "(lifted plank)"
