# A clear-the-table pile (thesis §5.1.1, Fig. 5.1): two blocks on a base box, a board
# bridging them, a cup on the board and a can beside the pile. Taking the objects in the
# safe manipulation order never pulls one from under another. The task clear_table: true
# has no PDDL goal of its own: the executive takes the object the safe order puts first,
# plans (lifted <it>) with robot-actions (lift, or lift-secured when top-down support is
# likely), hands it over and looks again, until the table is empty. Every object is at
# most 9 cm wide along one axis, so that ARMAR-6's hand (2-12 cm) can grasp it, and the
# blocks reach 3.5 cm past the board, so that the camera sees their tops.
name: clear-table
robot: armar6
seed: 0
table: {size: [1.2, 1.6, 0.04], top_z: 0.85, pos: [0.75, 0.0]}
objects:
  - name: base_box
    shape: box
    size: [0.09, 0.30, 0.06]
    pos: [0.62, 0.0]
    mass: 0.6
    color: [0.55, 0.35, 0.20, 1]
  - name: left_block
    shape: box
    size: [0.07, 0.07, 0.07]
    pos: [0.62, 0.10, 0.945]
    mass: 0.15
    color: [0.80, 0.12, 0.10, 1]
  - name: right_block
    shape: box
    size: [0.07, 0.07, 0.07]
    pos: [0.62, -0.10, 0.945]
    mass: 0.15
    color: [0.15, 0.40, 0.75, 1]
  - name: board
    shape: box
    size: [0.08, 0.20, 0.03]
    pos: [0.62, 0.0, 0.995]
    mass: 0.1
    color: [0.95, 0.80, 0.15, 1]
  - name: cup
    shape: cylinder
    size: [0.03, 0.08]
    pos: [0.62, 0.0, 1.05]
    mass: 0.12
    color: [0.25, 0.60, 0.30, 1]
  - name: can
    shape: cylinder
    size: [0.035, 0.10]
    pos: [0.50, -0.28]
    mass: 0.3
    color: [0.55, 0.30, 0.60, 1]
task: {clear_table: true}
