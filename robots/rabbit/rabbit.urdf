<?xml version="1.0"?>
<!--
  A planar five-link biped with knees and a torso, RABBIT-like (Chevallereau et al., "RABBIT: a
  testbed for advanced control theory", IEEE Control Systems Magazine 23(5), 2003): two legs of a
  femur (0.4 m, 6.8 kg) and a tibia (0.4 m, 3.2 kg) and a torso (0.625 m, 20 kg, the torso with
  the hip motors); point feet. The masses and lengths are those; the centres of mass (femur
  0.11 m from the hip, tibia 0.24 m from the knee: the knee motor sits in the femur, near the
  hip, and the tibia's mass toward the knee; torso 0.24 m above the hip) are ours, RABBIT-like,
  and each link's inertia about its centre of mass is that of a thin uniform rod of its length,
  m L^2 / 12 (iyy = ixx, izz = 0).

  The sagittal plane is x-z (x forward, z up); every joint turns about the y axis. A link's
  "absolute angle" is the rotation of its frame about +y (positive tilts its +z axis toward +x).
  The tree, from the stance foot (the world origin):
    ankle   (world -> stance_shin, axis +y):  the stance tibia's absolute angle;
    knee_st (stance_shin -> stance_thigh, axis -y): stance knee flexion (positive: the knee
            forward of the foot-hip line), the femur's angle is the tibia's minus knee_st;
    hip_st  (stance_thigh -> torso, axis -y): the torso's angle is the stance femur's minus hip_st;
    hip_sw  (stance_thigh -> swing_thigh, axis -y): the swing femur's angle is the stance
            femur's minus hip_sw (the paper's theta2 convention);
    knee_sw (swing_thigh -> swing_shin, axis +y): swing knee flexion (positive: the foot behind
            the knee), the swing tibia's angle is the swing femur's plus knee_sw.
  The stance leg's links point up their +z axes (foot to knee to hip), the swing leg's down
  their -z axes (hip to knee to foot); the swing foot is a massless link at the swing tibia's end.
-->
<robot name="rabbit">
  <link name="world"/>
  <link name="stance_shin">
    <!-- tibia: 3.2 kg, centre of mass 0.24 m from the knee (0.16 m from the foot) -->
    <inertial>
      <origin xyz="0 0 0.16" rpy="0 0 0"/>
      <mass value="3.2"/>
      <inertia ixx="0.04267" ixy="0" ixz="0" iyy="0.04267" iyz="0" izz="0"/>
    </inertial>
  </link>
  <link name="stance_thigh">
    <!-- femur: 6.8 kg, centre of mass 0.11 m from the hip (0.29 m from the knee) -->
    <inertial>
      <origin xyz="0 0 0.29" rpy="0 0 0"/>
      <mass value="6.8"/>
      <inertia ixx="0.09067" ixy="0" ixz="0" iyy="0.09067" iyz="0" izz="0"/>
    </inertial>
  </link>
  <link name="torso">
    <!-- torso: 20 kg, 0.625 m, centre of mass 0.24 m above the hip -->
    <inertial>
      <origin xyz="0 0 0.24" rpy="0 0 0"/>
      <mass value="20.0"/>
      <inertia ixx="0.651" ixy="0" ixz="0" iyy="0.651" iyz="0" izz="0"/>
    </inertial>
  </link>
  <link name="swing_thigh">
    <!-- femur: 6.8 kg, centre of mass 0.11 m below the hip -->
    <inertial>
      <origin xyz="0 0 -0.11" rpy="0 0 0"/>
      <mass value="6.8"/>
      <inertia ixx="0.09067" ixy="0" ixz="0" iyy="0.09067" iyz="0" izz="0"/>
    </inertial>
  </link>
  <link name="swing_shin">
    <!-- tibia: 3.2 kg, centre of mass 0.24 m below the knee -->
    <inertial>
      <origin xyz="0 0 -0.24" rpy="0 0 0"/>
      <mass value="3.2"/>
      <inertia ixx="0.04267" ixy="0" ixz="0" iyy="0.04267" iyz="0" izz="0"/>
    </inertial>
  </link>
  <link name="swing_foot"/>
  <joint name="ankle" type="revolute">
    <parent link="world"/>
    <child link="stance_shin"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.5707963267948966" upper="1.5707963267948966" effort="1000" velocity="100"/>
  </joint>
  <joint name="knee_st" type="revolute">
    <parent link="stance_shin"/>
    <child link="stance_thigh"/>
    <origin xyz="0 0 0.4" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="1.5" effort="150" velocity="100"/>
  </joint>
  <joint name="hip_st" type="revolute">
    <parent link="stance_thigh"/>
    <child link="torso"/>
    <origin xyz="0 0 0.4" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="150" velocity="100"/>
  </joint>
  <joint name="hip_sw" type="revolute">
    <parent link="stance_thigh"/>
    <child link="swing_thigh"/>
    <origin xyz="0 0 0.4" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="150" velocity="100"/>
  </joint>
  <joint name="knee_sw" type="revolute">
    <parent link="swing_thigh"/>
    <child link="swing_shin"/>
    <origin xyz="0 0 -0.4" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="1.5" effort="150" velocity="100"/>
  </joint>
  <joint name="swing_foot_fixed" type="fixed">
    <parent link="swing_shin"/>
    <child link="swing_foot"/>
    <origin xyz="0 0 -0.4" rpy="0 0 0"/>
  </joint>
</robot>
