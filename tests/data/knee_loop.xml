<!-- A knee as a crossed four-bar: the thigh on a hip hinge, the shank carried by a front
     link and closed on a back link by an equality connect (tests/test_loops.py). -->
<mujoco model="knee">
  <option gravity="0 0 -9.81"/>
  <worldbody>
    <body name="thigh" pos="0 0 1">
      <joint name="hip" type="hinge" axis="0 1 0"/>
      <geom type="capsule" fromto="0 0 0 0 0 -0.4" size="0.04" mass="3"/>
      <body name="front" pos="0.03 0 -0.4">
        <joint name="front" type="hinge" axis="0 1 0"/>
        <geom type="capsule" fromto="0 0 0 -0.05 0 -0.06" size="0.01" mass="0.2"/>
        <body name="shank" pos="-0.05 0 -0.06">
          <joint name="shank" type="hinge" axis="0 1 0"/>
          <geom type="capsule" fromto="0 0 0 0.01 0 -0.4" size="0.03" mass="2"/>
        </body>
      </body>
      <body name="back" pos="-0.03 0 -0.4">
        <joint name="back" type="hinge" axis="0 1 0"/>
        <geom type="capsule" fromto="0 0 0 0.05 0 -0.06" size="0.01" mass="0.2"/>
      </body>
    </body>
  </worldbody>
  <equality>
    <connect name="cross" body1="back" body2="shank" anchor="0.05 0 -0.06"/>
  </equality>
  <actuator>
    <motor name="hip" joint="hip"/>
    <motor name="knee" joint="front"/>
  </actuator>
</mujoco>
