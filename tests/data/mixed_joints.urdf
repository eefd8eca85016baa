<?xml version="1.0"?>
<!-- A test arm for isoscale: revolute, continuous, prismatic and fixed
     joints. Lengths in metres, angles in radians (URDF units). -->
<robot name="isoscale_arm">
  <link name="base_link"/>
  <link name="shoulder_link"/>
  <link name="upper_arm_link"/>
  <link name="forearm_link"/>
  <link name="wrist_1_link"/>
  <link name="wrist_2_link"/>
  <link name="slide_link"/>
  <link name="flange"/>

  <joint name="shoulder_pan" type="revolute">
    <parent link="base_link"/><child link="shoulder_link"/>
    <origin xyz="0 0 0.35" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.967" upper="2.967" effort="150" velocity="2.0"/>
  </joint>
  <joint name="shoulder_lift" type="revolute">
    <parent link="shoulder_link"/><child link="upper_arm_link"/>
    <origin xyz="0 0.1 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.0" upper="2.0" effort="150" velocity="2.0"/>
  </joint>
  <joint name="elbow" type="revolute">
    <parent link="upper_arm_link"/><child link="forearm_link"/>
    <origin xyz="0 -0.05 0.45" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.6" upper="2.6" effort="100" velocity="2.0"/>
  </joint>
  <joint name="wrist_1" type="continuous">
    <parent link="forearm_link"/><child link="wrist_1_link"/>
    <origin xyz="0 0 0.4" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>
  <joint name="wrist_2" type="revolute">
    <parent link="wrist_1_link"/><child link="wrist_2_link"/>
    <origin xyz="0 0 0.08" rpy="0 1.5707963267948966 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.0" upper="2.0" effort="20" velocity="3.0"/>
  </joint>
  <joint name="tool_slide" type="prismatic">
    <parent link="wrist_2_link"/><child link="slide_link"/>
    <origin xyz="0 0 0.05" rpy="0 0 0.5"/>
    <axis xyz="1 0 0"/>
    <limit lower="0" upper="0.1" effort="200" velocity="0.2"/>
  </joint>
  <joint name="flange_fixed" type="fixed">
    <parent link="slide_link"/><child link="flange"/>
    <origin xyz="0.02 0 0.06" rpy="0.3 0 0"/>
  </joint>
</robot>
