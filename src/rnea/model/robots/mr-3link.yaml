# The 3-joint example robot of the Modern Robotics code library (chapter 8 docstrings:
# InverseDynamics, MassMatrix, ForwardDynamics, ...). Its first screw axis,
# S1 = (1, 0, 1, 0, 1, 0), is deliberately not a unit screw: rnea never normalises it.
# Source: Lynch & Park, Modern Robotics, code library (MIT licence), mr.InverseDynamics.
name: mr-3link
description: "Modern Robotics docstring robot (3R, non-unit first screw): nothing attached"
gravity: [0.0, 0.0, -9.8]
links:
  - name: link1
    joint: j1
    M: [[1, 0, 0, 0],
        [0, 1, 0, 0],
        [0, 0, 1, 0.089159],
        [0, 0, 0, 1]]
    S: [1.0, 0.0, 1.0, 0.0, 1.0, 0.0]
    G: [[0.010267, 0, 0, 0, 0, 0],
        [0, 0.010267, 0, 0, 0, 0],
        [0, 0, 0.00666, 0, 0, 0],
        [0, 0, 0, 3.7, 0, 0],
        [0, 0, 0, 0, 3.7, 0],
        [0, 0, 0, 0, 0, 3.7]]
  - name: link2
    joint: j2
    M: [[0, 0, 1, 0.28],
        [0, 1, 0, 0.13585],
        [-1, 0, 0, 0.089159],
        [0, 0, 0, 1]]
    S: [0.0, 1.0, 0.0, -0.089, 0.0, 0.0]
    G: [[0.22689, 0, 0, 0, 0, 0],
        [0, 0.22689, 0, 0, 0, 0],
        [0, 0, 0.0151074, 0, 0, 0],
        [0, 0, 0, 8.393, 0, 0],
        [0, 0, 0, 0, 8.393, 0],
        [0, 0, 0, 0, 0, 8.393]]
  - name: link3
    joint: j3
    M: [[0, 0, 1, 0.675],
        [0, 1, 0, 0.016149999999999998],
        [-1, 0, 0, 0.089159],
        [0, 0, 0, 1]]
    S: [0.0, 1.0, 0.0, -0.089, 0.0, 0.425]
    G: [[0.0494433, 0, 0, 0, 0, 0],
        [0, 0.0494433, 0, 0, 0, 0],
        [0, 0, 0.004095, 0, 0, 0],
        [0, 0, 0, 2.275, 0, 0],
        [0, 0, 0, 0, 2.275, 0],
        [0, 0, 0, 0, 0, 2.275]]
tip:
  M: [[0, 0, 1, 0.81725],
      [0, 1, 0, 0.016149999999999998],
      [-1, 0, 0, 0.089159],
      [0, 0, 0, 1]]
