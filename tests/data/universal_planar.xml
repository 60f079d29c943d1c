<mujoco model="universal_planar">
  <!-- A universal joint (two hinges at one point of one body) and a planar joint (slide,
       slide, hinge in one body), each carrying a hinged child. -->
  <option gravity="0.1 0.2 -9.81"/>
  <worldbody>
    <body name="cross" pos="0 0 1" quat="0.95 0.1 -0.2 0.2">
      <joint name="u_1" type="hinge" axis="1 0 0" pos="0.01 0.02 -0.03"/>
      <joint name="u_2" type="hinge" axis="0 0.6 0.8" pos="0.01 0.02 -0.03"/>
      <geom type="box" pos="0.02 0.01 -0.2" size="0.03 0.04 0.2" mass="1.5"/>
      <body name="tip" pos="0 0 -0.4">
        <joint name="t" type="hinge" axis="0 1 0"/>
        <geom type="capsule" fromto="0 0 0 0.1 0 -0.2" size="0.02" mass="0.5"/>
      </body>
    </body>
    <body name="slider" pos="0.5 0 0.2" quat="0.9 0 0.3 0.3">
      <joint name="p_x" type="slide" axis="1 0 0"/>
      <joint name="p_y" type="slide" axis="0 1 0"/>
      <joint name="p_theta" type="hinge" axis="0 0 1" pos="0.03 -0.02 0"/>
      <geom type="box" pos="0.05 0.02 0" size="0.1 0.05 0.03" mass="2"/>
      <body name="arm" pos="0.2 0 0">
        <joint name="a" type="hinge" axis="0 0 1"/>
        <geom type="capsule" fromto="0 0 0 0.2 0.05 0" size="0.02" mass="0.4"/>
      </body>
    </body>
  </worldbody>
</mujoco>
