<?xml version="1.0"?>
<robot name="7dof arm">
  <link name="base"/>
  <link name="a"/>
  <joint name="j1" type="revolute">
    <parent link="base"/>
    <child link="a"/>
    <axis xyz="0 0 1"/>
  </joint>
</robot>
