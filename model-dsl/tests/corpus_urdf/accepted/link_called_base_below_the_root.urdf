<?xml version="1.0"?>
<robot name="bad">
  <link name="world"/>
  <link name="base"/>
  <joint name="fix" type="fixed">
    <parent link="world"/>
    <child link="base"/>
  </joint>
</robot>
