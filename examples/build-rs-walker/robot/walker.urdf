<?xml version="1.0"?>
<!--
  A kneeless point-foot walker (a "compass gait" biped with a hip mass) in the sagittal x-z
  plane, for the build.rs example of pdac. It is not one of the shipped robots.

    q_ankle = theta1, the stance leg's angle from vertical (positive moves the hip forward, +x);
    q_hip   = theta2, from the stance leg to the swing leg (axis -y: the swing leg's absolute
              angle is theta1 - theta2).

  Both legs are 0.8 m long, 5 kg, with their centres of mass 0.45 m from the foot; the hip
  carries a 10 kg point-like mass. The stance foot is the world origin; the swing foot is a
  massless link at the end of the swing leg.
-->
<robot name="kneeless_walker">
  <link name="world"/>
  <link name="stance_leg">
    <inertial>
      <origin xyz="0 0 0.45" rpy="0 0 0"/>
      <mass value="5.0"/>
      <inertia ixx="0.2" ixy="0" ixz="0" iyy="0.2" iyz="0" izz="0.01"/>
    </inertial>
  </link>
  <link name="pelvis">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="10.0"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/>
    </inertial>
  </link>
  <link name="swing_leg">
    <inertial>
      <origin xyz="0 0 -0.35" rpy="0 0 0"/>
      <mass value="5.0"/>
      <inertia ixx="0.2" ixy="0" ixz="0" iyy="0.2" iyz="0" izz="0.01"/>
    </inertial>
  </link>
  <link name="swing_foot"/>
  <joint name="ankle" type="revolute">
    <parent link="world"/>
    <child link="stance_leg"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.5707963267948966" upper="1.5707963267948966" effort="1000" velocity="100"/>
  </joint>
  <joint name="pelvis_fixed" type="fixed">
    <parent link="stance_leg"/>
    <child link="pelvis"/>
    <origin xyz="0 0 0.8" rpy="0 0 0"/>
  </joint>
  <joint name="hip" type="revolute">
    <parent link="stance_leg"/>
    <child link="swing_leg"/>
    <origin xyz="0 0 0.8" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="1000" velocity="100"/>
  </joint>
  <joint name="swing_foot_fixed" type="fixed">
    <parent link="swing_leg"/>
    <child link="swing_foot"/>
    <origin xyz="0 0 -0.8" rpy="0 0 0"/>
  </joint>
</robot>
