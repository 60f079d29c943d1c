# Imported from the URDF tests/data/urdf/ur5_robot.urdf by rnea import-urdf.
# Command: rnea import-urdf tests/data/urdf/ur5_robot.urdf --tip tool0 --name ur5 -o robots/ur5.yaml
# Frames: {0} is the base link's frame. Each {i} has its origin at the centre of mass of
# link i with everything fixed to it lumped in, and its axes parallel to the URDF frame of
# link i (the child link of joint i); so `inertia` is about that centre of mass, in those
# axes (each URDF inertial rotated as R I R^T and shifted by the parallel-axis theorem). A
# and M follow from the joint origins (xyz, rpy) and unit axes. {n+1} is the tip link's
# frame.
# Gravity points along the root link's -z, expressed in {0}.
name: ur5
description: "Universal Robots UR5: the arm alone (no tool; Modern Robotics parameters), tip at tool0, the flange"
source:
  file: tests/data/urdf/ur5_robot.urdf
  robot: ur5
  base: world
  tip: tool0
  chain: [world, base_link, shoulder_link, upper_arm_link, forearm_link, wrist_1_link,
          wrist_2_link, wrist_3_link, tool0]
  command: "rnea import-urdf tests/data/urdf/ur5_robot.urdf --tip tool0 --name ur5 -o robots/ur5.yaml"
gravity: [0, 0, -9.81]
links:
  - name: shoulder_link
    joint: shoulder_pan_joint
    M: [[1, 0, 0, 0],
        [0, 1, 0, 0],
        [0, 0, 1, 0.089159],
        [0, 0, 0, 1]]
    A: [0, 0, 1, 0, 0, 0]
    mass: 3.7
    inertia: [[0.010267495893, 0, 0],
              [0, 0.010267495893, 0],
              [0, 0, 0.00666]]
    effort_limit: 150
    velocity_limit: 3.15
    position_limit: [-6.28318530718, 6.28318530718]
  - name: upper_arm_link
    joint: shoulder_lift_joint
    M: [[4.897e-12, 0, 1, 0.28],
        [0, 1, 0, 0.13585],
        [-1, 0, 4.897e-12, 0.089159000001371],
        [0, 0, 0, 1]]
    A: [0, 1, 0, 0.28, 0, 0]
    mass: 8.393
    inertia: [[0.22689067591, 0, 0],
              [0, 0.22689067591, 0],
              [0, 0, 0.0151074]]
    effort_limit: 150
    velocity_limit: 3.15
    position_limit: [-6.28318530718, 6.28318530718]
  - name: forearm_link
    joint: elbow_joint
    M: [[4.897e-12, 0, 1, 0.675],
        [0, 1, 0, 0.01615],
        [-1, 0, 4.897e-12, 0.089159000003305],
        [0, 0, 0, 1]]
    A: [0, 1, 0, 0.25, 0, 0]
    mass: 2.275
    inertia: [[0.049443313556, 0, 0],
              [0, 0.049443313556, 0],
              [0, 0, 0.004095]]
    effort_limit: 150
    velocity_limit: 3.15
    position_limit: [-3.14159265359, 3.14159265359]
  - name: wrist_1_link
    joint: wrist_1_joint
    M: [[-1, 0, 9.793e-12, 0.81725],
        [0, 1, 0, 0.01615],
        [-9.793e-12, 0, -1, 0.089159000004002],
        [0, 0, 0, 1]]
    A: [0, 1, 0, 0, 0, 0]
    mass: 1.219
    inertia: [[0.111172755531, 0, 0],
              [0, 0.111172755531, 0],
              [0, 0, 0.21942]]
    effort_limit: 28
    velocity_limit: 3.2
    position_limit: [-6.28318530718, 6.28318530718]
  - name: wrist_2_link
    joint: wrist_2_joint
    M: [[-1, 0, 9.793e-12, 0.81725],
        [0, 1, 0, 0.10915],
        [-9.793e-12, 0, -1, 0.089159000004002],
        [0, 0, 0, 1]]
    A: [0, 0, 1, 0, 0, 0]
    mass: 1.219
    inertia: [[0.111172755531, 0, 0],
              [0, 0.111172755531, 0],
              [0, 0, 0.21942]]
    effort_limit: 28
    velocity_limit: 3.2
    position_limit: [-6.28318530718, 6.28318530718]
  - name: wrist_3_link
    joint: wrist_3_joint
    M: [[-1, 0, 9.793e-12, 0.817250000000927],
        [0, 1, 0, 0.10915],
        [-9.793e-12, 0, -1, -0.005490999995998],
        [0, 0, 0, 1]]
    A: [0, 1, 0, 0, 0, 0]
    mass: 0.1879
    inertia: [[0.0171364731454, 0, 0],
              [0, 0.0171364731454, 0],
              [0, 0, 0.033822]]
    effort_limit: 28
    velocity_limit: 3.2
    position_limit: [-6.28318530718, 6.28318530718]
tip:
  name: tool0
  M: [[-1, -9.793e-12, 0, 0.817250000000927],
      [0, 4.897e-12, 1, 0.19145],
      [-9.793e-12, 1, -4.897e-12, -0.005490999995998],
      [0, 0, 0, 1]]
frames:
  - name: base_link
    parent: base
    M: [[1, 0, 0, 0],
        [0, 1, 0, 0],
        [0, 0, 1, 0],
        [0, 0, 0, 1]]
  - name: ee_link
    parent: wrist_3_link
    M: [[4.897e-12, -1, 0, 0],
        [1, 4.897e-12, 0, 0.0823],
        [0, 0, 1, 0],
        [0, 0, 0, 1]]
  - name: tool0
    parent: wrist_3_link
    M: [[1, 0, 0, 0],
        [0, 4.897e-12, 1, 0.0823],
        [0, -1, 4.897e-12, 0],
        [0, 0, 0, 1]]
