# Thesis Fig. 5.2 / 5.4 (ARMAR-III): the coffee-filters box lies on a container that
# overhangs its base box to the robot's right. The container's centre of mass is over
# the void: only the filters' weight keeps it up, so the filters support the container
# from above (top-down support). Lifting the filters needs the second hand to secure it.
# The companion file coffee-filters-no-support.yaml shifts the container's mass.
name: coffee-filters-top-down
robot: armar3
seed: 0
table: {size: [1.2, 1.6, 0.04], top_z: 0.85, pos: [0.75, 0.0]}
objects:
  - name: base_box
    shape: box
    size: [0.12, 0.12, 0.12]
    pos: [0.62, 0.05]
    mass: 0.5
    color: [0.25, 0.60, 0.30, 1]
  - name: container
    shape: box
    size: [0.09, 0.26, 0.07]
    pos: [0.62, -0.04, 1.005]   # y from -0.17 to 0.09: 16 cm overhang beyond base_box
    mass: 0.12
    color: [0.95, 0.80, 0.15, 1]
  - name: coffee_filters
    shape: box
    size: [0.09, 0.08, 0.08]
    pos: [0.62, 0.05, 1.08]     # above base_box, on the container's supported end
    mass: 0.3
    color: [0.15, 0.40, 0.75, 1]
task:
  domain: robot-actions
  goal: "(lifted coffee_filters)"
