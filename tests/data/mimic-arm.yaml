# A spatial arm with a chain of mimic joints (j3 follows j2, j5 follows j3: q5 = -q2 - 0.06),
# a prismatic mimic of a revolute master, friction and armature on the mimics: the tables
# tests' robot (tests/test_mimic_cli.py). Its trajectory columns are q1..q3 (j1, j2, j4).
name: mimic-arm
links:
  - name: link1
    joint: j1
    M: [[1,0,0,0.5],[0,1,0,0],[0,0,1,0.1],[0,0,0,1]]
    A: [0,0,1,0,0.5,0]
    mass: 2.0
    inertia: [0.01, 0.02, 0.03]
  - name: link2
    joint: j2
    M: [[1,0,0,1.0],[0,0,-1,0],[0,1,0,0.1],[0,0,0,1]]
    A: [0,1,0,0,0,0.4]
    mass: 1.5
    inertia: [0.01, 0.01, 0.02]
    viscous: 0.3
  - name: finger
    joint: j3
    M: [[1,0,0,1.2],[0,1,0,0.05],[0,0,1,0.1],[0,0,0,1]]
    A: [0,0,0,1,0,0]
    mass: 0.3
    inertia: [0.001, 0.001, 0.001]
    armature: 0.05
    mimic: {joint: j2, multiplier: -0.5, offset: 0.02}
  - name: link4
    joint: j4
    M: [[1,0,0,1.5],[0,1,0,0.05],[0,0,1,0.1],[0,0,0,1]]
    A: [1,0,0,0,0.1,-0.05]
    mass: 0.7
    inertia: [0.004, 0.005, 0.006]
  - name: finger2
    joint: j5
    M: [[1,0,0,1.6],[0,1,0,0.05],[0,0,1,0.1],[0,0,0,1]]
    A: [0,0,1,0,-0.1,0]
    mass: 0.2
    inertia: [0.001, 0.001, 0.001]
    viscous: 0.2
    mimic: {joint: j3, multiplier: 2.0, offset: -0.1}
