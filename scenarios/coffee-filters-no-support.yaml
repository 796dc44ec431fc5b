# Thesis Fig. 5.2 / 5.4, the other support case, told apart by position (as the thesis
# does for the cereal scenes, §5.1.3): the base box is turned by 45° so its diagonal
# carries the container past the container's centre of mass. The container still
# overhangs by 9 cm, but it stays when the coffee filters are lifted, and the camera
# sees two faces of the base box, so support polygon analysis finds the container's
# centre over its support: one hand suffices. The thesis's own second case (same
# geometry, weights shifted inside the container) is experiments/coffee-filters-hidden-mass.yaml.
name: coffee-filters-no-support
robot: armar3
seed: 0
table: {size: [1.2, 1.6, 0.04], top_z: 0.85, pos: [0.75, 0.0]}
objects:
  - name: base_box
    shape: box
    size: [0.12, 0.12, 0.12]
    pos: [0.62, 0.05]
    yaw: 0.7853982  # turned: its 17 cm diagonal carries the container past its centre
    mass: 0.5
    color: [0.25, 0.60, 0.30, 1]
  - name: container
    shape: box
    size: [0.09, 0.26, 0.07]
    pos: [0.62, 0.0, 1.005]     # y from -0.13 to 0.13: 9.5 cm overhang beyond base_box
    mass: 0.12
    color: [0.95, 0.80, 0.15, 1]
  - name: coffee_filters
    shape: box
    size: [0.09, 0.08, 0.08]
    pos: [0.62, 0.05, 1.08]     # above base_box's centre
    mass: 0.3
    color: [0.15, 0.40, 0.75, 1]
task:
  domain: robot-actions
  goal: "(lifted coffee_filters)"
