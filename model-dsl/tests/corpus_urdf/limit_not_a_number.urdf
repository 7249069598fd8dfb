<?xml version="1.0"?>
<robot name="bad">
  <link name="base"/>
  <link name="a"/>
  <joint name="j1" type="revolute">
    <parent link="base"/>
    <child link="a"/>
    <axis xyz="0 0 1"/>
    <limit lower="-pi" upper="pi" effort="10" velocity="1"/>
  </joint>
</robot>
