<robot name="arm">
  <link name="base"/>
  <link name="arm 1"/>
  <link name="arm_1"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="arm 1"/></joint>
  <joint name="j2" type="revolute"><parent link="arm 1"/><child link="arm_1"/></joint>
</robot>
