<?xml version="1.0"?>
<!--
  KUKA LBR iiwa 14 R820 (7 DoF) to the output flange (no media flange).
  Source: KUKA's LBR iiwa specification (dimensions 0.36 / 0.42 / 0.40 /
  0.126 m; axis ranges A1, A3, A5 +-170 deg, A2, A4, A6 +-120 deg, A7 +-175 deg),
  as the classic DH table with all a_i = 0 (alpha = -pi/2, pi/2, pi/2, -pi/2,
  -pi/2, pi/2, 0). Joint i+1's origin is Tz(d_i) Rx(alpha_i) in link i.
  Axis signs may differ from KUKA's controller; the ranges are symmetric.
  Same chain as cpatch::make_kuka_iiwa14() (include/cpatch/robot/models/kuka_iiwa14.hpp).
  Chain: base_link "iiwa_link_0", tip_link "iiwa_link_ee". Kinematics only.
-->
<robot name="kuka_iiwa14">
  <link name="iiwa_link_0"/>
  <joint name="iiwa_joint_1" type="revolute">
    <parent link="iiwa_link_0"/>
    <child link="iiwa_link_1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.96705972839036" upper="2.96705972839036" effort="320" velocity="1.48"/>
  </joint>
  <link name="iiwa_link_1"/>
  <joint name="iiwa_joint_2" type="revolute">
    <parent link="iiwa_link_1"/>
    <child link="iiwa_link_2"/>
    <origin xyz="0 0 0.36" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.094395102393195" upper="2.094395102393195" effort="320" velocity="1.48"/>
  </joint>
  <link name="iiwa_link_2"/>
  <joint name="iiwa_joint_3" type="revolute">
    <parent link="iiwa_link_2"/>
    <child link="iiwa_link_3"/>
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.96705972839036" upper="2.96705972839036" effort="176" velocity="1.75"/>
  </joint>
  <link name="iiwa_link_3"/>
  <joint name="iiwa_joint_4" type="revolute">
    <parent link="iiwa_link_3"/>
    <child link="iiwa_link_4"/>
    <origin xyz="0 0 0.42" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.094395102393195" upper="2.094395102393195" effort="176" velocity="1.31"/>
  </joint>
  <link name="iiwa_link_4"/>
  <joint name="iiwa_joint_5" type="revolute">
    <parent link="iiwa_link_4"/>
    <child link="iiwa_link_5"/>
    <origin xyz="0 0 0" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.96705972839036" upper="2.96705972839036" effort="110" velocity="2.27"/>
  </joint>
  <link name="iiwa_link_5"/>
  <joint name="iiwa_joint_6" type="revolute">
    <parent link="iiwa_link_5"/>
    <child link="iiwa_link_6"/>
    <origin xyz="0 0 0.4" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.094395102393195" upper="2.094395102393195" effort="40" velocity="2.36"/>
  </joint>
  <link name="iiwa_link_6"/>
  <joint name="iiwa_joint_7" type="revolute">
    <parent link="iiwa_link_6"/>
    <child link="iiwa_link_7"/>
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.054326190990076" upper="3.054326190990076" effort="40" velocity="2.36"/>
  </joint>
  <link name="iiwa_link_7"/>
  <joint name="iiwa_joint_ee" type="fixed">
    <parent link="iiwa_link_7"/>
    <child link="iiwa_link_ee"/>
    <origin xyz="0 0 0.126" rpy="0 0 0"/>
  </joint>
  <link name="iiwa_link_ee"/>
</robot>
