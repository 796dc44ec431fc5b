# A small end-to-end scene for tests/planner/test_run.py: the cup stands just outside the
# box's right side (region(box, right) is 25 cm deep); one push brings it in.
name: one-push
robot: armar6
seed: 0
table: {size: [1.2, 1.6, 0.04], top_z: 0.85, pos: [0.75, 0.0]}
objects:
  - name: box
    shape: box
    size: [0.10, 0.08, 0.08]
    pos: [0.62, 0.05]
    mass: 0.3
  - name: cup
    shape: box
    size: [0.06, 0.06, 0.07]
    pos: [0.62, -0.32]
    mass: 0.1
perception: {mode: ground_truth, noise: none, support_samples: 20}
task:
  domain: push-planning
  goal: "(on-side cup box right)"
planner: {samples_per_action: 16, max_replans: 2}
