# Pushes in several strokes (planner.refinement.push_strokes): the large box must go to the right of
# the small box. It starts to the small box's front left, turned, and every straight push
# from there into region(small_box, right) clips the small box (docs/benchmarks.md,
# default), so one straight push cannot do it; an L-shaped push can: to the right past
# the small box's front first, then on along the small box's right side.
name: l-shaped-push
robot: armar6
seed: 0
table: {size: [1.2, 1.6, 0.04], top_z: 0.85, pos: [0.75, 0.0]}
objects:
  - name: large_box
    shape: box
    size: [0.20, 0.12, 0.10]
    pos: [0.55, 0.28]
    yaw: 0.3
    mass: 0.4
    color: [0.55, 0.35, 0.20, 1]
  - name: small_box
    shape: box
    size: [0.08, 0.06, 0.06]
    pos: [0.68, 0.02]
    mass: 0.15
    color: [0.80, 0.12, 0.10, 1]
perception: {mode: ground_truth, noise: none, support_samples: 20}
task:
  domain: push-planning
  goal: "(on-side large_box small_box right)"
planner: {samples_per_action: 128, max_replans: 3}
