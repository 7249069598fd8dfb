<?xml version="1.0"?>
<robot name="bad">
  <link name="base"/>
  <link name="a"/>
  <joint name="j1" type="fixed">
    <parent link="base"/>
  </joint>
</robot>
