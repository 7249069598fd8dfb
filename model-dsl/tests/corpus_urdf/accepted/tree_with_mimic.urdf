<?xml version="1.0"?>
<!-- A small gripper: a root that is not `base`, a prismatic joint with an
     rpy origin, a mimic joint, meshes and ROS extras that are ignored. -->
<robot name="gripper_demo">
  <material name="grey"><color rgba="0.5 0.5 0.5 1"/></material>
  <link name="palm">
    <inertial>
      <origin xyz="0 0 0.02" rpy="0.3 -0.2 0.1"/>
      <mass value="0.4"/>
      <inertia ixx="4e-4" ixy="1e-5" ixz="-2e-5" iyy="3e-4" iyz="0" izz="2e-4"/>
    </inertial>
    <visual>
      <geometry><mesh filename="package://gripper_demo/meshes/palm.stl" scale="0.001 0.001 0.001"/></geometry>
      <material name="grey"/>
    </visual>
    <collision><geometry><box size="0.05 0.05 0.04"/></geometry></collision>
  </link>
  <link name="left">
    <inertial>
      <origin xyz="0 0 0.03"/>
      <mass value="0.05"/>
      <inertia ixx="2e-5" ixy="0" ixz="0" iyy="2e-5" iyz="0" izz="5e-6"/>
    </inertial>
  </link>
  <link name="right">
    <inertial>
      <origin xyz="0 0 0.03"/>
      <mass value="0.05"/>
      <inertia ixx="2e-5" ixy="0" ixz="0" iyy="2e-5" iyz="0" izz="5e-6"/>
    </inertial>
  </link>
  <link name="left_tip"/>
  <joint name="left_slide" type="prismatic">
    <origin xyz="0 0.01 0.04" rpy="0 0 1.5707963267948966"/>
    <parent link="palm"/>
    <child link="left"/>
    <axis xyz="-1 0 0"/>
    <limit lower="0" upper="0.04" effort="20" velocity="0.1"/>
    <dynamics damping="0.5" friction="0.1"/>
  </joint>
  <joint name="right_slide" type="prismatic">
    <origin xyz="0 -0.01 0.04"/>
    <parent link="palm"/>
    <child link="right"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="0.04" effort="20" velocity="0.1"/>
    <mimic joint="left_slide" multiplier="1" offset="-0.001"/>
  </joint>
  <joint name="left_tip_joint" type="fixed">
    <origin xyz="0 0 0.06"/>
    <parent link="left"/>
    <child link="left_tip"/>
  </joint>
  <transmission name="t1"><type>transmission_interface/SimpleTransmission</type></transmission>
  <gazebo reference="palm"><material>Gazebo/Grey</material></gazebo>
</robot>
