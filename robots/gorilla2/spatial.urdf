<?xml version="1.0"?>
<!--
  The reference robot in 3-D: the lower body of a Gorilla-Robot-II-like biped (22 kg, about
  1.0 m; the PDAC paper's robot), as one spatial tree rooted at the stance foot's point contact.
  The planar models robots/gorilla2/sagittal.urdf (the paper's 3-link model, Fig. 3) and
  robots/gorilla2/lateral.urdf (the CIPM, Figs. 6-7) are views of it; docs/ROBOT3D.md derives
  them from this file and lists where they differ from the reference parameters.

  Frames: x forward, y to the left, z up; the world origin is the stance foot's contact point.
  This file has the RIGHT leg in stance: the swing (left) hip is w = 0.16 m to +y of the stance
  hip, the foot width of the reference robot, and the legs are straight under the hips.

  Joints, from the stance foot up and out to the swing foot (10 degrees of freedom):
    stance_ankle_roll  (axis -x)  passive: the point contact's roll; positive tilts the robot
                                  toward +y, the swing side, as the CIPM's phi (lateral.urdf)
    stance_ankle_pitch (axis +y)  passive: theta1 of the sagittal model, the stance leg's angle
                                  from vertical (positive moves the hip forward, +x)
    stance_knee        (axis -y)  flexion positive (the hip moves back over the shank)
    stance_hip_pitch   (axis -y)  theta3 of the sagittal model: the trunk's absolute pitch is
                                  theta1 + gamma - theta3 (knee straight), gamma the trunk's
                                  forward lean, in its inertial frame
    stance_hip_roll    (axis -x)  the trunk relative to the stance leg in the frontal plane
    swing_hip_roll     (axis -x)  the swing leg relative to the trunk; the swing leg hangs
                                  vertically when all joints are 0
    swing_hip_pitch    (axis -y)  theta2 - theta3 of the sagittal model: the swing leg's absolute
                                  pitch is theta1 - theta3 - q (knees straight), i.e.
                                  theta1 - theta2 as in sagittal.urdf
    swing_knee         (axis +y)  flexion positive (the foot moves back)
    swing_ankle_pitch  (axis +y)
    swing_ankle_roll   (axis -x)
  The swing foot is a massless link whose origin is the swing contact point.

  Masses (sum 22 kg) and lengths follow reference-params.json's sagittal model: each leg is
  l = 0.5 m, a foot (0.2 kg at the ankle, which is the contact point: the feet are points), a
  shank (ankle to knee, 0.25 m, 1.8 kg, its centre of mass at the knee) and a thigh (knee to hip,
  0.25 m, 2 kg, centre of mass 0.375 m above the ankle). With the knee straight the leg is
  m = 4 kg with its centre of mass 0.3 m from the ankle (0.2 m from the hip) and
  J = 0.00025 + 0.013 + 0.013 + 0.2 (0.3)^2 + 1.8 (0.05)^2 + 2 (0.075)^2 = 0.06 kg m^2 about it
  (pitch): m1, a1, J1 and m2, a2, J2 of the sagittal model. The stance foot is fixed to the
  stance shank (the passive ankle turns the whole robot about the contact point); the swing
  foot turns with the swing ankle. The trunk (with the pelvis) is m3 = 14 kg, 0.2 m above the middle of
  the hips, iyy = J3 = 0.25 kg m^2. The roll and yaw inertias (ixx, izz), which no planar
  model has, are chosen for a slender leg and a wide trunk.

  The tree is its own mirror image read from the other foot: every joint's axis is along x or y
  of frames that all coincide when the joints are at zero (the lean is in the trunk's inertial
  frame, not at a joint), so the robot after a step, on the other foot, is this file with y
  mirrored, and relabelling the legs at an impact is exact.
-->
<robot name="gorilla2_spatial">
  <link name="world"/>

  <!-- the stance leg -->
  <link name="stance_ankle"/>
  <link name="stance_foot">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.2"/>
      <inertia ixx="0.00025" ixy="0" ixz="0" iyy="0.00025" iyz="0" izz="0.0004"/>
    </inertial>
  </link>
  <link name="stance_shank">
    <inertial>
      <origin xyz="0 0 0.25" rpy="0 0 0"/>
      <mass value="1.8"/>
      <inertia ixx="0.013" ixy="0" ixz="0" iyy="0.013" iyz="0" izz="0.002"/>
    </inertial>
  </link>
  <link name="stance_thigh">
    <inertial>
      <origin xyz="0 0 0.125" rpy="0 0 0"/>
      <mass value="2.0"/>
      <inertia ixx="0.013" ixy="0" ixz="0" iyy="0.013" iyz="0" izz="0.003"/>
    </inertial>
  </link>
  <link name="stance_hip"/>

  <!-- the trunk and pelvis; its frame is at the stance hip -->
  <link name="trunk">
    <inertial>
      <!-- 0.2 m from the hips' middle along the trunk, which leans forward by gamma = 0.013181
           rad (reference-params.json): (0.2 sin(gamma), 0.08, 0.2 cos(gamma)), the tensor in
           the leaning frame -->
      <origin xyz="0.0026361236656428236 0.08 0.19998262637544151" rpy="0 0.013181 0"/>
      <mass value="14.0"/>
      <inertia ixx="0.3" ixy="0" ixz="0" iyy="0.25" iyz="0" izz="0.2"/>
    </inertial>
  </link>

  <!-- the swing leg -->
  <link name="swing_hip"/>
  <link name="swing_thigh">
    <inertial>
      <origin xyz="0 0 -0.125" rpy="0 0 0"/>
      <mass value="2.0"/>
      <inertia ixx="0.013" ixy="0" ixz="0" iyy="0.013" iyz="0" izz="0.003"/>
    </inertial>
  </link>
  <link name="swing_shank">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1.8"/>
      <inertia ixx="0.013" ixy="0" ixz="0" iyy="0.013" iyz="0" izz="0.002"/>
    </inertial>
  </link>
  <link name="swing_ankle"/>
  <link name="swing_foot">
    <!-- its origin is the swing contact point -->
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.2"/>
      <inertia ixx="0.00025" ixy="0" ixz="0" iyy="0.00025" iyz="0" izz="0.0004"/>
    </inertial>
  </link>

  <joint name="stance_ankle_roll" type="revolute">
    <parent link="world"/>
    <child link="stance_ankle"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="-1 0 0"/>
    <limit lower="-0.7" upper="0.7" effort="1000" velocity="100"/>
  </joint>
  <joint name="stance_ankle_pitch" type="revolute">
    <parent link="stance_ankle"/>
    <child link="stance_shank"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.5707963267948966" upper="1.5707963267948966" effort="1000" velocity="100"/>
  </joint>
  <joint name="stance_foot_fixed" type="fixed">
    <parent link="stance_shank"/>
    <child link="stance_foot"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <joint name="stance_knee" type="revolute">
    <parent link="stance_shank"/>
    <child link="stance_thigh"/>
    <origin xyz="0 0 0.25" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-0.2" upper="2.5" effort="1000" velocity="100"/>
  </joint>
  <joint name="stance_hip_pitch" type="revolute">
    <parent link="stance_thigh"/>
    <child link="stance_hip"/>
    <origin xyz="0 0 0.25" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="1000" velocity="100"/>
  </joint>
  <joint name="stance_hip_roll" type="revolute">
    <parent link="stance_hip"/>
    <child link="trunk"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="-1 0 0"/>
    <limit lower="-0.7" upper="0.7" effort="1000" velocity="100"/>
  </joint>
  <joint name="swing_hip_roll" type="revolute">
    <parent link="trunk"/>
    <child link="swing_hip"/>
    <!-- w = 0.16 m, the foot width -->
    <origin xyz="0 0.16 0" rpy="0 0 0"/>
    <axis xyz="-1 0 0"/>
    <limit lower="-0.7" upper="0.7" effort="1000" velocity="100"/>
  </joint>
  <joint name="swing_hip_pitch" type="revolute">
    <parent link="swing_hip"/>
    <child link="swing_thigh"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="1000" velocity="100"/>
  </joint>
  <joint name="swing_knee" type="revolute">
    <parent link="swing_thigh"/>
    <child link="swing_shank"/>
    <origin xyz="0 0 -0.25" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.2" upper="2.5" effort="1000" velocity="100"/>
  </joint>
  <joint name="swing_ankle_pitch" type="revolute">
    <parent link="swing_shank"/>
    <child link="swing_ankle"/>
    <origin xyz="0 0 -0.25" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.5707963267948966" upper="1.5707963267948966" effort="1000" velocity="100"/>
  </joint>
  <joint name="swing_ankle_roll" type="revolute">
    <parent link="swing_ankle"/>
    <child link="swing_foot"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="-1 0 0"/>
    <limit lower="-0.7" upper="0.7" effort="1000" velocity="100"/>
  </joint>
</robot>
