<?xml version="1.0"?>
<robot name="bad">
  <link name="base"/>
  <link name="a"/>
  <joint name="Q" type="revolute">
    <parent link="base"/>
    <child link="a"/>
    <axis xyz="0 0 1"/>
  </joint>
</robot>
