<?xml version="1.0"?>
<!-- Inertias as vendors publish them: a point mass (mass with an all-zero
     tensor, like a sensor or a fingertip pad) and a tensor with rounding
     residue beside zero moments (the iCub head's ixz="2.40741e-35"). -->
<robot name="as_published">
  <link name="base_link"/>
  <link name="arm">
    <inertial>
      <origin xyz="0.2 0 0"/>
      <mass value="1.5"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.02"/>
    </inertial>
  </link>
  <link name="head">
    <inertial>
      <origin xyz="0.05 0 0.01"/>
      <mass value="0.3"/>
      <inertia ixx="0" ixy="0" ixz="2.40741e-35" iyy="0" iyz="0" izz="0"/>
    </inertial>
  </link>
  <link name="pad">
    <inertial>
      <origin xyz="0.02 0 0"/>
      <mass value="0.05"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>
    </inertial>
  </link>
  <joint name="shoulder" type="revolute">
    <parent link="base_link"/>
    <child link="arm"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="10" velocity="1"/>
  </joint>
  <joint name="neck" type="revolute">
    <parent link="arm"/>
    <child link="head"/>
    <origin xyz="0.4 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="10" velocity="1"/>
  </joint>
  <joint name="pad_fixed" type="fixed">
    <parent link="head"/>
    <child link="pad"/>
    <origin xyz="0.1 0 0"/>
  </joint>
</robot>
