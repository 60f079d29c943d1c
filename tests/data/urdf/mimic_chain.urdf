<?xml version="1.0"?>
<!-- A tree with a chain of mimic joints, offsets and negative multipliers (rnea tests: tests/test_mimic.py). -->
<robot name="mimic_chain">
  <link name="base"/>
  <link name="l1"><inertial><origin xyz="0.0769786 0.0531417 -0.0935603" rpy="-0.899601 -0.34117 0.752008"/><mass value="1.77775"/><inertia ixx="0.0793396" ixy="0" ixz="0" iyy="0.0727097" iyz="0" izz="0.0894404"/></inertial></link>
  <link name="l2"><inertial><origin xyz="0.0636167 0.0633484 -0.0854558" rpy="0.925155 -0.312584 -0.645008"/><mass value="0.994005"/><inertia ixx="0.0656752" ixy="0" ixz="0" iyy="0.0455567" iyz="0" izz="0.0414616"/></inertial></link>
  <link name="l3"><inertial><origin xyz="-0.0311874 -0.0556325 0.0206176" rpy="-0.828833 0.469648 -0.042955"/><mass value="0.723009"/><inertia ixx="0.0705438" ixy="0" ixz="0" iyy="0.0981982" iyz="0" izz="0.0711588"/></inertial></link>
  <link name="l4"><inertial><origin xyz="0.0921622 -0.0828461 -0.0323012" rpy="-0.711579 -0.0500986 0.867923"/><mass value="1.85059"/><inertia ixx="0.0788012" ixy="0" ixz="0" iyy="0.0846365" iyz="0" izz="0.0678996"/></inertial></link>
  <link name="l5"><inertial><origin xyz="0.0931903 0.0303941 0.0119386" rpy="-0.614685 0.727603 0.7193"/><mass value="0.698594"/><inertia ixx="0.055259" ixy="0" ixz="0" iyy="0.0502129" iyz="0" izz="0.0801141"/></inertial></link>
  <link name="l6"><inertial><origin xyz="0.0212264 0.00638586 0.0991088" rpy="0.872935 0.730632 0.963525"/><mass value="1.94381"/><inertia ixx="0.048989" ixy="0" ixz="0" iyy="0.0400359" iyz="0" izz="0.0445464"/></inertial></link>
  <link name="m1"><inertial><origin xyz="0.0932923 0.0341861 0.0641428" rpy="0.407645 0.787715 -0.599039"/><mass value="1.29054"/><inertia ixx="0.0568261" ixy="0" ixz="0" iyy="0.0658786" iyz="0" izz="0.0413328"/></inertial></link>
  <link name="m2"><inertial><origin xyz="-0.090024 -0.0543835 0.0510625" rpy="0.882227 0.298253 0.372608"/><mass value="1.82556"/><inertia ixx="0.0583104" ixy="0" ixz="0" iyy="0.0690066" iyz="0" izz="0.0754392"/></inertial></link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><origin xyz="-0.20616 0.243969 -0.238091" rpy="-0.788501 -0.929804 0.200903"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="100" velocity="10"/></joint>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/><origin xyz="0.00740362 -0.0685761 0.0524154" rpy="0.521166 0.147711 0.524757"/><axis xyz="0 1 0"/><limit lower="-3" upper="3" effort="100" velocity="10"/></joint>
  <joint name="j3" type="revolute"><parent link="l2"/><child link="l3"/><origin xyz="-0.0683927 0.234811 0.0505977" rpy="-0.675094 -0.08449 0.410823"/><axis xyz="1 0 0"/><limit lower="-3" upper="3" effort="100" velocity="10"/><mimic joint="j2" multiplier="2.0" offset="0.3"/></joint>
  <joint name="j4" type="prismatic"><parent link="l3"/><child link="l4"/><origin xyz="0.168086 -0.22988 0.153202" rpy="0.276772 0.267334 0.777489"/><axis xyz="1 1 0"/><limit lower="-3" upper="3" effort="100" velocity="10"/></joint>
  <joint name="j5" type="revolute"><parent link="l4"/><child link="l5"/><origin xyz="-0.121505 -0.107255 0.123405" rpy="0.647411 0.0310865 -0.774189"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="100" velocity="10"/><mimic joint="j3" multiplier="-0.5" offset="0.1"/></joint>
  <joint name="j6" type="revolute"><parent link="l5"/><child link="l6"/><origin xyz="-0.152589 -0.0999684 -0.00991766" rpy="0.525189 -0.386736 0.736846"/><axis xyz="0 1 1"/><limit lower="-3" upper="3" effort="100" velocity="10"/><mimic joint="j5" multiplier="1.5" offset="-0.2"/></joint>
  <joint name="k1" type="prismatic"><parent link="l1"/><child link="m1"/><origin xyz="-0.0260061 0.128849 0.217869" rpy="-0.64049 -0.774574 0.794448"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="100" velocity="10"/><mimic joint="j4" multiplier="0.7" offset="0.05"/></joint>
  <joint name="k2" type="revolute"><parent link="m1"/><child link="m2"/><origin xyz="-0.260145 0.0289584 -0.103848" rpy="-0.932462 0.162825 -0.88858"/><axis xyz="1 0 0"/><limit lower="-3" upper="3" effort="100" velocity="10"/></joint>
</robot>
