<?xml version="1.0"?>
<!--
  The planar two-link arm of models/planar_2link.toml (standard DH), as a
  URDF. Each URDF link frame is the DH frame of the previous row turned by
  its joint (link_i = DH frame i-1 times Rz(q_i)), so a joint's origin is
  the previous row's constant part Tz(d) Tx(a) Rx(alpha): here Tx(L1).
  The fixed joint `tool` puts the frame `link2_tip` (the DH frame `link2`)
  at the far end of link 2. The centres of mass move by a along x into
  these frames (lc - L + L = lc); the tensors are unchanged (alpha = 0).
  models/urdf/planar_2link.toml reads this file with `urdf = "..."`.
-->
<robot name="planar_2link_urdf">
  <link name="base"/>
  <link name="link1">
    <inertial>
      <origin xyz="0.5 0 0" rpy="0 0 0"/>
      <mass value="1.2"/>
      <inertia ixx="0.00024" ixy="0" ixz="0" iyy="0.10012" iyz="0" izz="0.10012"/>
    </inertial>
    <visual>
      <geometry><mesh filename="package://planar_2link/meshes/link1.stl"/></geometry>
    </visual>
  </link>
  <link name="link2">
    <inertial>
      <origin xyz="0.4 0 0" rpy="0 0 0"/>
      <mass value="0.9"/>
      <inertia ixx="0.00018" ixy="0" ixz="0" iyy="0.04809" iyz="0" izz="0.04809"/>
    </inertial>
    <collision>
      <geometry><mesh filename="package://planar_2link/meshes/link2.dae"/></geometry>
    </collision>
  </link>
  <link name="link2_tip"/>
  <joint name="q1" type="continuous">
    <parent link="base"/>
    <child link="link1"/>
    <axis xyz="0 0 1"/>
  </joint>
  <joint name="q2" type="continuous">
    <origin xyz="1.0 0 0" rpy="0 0 0"/>
    <parent link="link1"/>
    <child link="link2"/>
    <axis xyz="0 0 1"/>
  </joint>
  <joint name="tool" type="fixed">
    <origin xyz="0.8 0 0" rpy="0 0 0"/>
    <parent link="link2"/>
    <child link="link2_tip"/>
  </joint>
</robot>
