<?xml version="1.0"?>
<robot name="arm">
  <link name="base"/>
  <link name="Link"/>
  <link name="link"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="Link"/></joint>
  <joint name="j2" type="revolute"><parent link="Link"/><child link="link"/></joint>
</robot>
