<mujoco model="site_humanoid">
  <!-- ball_humanoid.xml with named sites (the frames of rnea's MJCF import): on a ball
       link (hand), a two-hinge body (foot sole), a jointless body welded to the foot (toe),
       the torso welded to the world, the world itself; one named like a link (head), one
       unnamed (left out). -->
  <option gravity="0 0 -9.81"/>
  <worldbody>
    <site name="world_mark" pos="0.5 0.2 0.01" quat="0.8 0 0 0.6"/>
    <body name="torso" pos="0 0 1.2">
      <geom type="box" size="0.15 0.1 0.25" mass="20"/>
      <site name="chest" pos="0.15 0 0.1" quat="0.8 0 0.6 0"/>
      <body name="head" pos="0 0 0.3">
        <joint name="neck" type="ball" pos="0 0 -0.03"/>
        <geom type="sphere" pos="0.01 0 0.1" size="0.1" mass="4"/>
        <site name="head" pos="0.08 0 0.12" quat="0.9 0.1 0.3 -0.2"/>
      </body>
      <body name="upper_arm_l" pos="0 0.18 0.2" quat="0.96 0.28 0 0">
        <joint name="shoulder_l" type="ball" pos="0 -0.02 0.01"/>
        <geom type="capsule" fromto="0 0 0 0 0.02 -0.28" size="0.04" mass="2"/>
        <body name="fore_arm_l" pos="0 0.02 -0.3">
          <joint name="elbow_l" type="hinge" axis="0 1 0" pos="0 0 0.01"/>
          <geom type="capsule" fromto="0 0 0 0.02 0 -0.25" size="0.035" mass="1.2"/>
          <body name="hand_l" pos="0.02 0 -0.27">
            <joint name="wrist_l" type="ball"/>
            <geom type="box" pos="0 0 -0.05" size="0.02 0.04 0.06" mass="0.4"/>
            <site name="tool_l" pos="0.01 -0.02 -0.11" quat="0.7 0.1 -0.7 0.2"/>
          </body>
        </body>
      </body>
      <body name="upper_arm_r" pos="0 -0.18 0.2" quat="0.96 -0.28 0 0">
        <joint name="shoulder_r" type="ball" pos="0 0.02 0.01"/>
        <geom type="capsule" fromto="0 0 0 0 -0.02 -0.28" size="0.04" mass="2"/>
        <body name="fore_arm_r" pos="0 -0.02 -0.3">
          <joint name="elbow_r" type="hinge" axis="0 1 0"/>
          <geom type="capsule" fromto="0 0 0 0.02 0 -0.25" size="0.035" mass="1.2"/>
        </body>
      </body>
      <body name="thigh_l" pos="0 0.09 -0.3">
        <joint name="hip_l" type="ball" pos="0 0 0.02"/>
        <geom type="capsule" fromto="0 0 0 0 0.01 -0.4" size="0.06" mass="6"/>
        <body name="shin_l" pos="0 0.01 -0.42">
          <joint name="knee_l" type="hinge" axis="0 1 0"/>
          <geom type="capsule" fromto="0 0 0 0 0 -0.4" size="0.05" mass="3"/>
          <body name="foot_l" pos="0 0 -0.43">
            <joint name="ankle_y_l" type="hinge" axis="0 1 0"/>
            <joint name="ankle_x_l" type="hinge" axis="1 0 0"/>
            <geom type="box" pos="0.05 0 -0.02" size="0.1 0.05 0.02" mass="1"/>
            <site name="sole_l" pos="0.05 0 -0.04" euler="0.1 -0.2 0.3"/>
            <site pos="0 0 0"/>
            <body name="toe_l" pos="0.15 0 -0.02" quat="0.95 0 0.3 0.1">
              <geom type="box" pos="0.02 0 0" size="0.02 0.05 0.02" mass="0.2"/>
              <site name="toe_tip_l" pos="0.04 0.01 -0.01" quat="0.6 0.8 0 0"/>
            </body>
          </body>
        </body>
      </body>
      <body name="thigh_r" pos="0 -0.09 -0.3">
        <joint name="hip_r" type="ball" pos="0 0 0.02"/>
        <geom type="capsule" fromto="0 0 0 0 -0.01 -0.4" size="0.06" mass="6"/>
        <body name="shin_r" pos="0 -0.01 -0.42">
          <joint name="knee_r" type="hinge" axis="0 1 0"/>
          <geom type="capsule" fromto="0 0 0 0 0 -0.4" size="0.05" mass="3"/>
        </body>
      </body>
    </body>
  </worldbody>
</mujoco>
