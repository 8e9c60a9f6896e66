<?xml version="1.0"?>
<!--
  The reference robot's sagittal 3-link model: the PDAC paper's Fig. 3 with the values of
  robots/gorilla2/reference-params.json (a Gorilla-Robot-II-like biped, 22 kg, about 1.0 m).

  The sagittal plane is x-z (x forward, z up); every joint turns about the y axis, so that the
  joint coordinates are exactly the paper's:
    q_ankle     = theta1, stance-leg angle from vertical (positive moves the hip forward, +x);
    q_hip_swing = theta2, from the stance leg to the swing leg (axis -y: the swing leg's absolute
                  angle is theta1 - theta2);
    q_hip_trunk = theta3, the trunk joint (axis -y, origin pitched by gamma: the trunk's absolute
                  angle is theta1 + gamma - theta3).
  J_i of the paper are the links' iyy about their own centres of mass. The stance foot is the
  world origin; the swing foot is a massless link at the end of the swing leg.
-->
<robot name="gorilla2_sagittal">
  <link name="world"/>
  <link name="stance_leg">
    <!-- m1 = 4.0 kg, a1 = 0.3 m from the ankle, J1 = 0.06 kg m^2; l1 = 0.5 m -->
    <inertial>
      <origin xyz="0 0 0.3" rpy="0 0 0"/>
      <mass value="4.0"/>
      <inertia ixx="0.06" ixy="0" ixz="0" iyy="0.06" iyz="0" izz="0.06"/>
    </inertial>
  </link>
  <link name="swing_leg">
    <!-- m2 = 4.0 kg, a2 = 0.2 m below the hip, J2 = 0.06 kg m^2; l2 = 0.5 m -->
    <inertial>
      <origin xyz="0 0 -0.2" rpy="0 0 0"/>
      <mass value="4.0"/>
      <inertia ixx="0.06" ixy="0" ixz="0" iyy="0.06" iyz="0" izz="0.06"/>
    </inertial>
  </link>
  <link name="swing_foot"/>
  <link name="trunk">
    <!-- m3 = 14.0 kg, a3 = 0.2 m above the hip, J3 = 0.25 kg m^2 -->
    <inertial>
      <origin xyz="0 0 0.2" rpy="0 0 0"/>
      <mass value="14.0"/>
      <inertia ixx="0.25" ixy="0" ixz="0" iyy="0.25" iyz="0" izz="0.25"/>
    </inertial>
  </link>
  <joint name="ankle" type="revolute">
    <parent link="world"/>
    <child link="stance_leg"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.5707963267948966" upper="1.5707963267948966" effort="1000" velocity="100"/>
  </joint>
  <joint name="hip_swing" type="revolute">
    <parent link="stance_leg"/>
    <child link="swing_leg"/>
    <origin xyz="0 0 0.5" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="1000" velocity="100"/>
  </joint>
  <joint name="swing_foot_fixed" type="fixed">
    <parent link="swing_leg"/>
    <child link="swing_foot"/>
    <origin xyz="0 0 -0.5" rpy="0 0 0"/>
  </joint>
  <joint name="hip_trunk" type="revolute">
    <parent link="stance_leg"/>
    <child link="trunk"/>
    <!-- gamma = 0.013181 rad: the forward trunk lean of reference-params.json -->
    <origin xyz="0 0 0.5" rpy="0 0.013181 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="1000" velocity="100"/>
  </joint>
</robot>
