<!-- A small humanoid-like walker for the contact tests: a free torso, two legs of a hip
     (pitch, roll), a knee and an ankle each, box feet on a floor; motors on every joint.
     Springs, damping, armature and friction loss are off, so that M qacc + c =
     qfrc_actuator + J^T f_contact holds for MuJoCo's rows. -->
<mujoco model="walker_contacts">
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
      <geom type="box" size="0.1 0.15 0.2" pos="0 0 0.15" mass="12"/>
      <body name="left_thigh" pos="0 0.09 -0.05">
        <joint name="left_hip_y" type="hinge" axis="0 1 0"/>
        <joint name="left_hip_x" type="hinge" axis="1 0 0"/>
        <geom type="capsule" fromto="0 0 0 0 0 -0.38" size="0.05" mass="3"/>
        <body name="left_shank" pos="0 0 -0.4">
          <joint name="left_knee" type="hinge" axis="0 1 0"/>
          <geom type="capsule" fromto="0 0 0 0 0 -0.38" size="0.04" mass="2"/>
          <body name="left_foot" pos="0 0 -0.42">
            <joint name="left_ankle" type="hinge" axis="0 1 0"/>
            <geom name="left_sole" type="box" size="0.1 0.05 0.02" pos="0.03 0 -0.02" mass="0.8" contype="1" conaffinity="1"/>
          </body>
        </body>
      </body>
      <body name="right_thigh" pos="0 -0.09 -0.05">
        <joint name="right_hip_y" type="hinge" axis="0 1 0"/>
        <joint name="right_hip_x" type="hinge" axis="1 0 0"/>
        <geom type="capsule" fromto="0 0 0 0 0 -0.38" size="0.05" mass="3"/>
        <body name="right_shank" pos="0 0 -0.4">
          <joint name="right_knee" type="hinge" axis="0 1 0"/>
          <geom type="capsule" fromto="0 0 0 0 0 -0.38" size="0.04" mass="2"/>
          <body name="right_foot" pos="0 0 -0.42">
            <joint name="right_ankle" type="hinge" axis="0 1 0"/>
            <geom name="right_sole" type="box" size="0.1 0.05 0.02" pos="0.03 0 -0.02" mass="0.8" contype="1" conaffinity="1"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor joint="left_hip_y"/> <motor joint="left_hip_x"/> <motor joint="left_knee"/> <motor joint="left_ankle"/>
    <motor joint="right_hip_y"/> <motor joint="right_hip_x"/> <motor joint="right_knee"/> <motor joint="right_ankle"/>
  </actuator>
</mujoco>
