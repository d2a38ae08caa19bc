<robot name="r">
  <link name="base"><inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
  <joint name="j" type="continuous"><parent link="base"/><child link="tip"/><origin xyz="0 0 1" rpy="0.1 0 0"/><axis xyz="0 1 0"/><limit effort="1" velocity="1"/><dynamics damping="0.1"/></joint>
  <link name="tip"><inertial><mass value="2"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
</robot>
