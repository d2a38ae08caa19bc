<robot name="r">
  <link name="base"><inertial><origin xyz="nan 0 inf" rpy="0 0 0"/><mass value="-1"/><inertia ixx="-1" ixy="0" ixz="0" iyy="1e400" iyz="0" izz="x"/></inertial></link>
  <joint name="j" type="revolute"><parent link="base"/><child link="tip"/><axis xyz="0 0 0"/><limit lower="1" upper="-1" effort="1" velocity="1"/></joint>
  <link name="tip"/>
</robot>
