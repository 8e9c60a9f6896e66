<?xml version="1.0"?>
<!--
  The compass-gait walker (Goswami, Espiau and Keramane 1996; Garcia et al. 1998): two straight
  legs of length l = 1 m joined at the hip, each a point mass m = 5 kg at a = 0.5 m from its foot
  (b = 0.5 m from the hip), and a point mass m_H = 10 kg at the hip. The legs are points masses:
  their inertias about their own centres of mass are zero.

  The sagittal plane is x-z (x forward, z up); every joint turns about the y axis, with the
  conventions of the PDAC paper's Fig. 3 (and of robots/gorilla2/sagittal.urdf):
    q_ankle = theta1, the stance leg's angle from vertical (positive moves the hip forward, +x);
    q_hip   = theta2, from the stance leg to the swing leg (axis -y: the swing leg's absolute
              angle is theta1 - theta2).
  The stance foot is the world origin; the swing foot is a massless link at the end of the
  swing leg; the hip mass is a link fixed to the top of the stance leg.
-->
<robot name="compass">
  <link name="world"/>
  <link name="stance_leg">
    <!-- m = 5 kg at a = 0.5 m from the foot, a point mass -->
    <inertial>
      <origin xyz="0 0 0.5" rpy="0 0 0"/>
      <mass value="5.0"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>
    </inertial>
  </link>
  <link name="hip">
    <!-- m_H = 10 kg at the hip, a point mass -->
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="10.0"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>
    </inertial>
  </link>
  <link name="swing_leg">
    <!-- m = 5 kg at b = 0.5 m below the hip, a point mass -->
    <inertial>
      <origin xyz="0 0 -0.5" rpy="0 0 0"/>
      <mass value="5.0"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>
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
    <origin xyz="0 0 1.0" rpy="0 0 0"/>
  </joint>
  <joint name="hip" type="revolute">
    <parent link="stance_leg"/>
    <child link="swing_leg"/>
    <!-- l = 1 m: the hip is at the top of the stance leg -->
    <origin xyz="0 0 1.0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="1000" velocity="100"/>
  </joint>
  <joint name="swing_foot_fixed" type="fixed">
    <parent link="swing_leg"/>
    <child link="swing_foot"/>
    <origin xyz="0 0 -1.0" rpy="0 0 0"/>
  </joint>
</robot>
