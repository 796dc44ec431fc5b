# Thesis Fig. 5.2 / 5.4, §5.1.3: "we shifted weights inside the container to alter the
# mass distribution creating both cases". The same geometry as
# ../coffee-filters-top-down.yaml, but weights inside the container shift its centre of
# mass 7 cm towards the base box, over its support. The container stays when the
# filters are lifted: the top-down support that vision suggests does not exist. No camera
# can tell this scene from the top-down one, so the planner secures the container in both
# and the securing hand's wrist force decides (Algorithm 5): here it stays quiet and the
# uncertain edge is removed. The shipped no-support variant, which vision can tell apart,
# is ../coffee-filters-no-support.yaml.
name: coffee-filters-hidden-mass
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
    com_offset: [0.0, 0.07, 0.0]  # weights shifted over base_box: stable alone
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
