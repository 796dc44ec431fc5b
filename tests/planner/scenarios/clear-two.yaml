# Two boxes, one on the other, to clear: the robot lifts the top one first, puts both
# down in the place regions (the default ones), and the scorer finds them at rest there.
name: clear-two
robot: armar6
seed: 0
table: {size: [1.2, 1.6, 0.04], top_z: 0.85, pos: [0.75, 0.0]}
objects:
  - name: base
    shape: box
    size: [0.07, 0.16, 0.06]
    pos: [0.60, 0.10]
    mass: 0.3
    color: [0.55, 0.35, 0.20, 1]
  - name: top
    shape: box
    size: [0.06, 0.06, 0.06]
    pos: [0.60, 0.10, 0.94]
    mass: 0.1
    color: [0.80, 0.12, 0.10, 1]
perception: {support_samples: 30}
task: {clear_table: true}
