# Imported from the URDF tests/data/urdf/panda.urdf by rnea import-urdf.
# Command: rnea import-urdf tests/data/urdf/panda.urdf --tip panda_hand_tcp --name panda --lock -o robots/panda.yaml
# Frames: {0} is the base link's frame. Each {i} has its origin at the centre of mass of
# link i with everything fixed to it lumped in, and its axes parallel to the URDF frame of
# link i (the child link of joint i); so `inertia` is about that centre of mass, in those
# axes (each URDF inertial rotated as R I R^T and shifted by the parallel-axis theorem). A
# and M follow from the joint origins (xyz, rpy) and unit axes. {n+1} is the tip link's
# frame.
# Gravity points along the root link's -z, expressed in {0}.
name: panda
description: "Franka Emika Panda: arm + Franka Hand (0.76 kg, lumped into link 7, fingers at 0), tip at the hand TCP; URDF damping as viscous friction"
source:
  file: tests/data/urdf/panda.urdf
  robot: panda
  base: panda_link0
  tip: panda_hand_tcp
  chain: [panda_link0, panda_link1, panda_link2, panda_link3, panda_link4, panda_link5,
          panda_link6, panda_link7, panda_link8, panda_hand, panda_hand_tcp]
  locked: [panda_finger_joint1, panda_finger_joint2]
  command: "rnea import-urdf tests/data/urdf/panda.urdf --tip panda_hand_tcp --name panda --lock -o robots/panda.yaml"
gravity: [0, 0, -9.81]
links:
  - name: panda_link1
    joint: panda_joint1
    M: [[1, 0, 0, 0.003875],
        [0, 1, 0, 0.002081],
        [0, 0, 1, 0.28538],
        [0, 0, 0, 1]]
    A: [0, 0, 1, -0.002081, 0.003875, 0]
    mass: 4.970684
    inertia: [[0.70337, -0.000139, 0.006772],
              [-0.000139, 0.70661, 0.019169],
              [0.006772, 0.019169, 0.009117]]
    effort_limit: 87
    velocity_limit: 2.175
    position_limit: [-2.8973, 2.8973]
    viscous: 0.003
  - name: panda_link2
    joint: panda_joint2
    M: [[1, 0, 0, -0.003141],
        [0, 0, 1, 0.003495],
        [0, -1, 0, 0.36172],
        [0, 0, 0, 1]]
    A: [0, 0, 1, 0.02872, -0.003141, 0]
    mass: 0.646926
    inertia: [[0.007962, -0.003925, 0.010254],
              [-0.003925, 0.02811, 0.000704],
              [0.010254, 0.000704, 0.025995]]
    effort_limit: 87
    velocity_limit: 2.175
    position_limit: [-1.7628, 1.7628]
    viscous: 0.003
  - name: panda_link3
    joint: panda_joint3
    M: [[1, 0, 0, 0.027518],
        [0, 1, 0, 0.039252],
        [0, 0, 1, 0.582498],
        [0, 0, 0, 1]]
    A: [0, 0, 1, -0.039252, 0.027518, 0]
    mass: 3.228604
    inertia: [[0.037242, -0.004761, -0.011396],
              [-0.004761, 0.036155, -0.012805],
              [-0.011396, -0.012805, 0.01083]]
    effort_limit: 87
    velocity_limit: 2.175
    position_limit: [-2.8973, 2.8973]
    viscous: 0.003
  - name: panda_link4
    joint: panda_joint4
    M: [[1, 0, 0, 0.02933],
        [0, 0, -1, -0.027454],
        [0, 1, 0, 0.753419],
        [0, 0, 0, 1]]
    A: [0, 0, 1, -0.104419, -0.05317, 0]
    mass: 3.587895
    inertia: [[0.025853, 0.007796, -0.001332],
              [0.007796, 0.019552, 0.008641],
              [-0.001332, 0.008641, 0.028323]]
    effort_limit: 87
    velocity_limit: 2.175
    position_limit: [-3.0718, -0.0698]
    viscous: 0.003
  - name: panda_link5
    joint: panda_joint5
    M: [[1, 0, 0, -0.011953],
        [0, 1, 0, 0.041065],
        [0, 0, 1, 0.994563],
        [0, 0, 0, 1]]
    A: [0, 0, 1, -0.041065, -0.011953, 0]
    mass: 1.225946
    inertia: [[0.035549, -0.002117, -0.004037],
              [-0.002117, 0.029474, 0.000229],
              [-0.004037, 0.000229, 0.008627]]
    effort_limit: 12
    velocity_limit: 2.61
    position_limit: [-2.8973, 2.8973]
    viscous: 0.003
  - name: panda_link6
    joint: panda_joint6
    M: [[1, 0, 0, 0.060149],
        [0, 0, -1, 0.010517],
        [0, 1, 0, 1.018883],
        [0, 0, 0, 1]]
    A: [0, 0, 1, 0.014117, 0.060149, 0]
    mass: 1.666555
    inertia: [[0.001964, 0.000109, -0.001158],
              [0.000109, 0.004354, 0.000341],
              [-0.001158, 0.000341, 0.005433]]
    effort_limit: 12
    velocity_limit: 2.61
    position_limit: [-0.0175, 3.7525]
    viscous: 0.003
  - name: panda_link7
    joint: panda_joint7
    M: [[1, 0, 0, 0.089720874297629],
        [0, -1, 0, -0.001360354417161],
        [0, 0, -1, 0.932514718851344],
        [0, 0, 0, 1]]
    A: [0, 0, 1, -0.001360354417161, 0.001720874297629, 0]
    mass: 1.495522
    inertia: [[0.01652985371263463, 0.00039489229711918, -0.0007066957106145],
              [0.00039489229711918, 0.01410724864216184, -0.0010511053270467],
              [-0.0007066957106145, -0.0010511053270467, 0.00667695555664096]]
    effort_limit: 12
    velocity_limit: 2.61
    position_limit: [-2.8973, 2.8973]
    viscous: 0.003
tip:
  name: panda_hand_tcp
  M: [[0.707106781186548, 0.707106781186547, 0, 0.088],
      [0.707106781186547, -0.707106781186548, 0, 0],
      [0, 0, -1, 0.8226],
      [0, 0, 0, 1]]
frames:
  - name: panda_link8
    parent: panda_link7
    M: [[1, 0, 0, -0.001720874297628655],
        [0, 1, 0, -0.00136035441716123],
        [0, 0, 1, 0.00651471885134414],
        [0, 0, 0, 1]]
  - name: panda_hand
    parent: panda_link7
    M: [[0.707106781186548, 0.707106781186547, 0, -0.001720874297628655],
        [-0.707106781186547, 0.707106781186548, 0, -0.00136035441716123],
        [0, 0, 1, 0.00651471885134414],
        [0, 0, 0, 1]]
  - name: panda_hand_tcp
    parent: panda_link7
    M: [[0.707106781186548, 0.707106781186547, 0, -0.0017208742976287],
        [-0.707106781186547, 0.707106781186548, 0, -0.0013603544171612],
        [0, 0, 1, 0.1099147188513442],
        [0, 0, 0, 1]]
  - name: panda_leftfinger
    parent: panda_link7
    M: [[0.707106781186548, 0.707106781186547, 0, -0.0017208742976287],
        [-0.707106781186547, 0.707106781186548, 0, -0.0013603544171612],
        [0, 0, 1, 0.0649147188513441],
        [0, 0, 0, 1]]
  - name: panda_rightfinger
    parent: panda_link7
    M: [[0.707106781186548, 0.707106781186547, 0, -0.0017208742976287],
        [-0.707106781186547, 0.707106781186548, 0, -0.0013603544171612],
        [0, 0, 1, 0.0649147188513441],
        [0, 0, 0, 1]]
