# Thesis §5.1.3, second ARMAR-III scenario (Fig. 5.3): a tray lies across an upright
# blue cereal box and overhangs it to the right; a small box on the tray's supported end
# holds it down. Pushing the small box off makes the tray fall, so the second hand must
# secure the tray. cereal-push-supported.yaml turns the cereal box so it carries the tray.
name: cereal-push-top-down
robot: armar6
seed: 0
table: {size: [1.2, 1.6, 0.04], top_z: 0.85, pos: [0.75, 0.0]}
objects:
  - name: cereal_box
    shape: box
    size: [0.19, 0.07, 0.20]
    pos: [0.62, 0.0]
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
