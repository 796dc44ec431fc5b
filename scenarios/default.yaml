# The push-to-side scene of thesis §5.2.4 / Fig. 5.9: bring the large brown box to the
# right of the small red box. The sponge lies on the small box's right side, so the
# plan must first make that side free (make-side-free), then push the large box in front
# of the small box and on to its right.
name: push-to-side-demo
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
  - name: sponge
    shape: box
    size: [0.09, 0.06, 0.03]
    pos: [0.68, -0.13]
    yaw: -0.2
    mass: 0.02
    friction: 0.9
    color: [0.95, 0.80, 0.15, 1]
perception: {mode: camera, noise: kinect, support_samples: 100}
task:
  domain: push-planning
  goal: "(on-side large_box small_box right)"
planner: {samples_per_action: 256, max_replans: 3}
