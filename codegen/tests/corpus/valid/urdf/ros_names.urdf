<?xml version="1.0"?>
<!-- Names as published URDFs write them: a fixed joint named like UR5's
     `base_link-base_fixed_joint`, Allegro-style `joint_0.0`, a ROS
     namespace `arm/joint.2`, a leading digit, quotes and a backslash; link
     names with `-`, `.` and `/`. Imported unedited: fixed joints are not
     coordinates, movable ones become `joint_0_0`, `arm_joint_2`, ... -->
<robot name="ros_names">
  <link name="base_link"/>
  <link name="base-plate.0">
    <inertial>
      <origin xyz="0 0 0.02"/>
      <mass value="0.5"/>
      <inertia ixx="1e-3" ixy="0" ixz="0" iyy="1e-3" iyz="0" izz="1e-3"/>
    </inertial>
  </link>
  <link name="hand.palm">
    <inertial>
      <origin xyz="0 0 0.05"/>
      <mass value="0.4"/>
      <inertia ixx="4e-4" ixy="0" ixz="0" iyy="3e-4" iyz="0" izz="2e-4"/>
    </inertial>
  </link>
  <link name="finger-0.0">
    <inertial>
      <origin xyz="0.02 0 0"/>
      <mass value="0.05"/>
      <inertia ixx="2e-5" ixy="0" ixz="0" iyy="2e-5" iyz="0" izz="5e-6"/>
    </inertial>
  </link>
  <link name="finger-1.0">
    <inertial>
      <origin xyz="0.02 0 0"/>
      <mass value="0.05"/>
      <inertia ixx="2e-5" ixy="0" ixz="0" iyy="2e-5" iyz="0" izz="5e-6"/>
    </inertial>
  </link>
  <link name="arm/link.2">
    <inertial>
      <origin xyz="0 0 0.01"/>
      <mass value="0.02"/>
      <inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/>
    </inertial>
  </link>
  <link name="wrist-link">
    <inertial>
      <origin xyz="0 0 0.01"/>
      <mass value="0.01"/>
      <inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/>
    </inertial>
  </link>
  <link name="tool0"/>
  <joint name="base_link-base_fixed_joint" type="fixed">
    <origin xyz="0 0 0.1" rpy="0 0 3.141592653589793"/>
    <parent link="base_link"/>
    <child link="base-plate.0"/>
  </joint>
  <joint name="joint_0.0" type="revolute">
    <origin xyz="0 0 0.05"/>
    <parent link="base-plate.0"/>
    <child link="hand.palm"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.5" upper="2.5" effort="10" velocity="1"/>
  </joint>
  <joint name="joint_1.0" type="revolute">
    <origin xyz="0.01 0.02 0.1" rpy="1.5707963267948966 0 0"/>
    <parent link="hand.palm"/>
    <child link="finger-0.0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
  <joint name="joint_2.0" type="revolute">
    <origin xyz="0.01 -0.02 0.1" rpy="1.5707963267948966 0 0"/>
    <parent link="hand.palm"/>
    <child link="finger-1.0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
    <mimic joint="joint_1.0" multiplier="-1" offset="0"/>
  </joint>
  <joint name="arm/joint.2" type="prismatic">
    <origin xyz="0.04 0 0"/>
    <parent link="finger-0.0"/>
    <child link="arm/link.2"/>
    <axis xyz="1 0 0"/>
    <limit lower="0" upper="0.02" effort="5" velocity="0.1"/>
  </joint>
  <joint name="2nd wrist &quot;roll&quot; \ 4" type="continuous">
    <origin xyz="0 0 0.02"/>
    <parent link="arm/link.2"/>
    <child link="wrist-link"/>
    <axis xyz="1 0 0"/>
  </joint>
  <joint name="tool0_fixed-joint" type="fixed">
    <origin xyz="0 0 0.03"/>
    <parent link="wrist-link"/>
    <child link="tool0"/>
  </joint>
</robot>
