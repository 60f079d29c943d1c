<!-- A small humanoid for the contact tests: a free torso with two arms (a shoulder hinge
     each), two legs of a ball hip, a knee and an ankle (pitch, roll) each, box feet on a
     floor; motors on every joint (three on a ball, one per axis of its child frame).
     Springs, damping, armature and friction loss are off, so that M qacc + c =
     qfrc_actuator + J^T f_contact holds for MuJoCo's rows. -->
<mujoco model="humanoid_contacts">
  <option timestep="0.001" integrator="Euler"/>
  <default>
    <joint damping="0" armature="0" limited="false"/>
    <geom contype="0" conaffinity="0" density="500"/>
    <motor ctrllimited="false"/>
  </default>
  <worldbody>
    <geom name="floor" type="plane" size="5 5 0.1" contype="1" conaffinity="1" friction="1 0.005 0.0001"/>
    <body name="torso" pos="0 0 0.93">
      <freejoint name="root"/>
      <geom type="box" size="0.1 0.15 0.22" pos="0 0 0.17" mass="14"/>
      <geom type="sphere" size="0.09" pos="0 0 0.5" mass="3"/>
      <body name="left_arm" pos="0 0.2 0.35">
        <joint name="left_shoulder" type="hinge" axis="0 1 0"/>
        <geom type="capsule" fromto="0 0 0 0 0 -0.45" size="0.035" mass="2"/>
      </body>
      <body name="right_arm" pos="0 -0.2 0.35">
        <joint name="right_shoulder" type="hinge" axis="0 1 0"/>
        <geom type="capsule" fromto="0 0 0 0 0 -0.45" size="0.035" mass="2"/>
      </body>
      <body name="left_thigh" pos="0 0.09 -0.05">
        <joint name="left_hip" type="ball"/>
        <geom type="capsule" fromto="0 0 0 0 0 -0.38" size="0.05" mass="3"/>
        <body name="left_shank" pos="0 0 -0.4">
          <joint name="left_knee" type="hinge" axis="0 1 0"/>
          <geom type="capsule" fromto="0 0 0 0 0 -0.38" size="0.04" mass="2"/>
          <body name="left_foot" pos="0 0 -0.42">
            <joint name="left_ankle_y" type="hinge" axis="0 1 0"/>
            <joint name="left_ankle_x" type="hinge" axis="1 0 0"/>
            <geom name="left_sole" type="box" size="0.1 0.05 0.02" pos="0.03 0 -0.02" mass="0.8" contype="1" conaffinity="1"/>
          </body>
        </body>
      </body>
      <body name="right_thigh" pos="0 -0.09 -0.05">
        <joint name="right_hip" type="ball"/>
        <geom type="capsule" fromto="0 0 0 0 0 -0.38" size="0.05" mass="3"/>
        <body name="right_shank" pos="0 0 -0.4">
          <joint name="right_knee" type="hinge" axis="0 1 0"/>
          <geom type="capsule" fromto="0 0 0 0 0 -0.38" size="0.04" mass="2"/>
          <body name="right_foot" pos="0 0 -0.42">
            <joint name="right_ankle_y" type="hinge" axis="0 1 0"/>
            <joint name="right_ankle_x" type="hinge" axis="1 0 0"/>
            <geom name="right_sole" type="box" size="0.1 0.05 0.02" pos="0.03 0 -0.02" mass="0.8" contype="1" conaffinity="1"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor joint="left_shoulder"/> <motor joint="right_shoulder"/>
    <motor joint="left_hip" gear="1 0 0 0 0 0"/> <motor joint="left_hip" gear="0 1 0 0 0 0"/> <motor joint="left_hip" gear="0 0 1 0 0 0"/>
    <motor joint="left_knee"/> <motor joint="left_ankle_y"/> <motor joint="left_ankle_x"/>
    <motor joint="right_hip" gear="1 0 0 0 0 0"/> <motor joint="right_hip" gear="0 1 0 0 0 0"/> <motor joint="right_hip" gear="0 0 1 0 0 0"/>
    <motor joint="right_knee"/> <motor joint="right_ankle_y"/> <motor joint="right_ankle_x"/>
  </actuator>
</mujoco>
