# Thesis §5.1.3, second scenario, the other support case: the cereal box is turned
# by 90° so its width carries the tray beyond the tray's centre of mass. Seen from the
# camera only 59 % of the tray is supported (support polygon analysis suspects top-down
# support), but the tray stays when the small box is pushed away.
name: cereal-push-supported
robot: armar6
seed: 0
table: {size: [1.2, 1.6, 0.04], top_z: 0.85, pos: [0.75, 0.0]}
objects:
  - name: cereal_box
    shape: box
    size: [0.19, 0.07, 0.20]
    pos: [0.62, 0.0]
    yaw: 1.5707963  # turned: its 19 cm width now carries the tray past its centre
    mass: 0.35
    color: [0.15, 0.40, 0.75, 1]
  - name: tray
    shape: box
    size: [0.10, 0.22, 0.04]
    pos: [0.62, -0.075, 1.07]   # y from -0.185 to 0.035: centre of mass 4 cm past the edge
    mass: 0.08
    color: [0.45, 0.45, 0.45, 1]
  - name: small_box
    shape: box
    size: [0.06, 0.06, 0.06]
    pos: [0.62, 0.005, 1.12]
    mass: 0.25
    color: [0.80, 0.12, 0.10, 1]
task:
  domain: robot-actions
  goal: "(pushed small_box)"
