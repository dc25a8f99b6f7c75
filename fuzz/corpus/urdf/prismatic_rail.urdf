<?xml version="1.0"?>
<robot name="prismatic_rail">
  <link name="world"/>
  <link name="carriage"/>
  <link name="arm"/>
  <link name="gripper"/>
  <joint name="rail" type="prismatic">
    <parent link="world"/>
    <child link="carriage"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.5" upper="0.5" effort="1" velocity="1"/>
  </joint>
  <joint name="turn" type="continuous">
    <parent link="carriage"/>
    <child link="arm"/>
    <origin xyz="0 0 0.2" rpy="1.5708 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>
  <joint name="lift" type="prismatic">
    <parent link="arm"/>
    <child link="gripper"/>
    <origin xyz="0.1 0 0" rpy="0 0 0"/>
    <axis xyz="0 0.6 0.8"/>
    <limit lower="0" upper="0.15" effort="1" velocity="1"/>
  </joint>
</robot>
