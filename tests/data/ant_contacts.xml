<!-- A small ant for the contact tests: a free torso, four legs of a hip (yaw) and a knee
     each, point-like feet (small spheres, condim 3: a force only) on a floor; motors on every
     joint. Springs, damping, armature and friction loss are off, so that M qacc + c =
     qfrc_actuator + J^T f_contact holds for MuJoCo's rows. -->
<mujoco model="ant_contacts">
  <option timestep="0.001" integrator="Euler"/>
  <default>
    <joint damping="0" armature="0" limited="false"/>
    <geom contype="0" conaffinity="0" density="500" condim="3"/>
    <motor ctrllimited="false"/>
  </default>
  <worldbody>
    <geom name="floor" type="plane" size="5 5 0.1" contype="1" conaffinity="1" friction="1 0.005 0.0001"/>
    <body name="torso" pos="0 0 0.35">
      <freejoint name="root"/>
      <geom type="sphere" size="0.15" mass="6"/>
      <body name="fl_hip" pos="0.14 0.14 0" quat="0.92387953 0 0 0.38268343">
        <joint name="fl_yaw" type="hinge" axis="0 0 1"/>
        <geom type="capsule" fromto="0 0 0 0.2 0 0" size="0.03" mass="0.5"/>
        <body name="fl_shank" pos="0.2 0 0">
          <joint name="fl_knee" type="hinge" axis="0 1 0"/>
          <geom type="capsule" fromto="0 0 0 0.15 0 -0.3" size="0.025" mass="0.4"/>
          <geom name="fl_foot" type="sphere" size="0.015" pos="0.15 0 -0.3" mass="0.05" contype="1" conaffinity="1"/>
        </body>
      </body>
      <body name="fr_hip" pos="0.14 -0.14 0" quat="0.92387953 0 0 -0.38268343">
        <joint name="fr_yaw" type="hinge" axis="0 0 1"/>
        <geom type="capsule" fromto="0 0 0 0.2 0 0" size="0.03" mass="0.5"/>
        <body name="fr_shank" pos="0.2 0 0">
          <joint name="fr_knee" type="hinge" axis="0 1 0"/>
          <geom type="capsule" fromto="0 0 0 0.15 0 -0.3" size="0.025" mass="0.4"/>
          <geom name="fr_foot" type="sphere" size="0.015" pos="0.15 0 -0.3" mass="0.05" contype="1" conaffinity="1"/>
        </body>
      </body>
      <body name="hl_hip" pos="-0.14 0.14 0" quat="0.38268343 0 0 0.92387953">
        <joint name="hl_yaw" type="hinge" axis="0 0 1"/>
        <geom type="capsule" fromto="0 0 0 0.2 0 0" size="0.03" mass="0.5"/>
        <body name="hl_shank" pos="0.2 0 0">
          <joint name="hl_knee" type="hinge" axis="0 1 0"/>
          <geom type="capsule" fromto="0 0 0 0.15 0 -0.3" size="0.025" mass="0.4"/>
          <geom name="hl_foot" type="sphere" size="0.015" pos="0.15 0 -0.3" mass="0.05" contype="1" conaffinity="1"/>
        </body>
      </body>
      <body name="hr_hip" pos="-0.14 -0.14 0" quat="0.38268343 0 0 -0.92387953">
        <joint name="hr_yaw" type="hinge" axis="0 0 1"/>
        <geom type="capsule" fromto="0 0 0 0.2 0 0" size="0.03" mass="0.5"/>
        <body name="hr_shank" pos="0.2 0 0">
          <joint name="hr_knee" type="hinge" axis="0 1 0"/>
          <geom type="capsule" fromto="0 0 0 0.15 0 -0.3" size="0.025" mass="0.4"/>
          <geom name="hr_foot" type="sphere" size="0.015" pos="0.15 0 -0.3" mass="0.05" contype="1" conaffinity="1"/>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor joint="fl_yaw"/> <motor joint="fl_knee"/> <motor joint="fr_yaw"/> <motor joint="fr_knee"/>
    <motor joint="hl_yaw"/> <motor joint="hl_knee"/> <motor joint="hr_yaw"/> <motor joint="hr_knee"/>
  </actuator>
</mujoco>
