<?xml version="1.0"?>
<!--
  A humanoid upper body shaped like IIT's COMAN: 3-DoF waist, 7-DoF right
  arm, hand frame. APPROXIMATE: plausible dimensions and limits for a
  half-size humanoid (arm reach ~0.52 m, shoulder 0.20 m off the torso
  centre line), NOT COMAN's real kinematic parameters.
  Same chain as cpatch::make_coman_like_upper_body() (include/cpatch/robot/models/coman_like.hpp).
  Frames: pelvis x forward, y left, z up; arm hanging down at q = 0.
  r_hand: palm centre, z out of the back of the hand, y toward the fingertips.
  Chain: base_link "pelvis", tip_link "r_hand". Kinematics only (no inertia or geometry).
-->
<robot name="coman_like_upper_body">
  <link name="pelvis"/>
  <joint name="waist_pitch" type="revolute">
    <parent link="pelvis"/>
    <child link="waist_pitch_link"/>
    <origin xyz="0 0 0.12" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.35" upper="0.80" effort="40" velocity="3"/>
  </joint>
  <link name="waist_pitch_link"/>
  <joint name="waist_roll" type="revolute">
    <parent link="waist_pitch_link"/>
    <child link="waist_roll_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.40" upper="0.40" effort="40" velocity="3"/>
  </joint>
  <link name="waist_roll_link"/>
  <joint name="waist_yaw" type="revolute">
    <parent link="waist_roll_link"/>
    <child link="torso"/>
    <origin xyz="0 0 0.06" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.80" upper="0.80" effort="40" velocity="3"/>
  </joint>
  <link name="torso"/>
  <joint name="r_shoulder_pitch" type="revolute">
    <parent link="torso"/>
    <child link="r_shoulder_pitch_link"/>
    <origin xyz="0 -0.2 0.25" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.00" upper="1.00" effort="40" velocity="3"/>
  </joint>
  <link name="r_shoulder_pitch_link"/>
  <joint name="r_shoulder_roll" type="revolute">
    <parent link="r_shoulder_pitch_link"/>
    <child link="r_shoulder_roll_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1.80" upper="0.30" effort="40" velocity="3"/>
  </joint>
  <link name="r_shoulder_roll_link"/>
  <joint name="r_shoulder_yaw" type="revolute">
    <parent link="r_shoulder_roll_link"/>
    <child link="r_upper_arm"/>
    <origin xyz="0 0 -0.1" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.50" upper="1.50" effort="40" velocity="3"/>
  </joint>
  <link name="r_upper_arm"/>
  <joint name="r_elbow" type="revolute">
    <parent link="r_upper_arm"/>
    <child link="r_elbow_link"/>
    <origin xyz="0 0 -0.12" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.30" upper="0.00" effort="40" velocity="3"/>
  </joint>
  <link name="r_elbow_link"/>
  <joint name="r_forearm_yaw" type="revolute">
    <parent link="r_elbow_link"/>
    <child link="r_forearm"/>
    <origin xyz="0 0 -0.1" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.60" upper="1.60" effort="40" velocity="3"/>
  </joint>
  <link name="r_forearm"/>
  <joint name="r_wrist_pitch" type="revolute">
    <parent link="r_forearm"/>
    <child link="r_wrist_pitch_link"/>
    <origin xyz="0 0 -0.12" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.00" upper="1.00" effort="40" velocity="3"/>
  </joint>
  <link name="r_wrist_pitch_link"/>
  <joint name="r_wrist_roll" type="revolute">
    <parent link="r_wrist_pitch_link"/>
    <child link="r_wrist"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.80" upper="0.80" effort="40" velocity="3"/>
  </joint>
  <link name="r_wrist"/>
  <joint name="r_hand_joint" type="fixed">
    <parent link="r_wrist"/>
    <child link="r_hand"/>
    <origin xyz="0 0 -0.08" rpy="-1.5707963267948966 0 3.141592653589793"/>
  </joint>
  <link name="r_hand"/>
</robot>
