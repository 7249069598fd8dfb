<?xml version="1.0"?>
<!--
  The PUMA 560 of models/puma560.toml (standard DH; dynamics of Corke's
  mdl_puma560 after Armstrong, Khatib & Burdick 1986 and Corke &
  Armstrong-Helouvry 1994) as a URDF, link inertias included (the motor
  inertias and friction of the model file have no URDF field).

  Each URDF link frame link_i is the DH frame i-1 turned by its joint
  (DH frame i-1 times Rz(q_i)); the origin of joint i+1 is the constant
  part of DH row i, Tz(d_i) Tx(a_i) Rx(alpha_i): xyz = (a_i, 0, d_i),
  rpy = (alpha_i, 0, 0). The fixed joint `flange` gives the DH frame 6.

  The inertial data are the model file's, given in the DH frame i: the
  inertial origin is that frame (rpy = (alpha_i, 0, 0), so URDF rotates the
  published principal tensor into the link frame) with xyz the centre of
  mass in link_i: (a_i, 0, d_i) + Rx(alpha_i) c_i.

  Link 1 turns about its z axis only, so only izz of its tensor acts; the
  published set gives that moment alone (0.35 kg m^2) and a mass of 0.
  URDF tensors are positive definite, so ixx and iyy are set to 0.35 too,
  which changes no kinematic or dynamic quantity.

  Joint limits are the model file's, in rad; effort and velocity limits
  are not part of the published set and are left out.
-->
<robot name="puma560_urdf">
  <link name="base"/>

  <link name="link1">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0"/>
      <inertia ixx="0.35" ixy="0" ixz="0" iyy="0.35" iyz="0" izz="0.35"/>
    </inertial>
  </link>
  <joint name="q1" type="revolute">
    <parent link="base"/>
    <child link="link1"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.792526803190927" upper="2.792526803190927"/>
  </joint>

  <link name="link2">
    <inertial>
      <origin xyz="0.068 0.006 0.2275" rpy="0 0 0"/>
      <mass value="17.4"/>
      <inertia ixx="0.13" ixy="0" ixz="0" iyy="0.524" iyz="0" izz="0.539"/>
    </inertial>
  </link>
  <joint name="q2" type="revolute">
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
    <parent link="link1"/>
    <child link="link2"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.7853981633974483" upper="3.9269908169872414"/>
  </joint>

  <link name="link3">
    <inertial>
      <origin xyz="0 0.070 0.16415" rpy="-1.5707963267948966 0 0"/>
      <mass value="4.8"/>
      <inertia ixx="0.066" ixy="0" ixz="0" iyy="0.086" iyz="0" izz="0.0125"/>
    </inertial>
  </link>
  <joint name="q3" type="revolute">
    <origin xyz="0.4318 0 0" rpy="0 0 0"/>
    <parent link="link2"/>
    <child link="link3"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.9269908169872414" upper="0.7853981633974483"/>
  </joint>

  <link name="link4">
    <inertial>
      <origin xyz="0 0 0.4508" rpy="1.5707963267948966 0 0"/>
      <mass value="0.82"/>
      <inertia ixx="1.8e-3" ixy="0" ixz="0" iyy="1.3e-3" iyz="0" izz="1.8e-3"/>
    </inertial>
  </link>
  <joint name="q4" type="revolute">
    <origin xyz="0.0203 0 0.15005" rpy="-1.5707963267948966 0 0"/>
    <parent link="link3"/>
    <child link="link4"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.9198621771937625" upper="2.9670597283903604"/>
  </joint>

  <link name="link5">
    <inertial>
      <origin xyz="0 0 0" rpy="-1.5707963267948966 0 0"/>
      <mass value="0.34"/>
      <inertia ixx="0.3e-3" ixy="0" ixz="0" iyy="0.4e-3" iyz="0" izz="0.3e-3"/>
    </inertial>
  </link>
  <joint name="q5" type="revolute">
    <origin xyz="0 0 0.4318" rpy="1.5707963267948966 0 0"/>
    <parent link="link4"/>
    <child link="link5"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.7453292519943295" upper="1.7453292519943295"/>
  </joint>

  <link name="link6">
    <inertial>
      <origin xyz="0 0 0.032" rpy="0 0 0"/>
      <mass value="0.09"/>
      <inertia ixx="0.15e-3" ixy="0" ixz="0" iyy="0.15e-3" iyz="0" izz="0.04e-3"/>
    </inertial>
  </link>
  <joint name="q6" type="revolute">
    <origin xyz="0 0 0" rpy="-1.5707963267948966 0 0"/>
    <parent link="link5"/>
    <child link="link6"/>
    <axis xyz="0 0 1"/>
    <limit lower="-4.642575810304916" upper="4.642575810304916"/>
  </joint>

  <link name="flange"/>
  <joint name="flange_joint" type="fixed">
    <parent link="link6"/>
    <child link="flange"/>
  </joint>
</robot>
