<?xml version="1.0"?>
<!--
  Finger 3 of the Barrett BH8-282 hand of models/barrett_bh282.toml
  (modified DH, Barrett's published BH8-series kinematics; inertial
  estimates of that file) as a URDF. In modified DH the frame of row i is
  Rx(alpha) Tx(a) Rz(theta) Tz(d) from its parent, so with d = 0 it is the
  URDF link frame itself: the origin of a joint is Tx(a) and the rotation
  Rx(alpha) Rz(offset), with the joint's constant angle offset folded in:
    J31: Rx(90 deg) Rz(Phi2) = Ry(-Phi2) Rx(90 deg): rpy = (pi/2, -Phi2, 0),
         Phi2 = 2.46 deg, A1 = 50 mm;
    J32: Rz(Phi3): rpy = (0, 0, Phi3), Phi3 = 50 deg, A2 = 70 mm;
    tip: Rx(-90 deg) Tx(A3) Tz(D3): xyz = (A3, D3, 0), rpy = (-pi/2, 0, 0),
         A3 = 50 mm, D3 = 9.5 mm.
  The fixed knuckle (theta = 180 deg) is the fixed joint `f3_knuckle`.
-->
<robot name="barrett_finger_urdf">
  <link name="base"/>
  <link name="f3_link1">
    <inertial>
      <origin xyz="0.025 0 0"/>
      <mass value="0.1625"/>
      <inertia ixx="10.8333e-6" ixy="0" ixz="0" iyy="39.2708e-6" iyz="0" izz="39.2708e-6"/>
    </inertial>
  </link>
  <link name="f3_link2">
    <inertial>
      <origin xyz="0.035 0 0"/>
      <mass value="0.0580"/>
      <inertia ixx="3.86667e-6" ixy="0" ixz="0" iyy="25.6167e-6" iyz="0" izz="25.6167e-6"/>
    </inertial>
  </link>
  <link name="f3_link3">
    <inertial>
      <origin xyz="0.025 0 0"/>
      <mass value="0.0342"/>
      <inertia ixx="2.28e-6" ixy="0" ixz="0" iyy="8.265e-6" iyz="0" izz="8.265e-6"/>
    </inertial>
  </link>
  <link name="f3_tip"/>
  <joint name="f3_knuckle" type="fixed">
    <origin rpy="0 0 3.141592653589793"/>
    <parent link="base"/>
    <child link="f3_link1"/>
  </joint>
  <joint name="J31" type="revolute">
    <origin xyz="0.05 0 0" rpy="1.5707963267948966 -0.04293509959906051 0"/>
    <parent link="f3_link1"/>
    <child link="f3_link2"/>
    <axis xyz="0 0 1"/>
    <limit lower="0" upper="2.443460952792061" effort="1.5" velocity="1.0"/>
  </joint>
  <joint name="J32" type="revolute">
    <origin xyz="0.07 0 0" rpy="0 0 0.8726646259971648"/>
    <parent link="f3_link2"/>
    <child link="f3_link3"/>
    <axis xyz="0 0 1"/>
    <limit lower="0" upper="0.7853981633974483"/>
  </joint>
  <joint name="f3_tip_joint" type="fixed">
    <origin xyz="0.05 0.0095 0" rpy="-1.5707963267948966 0 0"/>
    <parent link="f3_link3"/>
    <child link="f3_tip"/>
  </joint>
</robot>
