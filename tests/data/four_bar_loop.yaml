# A planar four-bar (crank-rocker) closed by a point loop: ground pivots O = (0, 0) and
# C = (0.6, 0), crank OA 0.2 m, coupler AB 1.0 m, rocker CB 1.0 m, drawn at the crank's
# 90 degrees (A = (0, 0.2), B = (0.6, 1.0)); joints about z, gravity along -y. Each
# link frame is at the rod's middle, x along the rod. The crank is driven; the coupler's
# and the rocker's joints follow from the loop (tests/test_loops.py: its closed form).
name: four-bar
gravity: [0, -9.81, 0]
links:
  - name: crank
    joint: crank
    M: [[0, -1, 0, 0], [1, 0, 0, 0.1], [0, 0, 1, 0], [0, 0, 0, 1]]
    A: [0, 0, 1, 0, 0.1, 0]        # about z through the link's x = -0.1
    mass: 0.5
    inertia: [0.005, 0.0016666666666666668, 0.0036666666666666666]
  - name: coupler
    joint: elbow
    M: [[0.6, -0.8, 0, 0.3], [0.8, 0.6, 0, 0.6], [0, 0, 1, 0], [0, 0, 0, 1]]
    A: [0, 0, 1, 0, 0.5, 0]
    mass: 2.0
    inertia: [0.02, 0.16666666666666666, 0.16866666666666666]
  - name: rocker
    joint: rocker
    parent: base
    M: [[0, -1, 0, 0.6], [1, 0, 0, 0.5], [0, 0, 1, 0], [0, 0, 0, 1]]
    A: [0, 0, 1, 0, 0.5, 0]
    mass: 1.5
    inertia: [0.015, 0.125, 0.127]
frames:
  - {name: coupler_end, link: coupler, M: [[1, 0, 0, 0.5], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]}
  - {name: rocker_end, link: rocker, M: [[1, 0, 0, 0.5], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]}
loops:
  - {name: pin, type: point, a: coupler_end, b: rocker_end}
independent: [crank]
