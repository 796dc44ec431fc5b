# Thesis Fig. 5.5 (ARMAR-6): a chips can stands on a sugar box that overhangs the
# cracker box below it to the robot's left. The can's weight keeps the sugar box up:
# picking the can with the right hand needs the left hand to secure the sugar box.
name: chips-can
robot: armar6
seed: 0
table: {size: [1.2, 1.6, 0.04], top_z: 0.85, pos: [0.75, 0.0]}
objects:
  - name: cracker_box
    shape: box
    size: [0.15, 0.15, 0.16]   # tall enough for a hand between the table and the overhang
    pos: [0.62, 0.0]
    mass: 0.4
    color: [0.80, 0.12, 0.10, 1]
  - name: sugar_box
    shape: box
    size: [0.09, 0.24, 0.04]
    pos: [0.62, 0.12, 1.03]     # y from 0.0 to 0.24: centre of mass 4.5 cm past the edge
    mass: 0.1
    color: [0.95, 0.80, 0.15, 1]
  - name: chips_can
    shape: cylinder
    size: [0.037, 0.15]
    pos: [0.62, 0.04, 1.125]
    mass: 0.25
    color: [0.25, 0.60, 0.30, 1]
task:
  domain: robot-actions
  goal: "(lifted chips_can)"
