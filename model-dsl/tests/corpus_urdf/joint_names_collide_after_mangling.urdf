<?xml version="1.0"?>
<robot name="bad">
  <link name="base"/>
  <link name="a"/>
  <link name="b"/>
  <joint name="a.b" type="revolute">
    <parent link="base"/>
    <child link="a"/>
    <axis xyz="0 0 1"/>
  </joint>
  <joint name="a_b" type="revolute">
    <parent link="a"/>
    <child link="b"/>
    <axis xyz="0 0 1"/>
  </joint>
</robot>
