<robot name="arm">
  <link name="base"/>
  <link name="l1"/>
  <link name="l2"/>
  <joint name="x" type="revolute"><parent link="base"/><child link="l1"/></joint>
  <joint name="x_d" type="revolute"><parent link="l1"/><child link="l2"/></joint>
</robot>
