# gait_biped.yaml with OpenSim's pelvis: a fixed base and six coordinates (pelvis_tx, _ty, _tz along the ground's axes, then pelvis_tilt about z, pelvis_list about x, pelvis_rotation about y)
name: gait-biped-6dof
description: 'gait_biped.yaml with OpenSim''s pelvis: a fixed base and six coordinates
  (pelvis_tx, _ty, _tz along the ground''s axes, then pelvis_tilt about z, pelvis_list
  about x, pelvis_rotation about y)'
gravity: [0.0, -9.80665, 0.0]
links:
- name: pelvis_tx_frame
  joint: pelvis_tx
  S: [0.0, 0.0, 0.0, 1.0, 0.0, 0.0]
  M:
  - [1.0, 0.0, 0.0, 0.0]
  - [0.0, 1.0, 0.0, 0.0]
  - [0.0, 0.0, 1.0, 0.0]
  - [0.0, 0.0, 0.0, 1.0]
  mass: 0.0
  inertia: [0, 0, 0]
- name: pelvis_ty_frame
  joint: pelvis_ty
  S: [0.0, 0.0, 0.0, 0.0, 1.0, 0.0]
  M:
  - [1.0, 0.0, 0.0, 0.0]
  - [0.0, 1.0, 0.0, 0.0]
  - [0.0, 0.0, 1.0, 0.0]
  - [0.0, 0.0, 0.0, 1.0]
  mass: 0.0
  inertia: [0, 0, 0]
- name: pelvis_tz_frame
  joint: pelvis_tz
  S: [0.0, 0.0, 0.0, 0.0, 0.0, 1.0]
  M:
  - [1.0, 0.0, 0.0, 0.0]
  - [0.0, 1.0, 0.0, 0.0]
  - [0.0, 0.0, 1.0, 0.0]
  - [0.0, 0.0, 0.0, 1.0]
  mass: 0.0
  inertia: [0, 0, 0]
- name: pelvis_tilt_frame
  joint: pelvis_tilt
  S: [0.0, 0.0, 1.0, 0.0, 0.0, 0.0]
  M:
  - [1.0, 0.0, 0.0, 0.0]
  - [0.0, 1.0, 0.0, 0.0]
  - [0.0, 0.0, 1.0, 0.0]
  - [0.0, 0.0, 0.0, 1.0]
  mass: 0.0
  inertia: [0, 0, 0]
- name: pelvis_list_frame
  joint: pelvis_list
  S: [1.0, 0.0, 0.0, 0.0, 0.0, 0.0]
  M:
  - [1.0, 0.0, 0.0, 0.0]
  - [0.0, 1.0, 0.0, 0.0]
  - [0.0, 0.0, 1.0, 0.0]
  - [0.0, 0.0, 0.0, 1.0]
  mass: 0.0
  inertia: [0, 0, 0]
- name: pelvis
  joint: pelvis_rotation
  S: [0.0, 1.0, 0.0, 0.0, 0.0, 0.0]
  M:
  - [1.0, 0.0, 0.0, -0.0707]
  - [0.0, 1.0, 0.0, 0.0]
  - [0.0, 0.0, 1.0, 0.0]
  - [0.0, 0.0, 0.0, 1.0]
  mass: 11.78
  inertia: [0.1028, 0.0871, 0.0579]
- name: hip_r
  joint: hip_flexion_r
  parent: pelvis
  S: [0.0, 0.0, 1.0, -0.0661, 0.0707, 0.0]
  M:
  - [1.0, 0.0, 0.0, -0.0707]
  - [0.0, 1.0, 0.0, -0.0661]
  - [0.0, 0.0, 1.0, 0.0835]
  - [0.0, 0.0, 0.0, 1.0]
  mass: 0.0
  inertia: [0, 0, 0]
- name: femur_r
  joint: hip_adduction_r
  parent: hip_r
  S: [1.0, 0.0, 0.0, 0.0, 0.0835, 0.0661]
  M:
  - [1.0, 0.0, 0.0, -0.0707]
  - [0.0, 1.0, 0.0, -0.2361]
  - [0.0, 0.0, 1.0, 0.0835]
  - [0.0, 0.0, 0.0, 1.0]
  mass: 9.3
  inertia: [0.1339, 0.0351, 0.1412]
- name: tibia_r
  joint: knee_angle_r
  parent: femur_r
  S: [0.0, 0.0, 1.0, -0.4661, 0.0707, 0.0]
  M:
  - [1.0, 0.0, 0.0, -0.0707]
  - [0.0, 1.0, 0.0, -0.6531]
  - [0.0, 0.0, 1.0, 0.0835]
  - [0.0, 0.0, 0.0, 1.0]
  mass: 3.7
  inertia: [0.0504, 0.0051, 0.0511]
- name: calcn_r
  joint: ankle_angle_r
  parent: tibia_r
  S: [0.0, 0.0, 1.0, -0.8961, 0.0707, 0.0]
  M:
  - [1.0, 0.0, 0.0, -0.0207]
  - [0.0, 1.0, 0.0, -0.9261]
  - [0.0, 0.0, 1.0, 0.0835]
  - [0.0, 0.0, 0.0, 1.0]
  mass: 1.25
  inertia: [0.0014, 0.0039, 0.0041]
- name: hip_l
  joint: hip_flexion_l
  parent: pelvis
  S: [0.0, 0.0, 1.0, -0.0661, 0.0707, 0.0]
  M:
  - [1.0, 0.0, 0.0, -0.0707]
  - [0.0, 1.0, 0.0, -0.0661]
  - [0.0, 0.0, 1.0, -0.0835]
  - [0.0, 0.0, 0.0, 1.0]
  mass: 0.0
  inertia: [0, 0, 0]
- name: femur_l
  joint: hip_adduction_l
  parent: hip_l
  S: [-1.0, 0.0, 0.0, 0.0, 0.0835, -0.0661]
  M:
  - [1.0, 0.0, 0.0, -0.0707]
  - [0.0, 1.0, 0.0, -0.2361]
  - [0.0, 0.0, 1.0, -0.0835]
  - [0.0, 0.0, 0.0, 1.0]
  mass: 9.3
  inertia: [0.1339, 0.0351, 0.1412]
- name: tibia_l
  joint: knee_angle_l
  parent: femur_l
  S: [0.0, 0.0, 1.0, -0.4661, 0.0707, 0.0]
  M:
  - [1.0, 0.0, 0.0, -0.0707]
  - [0.0, 1.0, 0.0, -0.6531]
  - [0.0, 0.0, 1.0, -0.0835]
  - [0.0, 0.0, 0.0, 1.0]
  mass: 3.7
  inertia: [0.0504, 0.0051, 0.0511]
- name: calcn_l
  joint: ankle_angle_l
  parent: tibia_l
  S: [0.0, 0.0, 1.0, -0.8961, 0.0707, 0.0]
  M:
  - [1.0, 0.0, 0.0, -0.0207]
  - [0.0, 1.0, 0.0, -0.9261]
  - [0.0, 0.0, 1.0, -0.0835]
  - [0.0, 0.0, 0.0, 1.0]
  mass: 1.25
  inertia: [0.0014, 0.0039, 0.0041]
- name: torso
  joint: lumbar_extension
  parent: pelvis
  S: [0.0, 0.0, 1.0, 0.0815, 0.1007, 0.0]
  M:
  - [1.0, 0.0, 0.0, -0.13]
  - [0.0, 1.0, 0.0, 0.38]
  - [0.0, 0.0, 1.0, 0.0]
  - [0.0, 0.0, 0.0, 1.0]
  mass: 26.8
  inertia: [1.474, 0.7553, 1.4314]
frames:
- name: toes_r
  parent: calcn_r
  M:
  - [0.9553364891, -0.2955202067, 0.0, 0.12]
  - [0.2955202067, 0.9553364891, 0.0, -0.02]
  - [0.0, 0.0, 1.0, 0.01]
  - [0.0, 0.0, 0.0, 1.0]
