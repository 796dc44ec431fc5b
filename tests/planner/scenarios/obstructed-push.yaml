# Obstruction-aware replanning (planner.refinement.obstruction): the red box must go to the left of the
# blue box, but the long green box lies across its way, outside the region (so the side is
# free) and wider than any path of the red box to it: every straight push of the red box
# shoves the green one. The plan must push the green box out of the path first.
name: obstructed-push
robot: armar6
seed: 0
table: {size: [1.2, 1.6, 0.04], top_z: 0.85, pos: [0.75, 0.0]}
objects:
  - name: red_box
    shape: box
    size: [0.08, 0.08, 0.06]
    pos: [0.72, 0.40]
    mass: 0.2
    color: [0.80, 0.12, 0.10, 1]
  - name: green_box
    shape: box
    size: [0.22, 0.06, 0.06]
    pos: [0.72, 0.24]
    mass: 0.2
    color: [0.25, 0.60, 0.30, 1]
  - name: blue_box
    shape: box
    size: [0.08, 0.08, 0.06]
    pos: [0.72, -0.15]
    mass: 0.2
    color: [0.15, 0.40, 0.75, 1]
perception: {mode: ground_truth, noise: none, support_samples: 20}
task:
  domain: push-planning
  goal: "(on-side red_box blue_box left)"
planner: {samples_per_action: 64, max_replans: 3}
