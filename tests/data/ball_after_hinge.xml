<!-- A hinge then a ball joint in one body (MuJoCo allows no rotation after a ball). -->
<mujoco model="multi">
  <option gravity="0 0 -9.81"/>
  <worldbody>
    <body name="a" pos="0 0 1" quat="0.9 0.2 0.1 0.3">
      <joint name="ba" type="ball" pos="0.01 0.02 0.03"/>
      <geom type="box" pos="0.1 0 -0.2" size="0.02 0.03 0.2" mass="1.3"/>
      <body name="c" pos="0 0 -0.4">
        <joint name="hc" type="hinge" axis="1 0 0"/>
        <joint name="bc" type="ball" pos="0 0.02 0"/>
        <geom type="sphere" pos="0 0.05 -0.1" size="0.05" mass="0.6"/>
      </body>
    </body>
  </worldbody>
</mujoco>
