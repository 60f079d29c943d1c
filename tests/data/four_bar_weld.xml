<!-- A four-bar in the xz plane as a chain of four hinges (crank, coupler, rocker, and a
     stub at the ground pivot C) whose stub is welded to the world: a weld loop
     (tests/test_loops.py). -->
<mujoco model="four-bar-weld">
  <option gravity="0 0 -9.81"/>
  <worldbody>
    <body name="crank">
      <joint name="crank" type="hinge" axis="0 1 0"/>
      <geom type="capsule" fromto="0 0 0 0 0 0.2" size="0.02" mass="0.5"/>
      <body name="coupler" pos="0 0 0.2">
        <joint name="coupler" type="hinge" axis="0 1 0"/>
        <geom type="capsule" fromto="0 0 0 0.6 0 0.8" size="0.02" mass="2"/>
        <body name="rocker" pos="0.6 0 0.8">
          <joint name="rocker" type="hinge" axis="0 1 0"/>
          <geom type="capsule" fromto="0 0 0 0 0 -1" size="0.02" mass="1.5"/>
          <body name="stub" pos="0 0 -1">
            <joint name="stub" type="hinge" axis="0 1 0"/>
            <geom type="sphere" size="0.03" mass="0.1"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <equality>
    <weld name="ground" body1="stub"/>
  </equality>
  <actuator>
    <motor name="crank" joint="crank"/>
  </actuator>
</mujoco>
