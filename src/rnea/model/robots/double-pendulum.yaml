# Imported from the URDF tests/data/urdf/double_pendulum.urdf by rnea import-urdf.
# Command: rnea import-urdf tests/data/urdf/double_pendulum.urdf --name double-pendulum -o robots/double-pendulum.yaml
# Frames: {0} is the base link's frame. Each {i} has its origin at the centre of mass of
# link i with everything fixed to it lumped in, and its axes parallel to the URDF frame of
# link i (the child link of joint i); so `inertia` is about that centre of mass, in those
# axes (each URDF inertial rotated as R I R^T and shifted by the parallel-axis theorem). A
# and M follow from the joint origins (xyz, rpy) and unit axes. {n+1} is the tip link's
# frame.
# Gravity points along the root link's -z, expressed in {0}.
name: double-pendulum
description: "Double pendulum: 2 revolute links (example-robot-data), nothing attached; URDF damping as viscous friction"
source:
  file: tests/data/urdf/double_pendulum.urdf
  robot: "2dof_planar"
  base: base_link
  tip: link2
  chain: [base_link, link1, link2]
  command: "rnea import-urdf tests/data/urdf/double_pendulum.urdf --name double-pendulum -o robots/double-pendulum.yaml"
gravity: [0, 0, -9.81]
links:
  - name: link1
    joint: joint1
    M: [[1, 0, 0, 0.0146979],
        [0, 1, 0, 2.1727e-06],
        [0, 0, 1, 0.071012],
        [0, 0, 0, 1]]
    A: [1, 0, 0, 0, -0.036012, 2.1727e-06]
    mass: 0.26703
    inertia: [[0.00040827, 1.2675e-09, 1.8738e-05],
              [1.2675e-09, 0.00038791, 3.5443e-08],
              [1.8738e-05, 3.5443e-08, 3.6421e-05]]
    viscous: 0.05
  - name: link2
    joint: joint2
    M: [[1, 0, 0, 0.0240765],
        [0, 1, 0, 1.9371e-10],
        [0, 0, 1, 0.23588],
        [0, 0, 0, 1]]
    A: [1, 0, 0, 0, -0.10088, 1.9371e-10]
    mass: 0.33238
    inertia: [[0.0011753, -3.854e-13, -2.9304e-08],
              [-3.854e-13, 0.0011666, -5.2365e-12],
              [-2.9304e-08, -5.2365e-12, 1.4553e-05]]
    viscous: 0.05
tip:
  name: link2
  M: [[1, 0, 0, 0.0290872],
      [0, 1, 0, 0],
      [0, 0, 1, 0.135],
      [0, 0, 0, 1]]
