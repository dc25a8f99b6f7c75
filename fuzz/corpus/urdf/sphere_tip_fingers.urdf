<?xml version="1.0"?>
<robot name="sphere_tip_fingers">
  <link name="palm">
    <visual><geometry><box size="0.1 0.1 0.02"/></geometry></visual>
  </link>
  <link name="wrist_link"/>
  <link name="f1_a"/>
  <link name="f1_tip">
    <visual><geometry><mesh filename="package://hand/meshes/tip.STL"/></geometry></visual>
    <collision><origin xyz="0 0 0.01" rpy="0 0 0"/><geometry><sphere radius="0.012"/></geometry></collision>
  </link>
  <link name="f2_a"/>
  <link name="f2_tip">
    <collision><geometry><sphere radius="0.01"/></geometry></collision>
  </link>
  <joint name="wrist" type="continuous">
    <parent link="palm"/>
    <child link="wrist_link"/>
    <axis xyz="0 0 1"/>
  </joint>
  <joint name="f1_j1" type="revolute">
    <parent link="wrist_link"/>
    <child link="f1_a"/>
    <origin xyz="0.03 0 0.05" rpy="0 0.3 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.5" upper="1.5" effort="1" velocity="1"/>
  </joint>
  <joint name="f1_fix" type="fixed">
    <parent link="f1_a"/>
    <child link="f1_tip"/>
    <origin xyz="0 0 0.04" rpy="0 0 0"/>
  </joint>
  <joint name="f2_j1" type="revolute">
    <parent link="wrist_link"/>
    <child link="f2_a"/>
    <origin xyz="-0.03 0 0.05" rpy="0 -0.3 3.14159"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.5" upper="1.5" effort="1" velocity="1"/>
  </joint>
  <joint name="f2_j2" type="revolute">
    <parent link="f2_a"/>
    <child link="f2_tip"/>
    <origin xyz="0 0 0.04" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="0" upper="1.2" effort="1" velocity="1"/>
  </joint>
</robot>
