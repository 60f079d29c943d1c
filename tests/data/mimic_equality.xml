<mujoco model="mimic_equality">
  <!-- A gripper-like tree: finger_r follows finger_l by a joint equality (linear polycoef),
       and a second follower with an offset; hinge j1 and slides. -->
  <option gravity="0 0 -9.81"/>
  <worldbody>
    <body name="arm" pos="0 0 0.5">
      <joint name="j1" type="hinge" axis="0 1 0"/>
      <geom type="capsule" fromto="0 0 0 0.3 0 0" size="0.03" mass="1"/>
      <body name="finger_l" pos="0.3 0.02 0" quat="0.9 0.1 0.2 0">
        <joint name="finger_l" type="slide" axis="0 1 0"/>
        <geom type="box" pos="0.03 0 0" size="0.03 0.005 0.01" mass="0.1"/>
      </body>
      <body name="finger_r" pos="0.3 -0.02 0">
        <joint name="finger_r" type="slide" axis="0 -1 0" ref="0.01"/>
        <geom type="box" pos="0.03 0 0" size="0.03 0.005 0.01" mass="0.12"/>
      </body>
      <body name="flap" pos="0.15 0 0.05">
        <joint name="flap" type="hinge" axis="1 0 0"/>
        <geom type="box" pos="0 0 0.03" size="0.01 0.02 0.03" mass="0.05"/>
      </body>
    </body>
  </worldbody>
  <equality>
    <joint name="couple" joint1="finger_r" joint2="finger_l" polycoef="0 1 0 0 0"/>
    <joint name="flapper" joint1="flap" joint2="finger_r" polycoef="0.2 -3 0 0 0"/>
  </equality>
</mujoco>
