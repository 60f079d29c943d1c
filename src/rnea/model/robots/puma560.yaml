# Unimation Puma 560, the classic parameter set of Peter Corke's Robotics Toolbox
# (mdl_puma560.m, "params of 8/95"), from
#   P. Corke and B. Armstrong-Helouvry, "A search for consensus among model parameters
#   reported for the PUMA 560 robot", Proc. IEEE ICRA, San Diego, 1994, pp. 1608-1613,
# which builds on B. Armstrong, O. Khatib and J. Burdick, "The explicit dynamic model and
# inertial parameters of the PUMA 560 arm", Proc. IEEE ICRA, 1986, pp. 510-518.
#
# Published in standard Denavit-Hartenberg form (T_{i-1,i} = Rz(q_i) Tz(d_i) Tx(a_i) Rx(alpha_i)):
#   link   d        a        alpha   mass   COM r_i in DH frame i    Ixx, Iyy, Izz about the COM
#   1      0        0        +pi/2   0      (0, 0, 0)                (0, 0.35, 0)
#   2      0        0.4318   0       17.4   (-0.3638, 0.006, 0.2275) (0.13, 0.524, 0.539)
#   3      0.15005  0.0203   -pi/2   4.8    (-0.0203, -0.0141, 0.07) (0.066, 0.086, 0.0125)
#   4      0.4318   0        +pi/2   0.82   (0, 0.019, 0)            (1.8e-3, 1.3e-3, 1.8e-3)
#   5      0        0        -pi/2   0.34   (0, 0, 0)                (0.3e-3, 0.4e-3, 0.3e-3)
#   6      0        0        0       0.09   (0, 0, 0.032)            (0.15e-3, 0.15e-3, 0.04e-3)
# (SI units, products of inertia 0.) Here each {i} is DH frame i moved to the COM r_i, so M_i
# = T_{0,i} Trans(r_i) at q = 0, A_i is joint i's axis z_{i-1} seen from {i}, and `inertia`
# is the published diagonal in the DH frame's axes. {0} is DH frame 0 (z up along joint 1),
# {n+1} is DH frame 6, the flange. Joint zeros are the DH zeros (Corke's qz, the "L" pose).
#
# Not modelled: motor armature inertia Jm G^2 and friction (Corke's Jm, G, B, Tc): rnea
# computes rigid-link torques. Check: gravity torques at qn = (0, pi/4, pi, 0, pi/4, 0) are
# (0, 31.6399, 6.0351, 0, 0.0283, 0) N m, as in Corke's Robotics, Vision and Control.
#
# Two published tensors break the triangle inequality (no rigid body has them), so rnea warns
# when it loads this file: link 1's (0, 0.35, 0), harmless since link 1 has no mass and only
# ever turns about its y axis, and link 3's (0.066, 0.086, 0.0125). They are kept as published.
name: puma560
description: "Unimation Puma 560: the arm alone (no tool; Corke & Armstrong-Helouvry 1994 parameters, rigid links), tip at the flange"
gravity: [0, 0, -9.81]
links:
  - name: link1
    joint: j1
    M: [[1, 0, 0, 0],
        [0, 0, -1, 0],
        [0, 1, 0, 0],
        [0, 0, 0, 1]]
    A: [0, 1, 0, 0, 0, 0]
    mass: 0
    inertia: [0, 0.35, 0]
  - name: link2
    joint: j2
    M: [[1, 0, 0, 0.068],
        [0, 0, -1, -0.2275],
        [0, 1, 0, 0.006],
        [0, 0, 0, 1]]
    A: [0, 0, 1, -0.006, 0.068, 0]
    mass: 17.4
    inertia: [0.13, 0.524, 0.539]
  - name: link3
    joint: j3
    M: [[1, 0, 0, 0.4318],
        [0, 1, 0, -0.16415],
        [0, 0, 1, 0.07],
        [0, 0, 0, 1]]
    A: [0, -1, 0, -0.07, 0, 0]
    mass: 4.8
    inertia: [0.066, 0.086, 0.0125]
  - name: link4
    joint: j4
    M: [[1, 0, 0, 0.4521],
        [0, 0, -1, -0.15005],
        [0, 1, 0, 0.4508],
        [0, 0, 0, 1]]
    A: [0, 1, 0, 0, 0, 0]
    mass: 0.82
    inertia: [0.0018, 0.0013, 0.0018]
  - name: link5
    joint: j5
    M: [[1, 0, 0, 0.4521],
        [0, 1, 0, -0.15005],
        [0, 0, 1, 0.4318],
        [0, 0, 0, 1]]
    A: [0, -1, 0, 0, 0, 0]
    mass: 0.34
    inertia: [0.0003, 0.0004, 0.0003]
  - name: link6
    joint: j6
    M: [[1, 0, 0, 0.4521],
        [0, 1, 0, -0.15005],
        [0, 0, 1, 0.4638],
        [0, 0, 0, 1]]
    A: [0, 0, 1, 0, 0, 0]
    mass: 0.09
    inertia: [0.00015, 0.00015, 4.0e-05]
tip:
  name: flange
  M: [[1, 0, 0, 0.4521],
      [0, 1, 0, -0.15005],
      [0, 0, 1, 0.4318],
      [0, 0, 0, 1]]
