<robot name="r"><link name="a"/><joint name="j" type="revolute"><parent link="a"/><child link="nowhere"/><limit effort="1" velocity="1"/></joint></robot>
