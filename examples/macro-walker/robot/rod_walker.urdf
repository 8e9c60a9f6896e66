<?xml version="1.0"?>
<!--
  A compass-like walker with distributed leg mass, for pdac's robot! example: two straight legs
  of length 0.8 m, each a uniform rod of 3 kg (centre of mass at 0.4 m, iyy = m L^2 / 12 =
  0.16 kg m^2), and a 12 kg point mass at the hip. Joint conventions as in the PDAC paper's
  Fig. 3: q_ankle is the stance leg's angle from vertical (positive moves the hip forward, +x),
  q_hip from the stance leg to the swing leg (axis -y). The stance foot is the world origin;
  the swing foot is a massless link at the end of the swing leg.
-->
<robot name="rod_walker">
  <link name="world"/>
  <link name="stance_leg">
    <inertial>
      <origin xyz="0 0 0.4" rpy="0 0 0"/>
      <mass value="3.0"/>
      <inertia ixx="0.16" ixy="0" ixz="0" iyy="0.16" iyz="0" izz="0.0001"/>
    </inertial>
  </link>
  <link name="hip">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="12.0"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>
    </inertial>
  </link>
  <link name="swing_leg">
    <inertial>
      <origin xyz="0 0 -0.4" rpy="0 0 0"/>
      <mass value="3.0"/>
      <inertia ixx="0.16" ixy="0" ixz="0" iyy="0.16" iyz="0" izz="0.0001"/>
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
  <joint name="hip_mass" type="fixed">
    <parent link="stance_leg"/>
    <child link="hip"/>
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
