# The planar 2R arm of the worked Newton-Euler example (ME449 problem set 4): point masses
# m1, m2 at the ends of links of lengths L1, L2, both joints about +z, gravity along -y.
# Frames {i} sit at the point masses; the end-effector frame {3} coincides with {2}.
# Closed form (tau_1, tau_2) in docs/robots.md, checked in tests/conftest.py (planar_2r_closed_form).
name: planar-2r
description: "Planar 2R arm with point masses at the link ends (the seed's example), nothing attached"
parameters:
  L1: 1.0    # m
  L2: 0.8    # m
  m1: 2.0    # kg
  m2: 1.5    # kg
  g: 9.81    # m/s^2, magnitude; gravity points along -y
gravity: [0, -g, 0]
links:
  - name: link1
    joint: j1
    M: [[1, 0, 0, L1],
        [0, 1, 0, 0],
        [0, 0, 1, 0],
        [0, 0, 0, 1]]
    A: [0, 0, 1, 0, L1, 0]
    mass: m1
    inertia: [0, 0, 0]
  - name: link2
    joint: j2
    M: [[1, 0, 0, L1 + L2],
        [0, 1, 0, 0],
        [0, 0, 1, 0],
        [0, 0, 0, 1]]
    A: [0, 0, 1, 0, L2, 0]
    mass: m2
    inertia: [0, 0, 0]
