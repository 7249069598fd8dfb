<?xml version="1.0"?>
<robot name="bad">
  <link name="world"/>
  <link name="torso"/>
  <joint name="root_joint" type="floating">
    <parent link="world"/>
    <child link="torso"/>
  </joint>
</robot>
