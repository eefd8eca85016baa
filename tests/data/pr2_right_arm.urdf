<?xml version="1.0"?>
<!-- The right arm of the PR2 of example-robot-data (robots/pr2_description/urdf/pr2.urdf at commit
     2d56e3dba55444ad9d5d6cbb5aff8fb6da2c3279 of https://github.com/Gepetto/example-robot-data,
     BSD 3-Clause licence, Copyright (C) 2018-2020 LAAS-CNRS, University of Edinburgh, INRIA), trimmed
     for the tests of mimic joints: the joints from torso_lift_link to the two finger tips of the right
     gripper as in the file, without their dynamics, safety_controller and calibration elements; the
     links without their inertial, visual and collision elements. r_gripper_l_finger_tip_joint mimics
     r_gripper_l_finger_joint (above it in the chain); r_gripper_r_finger_joint and
     r_gripper_r_finger_tip_joint mimic it too, on the other finger. -->
<robot name="pr2_right_arm">
  <link name="torso_lift_link"/>
  <link name="r_shoulder_pan_link"/>
  <link name="r_shoulder_lift_link"/>
  <link name="r_upper_arm_roll_link"/>
  <link name="r_upper_arm_link"/>
  <link name="r_elbow_flex_link"/>
  <link name="r_forearm_roll_link"/>
  <link name="r_forearm_link"/>
  <link name="r_wrist_flex_link"/>
  <link name="r_wrist_roll_link"/>
  <link name="r_gripper_palm_link"/>
  <link name="r_gripper_l_finger_link"/>
  <link name="r_gripper_l_finger_tip_link"/>
  <link name="r_gripper_r_finger_link"/>
  <link name="r_gripper_r_finger_tip_link"/>
  <joint name="r_shoulder_pan_joint" type="revolute">
    <axis xyz="0 0 1" />
    <origin rpy="0 0 0" xyz="0.0 -0.188 0.0" />
    <parent link="torso_lift_link" />
    <child link="r_shoulder_pan_link" />
    <limit effort="30" lower="-2.2853981634" upper="0.714601836603" velocity="2.088" />
  </joint>
  <joint name="r_shoulder_lift_joint" type="revolute">
    <axis xyz="0 1 0" />
    <limit effort="30" lower="-0.5236" upper="1.3963" velocity="2.082" />
    <origin rpy="0 0 0" xyz="0.1 0 0" />
    <parent link="r_shoulder_pan_link" />
    <child link="r_shoulder_lift_link" />
  </joint>
  <joint name="r_upper_arm_roll_joint" type="revolute">
    <axis xyz="1 0 0" />
    <origin rpy="0 0 0" xyz="0 0 0" />
    <parent link="r_shoulder_lift_link" />
    <child link="r_upper_arm_roll_link" />
    <limit effort="30" lower="-3.9" upper="0.8" velocity="3.27" />
  </joint>
  <joint name="r_upper_arm_joint" type="fixed">
    <origin rpy="0 0 0" xyz="0 0 0" />
    <parent link="r_upper_arm_roll_link" />
    <child link="r_upper_arm_link" />
  </joint>
  <joint name="r_elbow_flex_joint" type="revolute">
    <axis xyz="0 1 0" />
    <limit effort="30" lower="-2.3213" upper="0.00" velocity="3.3" />
    <origin rpy="0 0 0" xyz="0.4 0 0" />
    <parent link="r_upper_arm_link" />
    <child link="r_elbow_flex_link" />
  </joint>
  <joint name="r_forearm_roll_joint" type="continuous">
    <axis xyz="1 0 0" />
    <limit effort="30" velocity="3.6" />
    <origin rpy="0 0 0" xyz="0 0 0" />
    <parent link="r_elbow_flex_link" />
    <child link="r_forearm_roll_link" />
  </joint>
  <joint name="r_forearm_joint" type="fixed">
    <origin rpy="0 0 0" xyz="0 0 0" />
    <parent link="r_forearm_roll_link" />
    <child link="r_forearm_link" />
  </joint>
  <joint name="r_wrist_flex_joint" type="revolute">
    <axis xyz="0 1 0" />
    <limit effort="10" lower="-2.094" upper="0.0" velocity="3.078" />
    <origin rpy="0 0 0" xyz="0.321 0 0" />
    <parent link="r_forearm_link" />
    <child link="r_wrist_flex_link" />
  </joint>
  <joint name="r_wrist_roll_joint" type="continuous">
    <axis xyz="1 0 0" />
    <limit effort="10" velocity="3.6" />
    <origin rpy="0 0 0" xyz="0 0 0" />
    <parent link="r_wrist_flex_link" />
    <child link="r_wrist_roll_link" />
  </joint>
  <joint name="r_gripper_palm_joint" type="fixed">
    <origin rpy="0 0 0" xyz="0 0 0" />
    <parent link="r_wrist_roll_link" />
    <child link="r_gripper_palm_link" />
  </joint>
  <joint name="r_gripper_l_finger_joint" type="revolute">
    <axis xyz="0 0 1" />
    <limit effort="1000.0" lower="0.0" upper="0.548" velocity="0.5" />
    <origin rpy="0 0 0" xyz="0.07691 0.01 0" />
    <parent link="r_gripper_palm_link" />
    <child link="r_gripper_l_finger_link" />
  </joint>
  <joint name="r_gripper_l_finger_tip_joint" type="revolute">
    <axis xyz="0 0 -1" />
    <origin rpy="0 0 0" xyz="0.09137 0.00495 0" />
    <limit effort="1000.0" lower="0.0" upper="0.548" velocity="0.5" />
    <mimic joint="r_gripper_l_finger_joint" multiplier="1" offset="0" />
    <parent link="r_gripper_l_finger_link" />
    <child link="r_gripper_l_finger_tip_link" />
  </joint>
  <joint name="r_gripper_r_finger_joint" type="revolute">
    <axis xyz="0 0 -1" />
    <origin rpy="0 0 0" xyz="0.07691 -0.01 0" />
    <limit effort="1000.0" lower="0.0" upper="0.548" velocity="0.5" />
    <mimic joint="r_gripper_l_finger_joint" multiplier="1" offset="0" />
    <parent link="r_gripper_palm_link" />
    <child link="r_gripper_r_finger_link" />
  </joint>
  <joint name="r_gripper_r_finger_tip_joint" type="revolute">
    <axis xyz="0 0 1" />
    <origin rpy="0 0 0" xyz="0.09137 -0.00495 0" />
    <limit effort="1000.0" lower="0.0" upper="0.548" velocity="0.5" />
    <mimic joint="r_gripper_l_finger_joint" multiplier="1" offset="0" />
    <parent link="r_gripper_r_finger_link" />
    <child link="r_gripper_r_finger_tip_link" />
  </joint>
</robot>
