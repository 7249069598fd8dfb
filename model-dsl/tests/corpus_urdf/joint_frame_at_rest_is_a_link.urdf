<robot name="arm">
  <link name="base"/>
  <link name="l1"/>
  <link name="Elbow"/>
  <joint name="shoulder" type="revolute"><parent link="base"/><child link="l1"/></joint>
  <!-- the origin rotates: the joint's frame at rest is a frame `elbow` -->
  <joint name="elbow" type="revolute">
    <origin rpy="1.5707963267948966 0 0"/>
    <parent link="l1"/><child link="Elbow"/>
  </joint>
</robot>
