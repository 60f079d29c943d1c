<mujoco model="ball_chain">
  <!-- Three ball joints in a pendulum chain, off-centre bodies; a hinge at the end. -->
  <option gravity="0.3 -0.2 -9.81"/>
  <worldbody>
    <body name="b1" pos="0 0 1" quat="0.9 0.1 0.3 -0.2">
      <joint name="s1" type="ball" pos="0.02 -0.01 0.03"/>
      <geom type="capsule" fromto="0 0 0 0.1 0.05 -0.4" size="0.03" mass="1.2"/>
      <body name="b2" pos="0.1 0.05 -0.4" quat="0.8 -0.2 0.1 0.4">
        <joint name="s2" type="ball"/>
        <geom type="box" pos="0.05 0 -0.15" size="0.03 0.04 0.15" mass="0.8"/>
        <body name="b3" pos="0.05 0 -0.3">
          <joint name="s3" type="ball" pos="0 0.01 0"/>
          <geom type="ellipsoid" pos="0 0.02 -0.1" size="0.03 0.05 0.1" mass="0.5"/>
          <body name="b4" pos="0 0 -0.2">
            <joint name="h4" type="hinge" axis="0.3 0.9 0.1"/>
            <geom type="box" pos="0.02 0 -0.05" size="0.02 0.02 0.05" mass="0.3"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
</mujoco>
