<?xml version="1.0"?>
<!-- A branching test robot for pdac: a continuous yaw joint, two legs, a prismatic joint, fixed
     joints with rotated origins (one in the middle of a chain), mixed non-unit axes, full inertia
     tensors with rotated inertial frames. Joint names sort alphabetically in file order so that
     Pinocchio's order (by name) and pdac's (file order, depth first) agree. -->
<robot name="tree">
  <link name="base"/>
  <link name="torso">
    <inertial>
      <origin xyz="0.01 -0.02 0.25" rpy="0.1 -0.2 0.3"/>
      <mass value="8.0"/>
      <inertia ixx="0.30" ixy="0.01" ixz="-0.02" iyy="0.25" iyz="0.015" izz="0.18"/>
    </inertial>
  </link>
  <link name="head">
    <inertial>
      <origin xyz="0.02 0.0 0.08" rpy="0 0.4 0"/>
      <mass value="2.0"/>
      <inertia ixx="0.012" ixy="0" ixz="0.001" iyy="0.011" iyz="0" izz="0.009"/>
    </inertial>
  </link>
  <link name="left_thigh">
    <inertial>
      <origin xyz="0.0 0.01 -0.2" rpy="0 0 0"/>
      <mass value="3.0"/>
      <inertia ixx="0.05" ixy="0.002" ixz="0" iyy="0.048" iyz="-0.003" izz="0.01"/>
    </inertial>
  </link>
  <link name="left_shin">
    <inertial>
      <origin xyz="0.0 0.0 -0.18" rpy="0.2 0 0"/>
      <mass value="2.0"/>
      <inertia ixx="0.03" ixy="0" ixz="0" iyy="0.03" iyz="0" izz="0.004"/>
    </inertial>
  </link>
  <link name="right_thigh">
    <inertial>
      <origin xyz="0.01 0.0 -0.21" rpy="-0.1 0.05 0.2"/>
      <mass value="3.2"/>
      <inertia ixx="0.052" ixy="-0.001" ixz="0.002" iyy="0.05" iyz="0.001" izz="0.011"/>
    </inertial>
  </link>
  <link name="right_foot">
    <inertial>
      <origin xyz="0.05 0.0 -0.02" rpy="0 0 0"/>
      <mass value="0.8"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.003" iyz="0" izz="0.003"/>
    </inertial>
  </link>
  <link name="right_toe">
    <inertial>
      <origin xyz="0.03 0.0 0.0" rpy="0 0 0"/>
      <mass value="0.2"/>
      <inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.0002" iyz="0" izz="0.0002"/>
    </inertial>
  </link>
  <joint name="a_torso_yaw" type="continuous">
    <parent link="base"/>
    <child link="torso"/>
    <origin xyz="0 0 0.9" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>
  <joint name="b_head_fixed" type="fixed">
    <parent link="torso"/>
    <child link="head"/>
    <origin xyz="0 0 0.5" rpy="0.05 0.1 -0.2"/>
  </joint>
  <joint name="c_left_hip" type="revolute">
    <parent link="torso"/>
    <child link="left_thigh"/>
    <origin xyz="0 0.1 0" rpy="0.2 0 0.1"/>
    <axis xyz="1 2 0"/>
    <limit lower="-2" upper="2" effort="100" velocity="10"/>
  </joint>
  <joint name="d_left_knee_slide" type="prismatic">
    <parent link="left_thigh"/>
    <child link="left_shin"/>
    <origin xyz="0 0 -0.4" rpy="0 0.3 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.2" upper="0.2" effort="100" velocity="1"/>
  </joint>
  <joint name="e_right_hip" type="revolute">
    <parent link="torso"/>
    <child link="right_thigh"/>
    <origin xyz="0 -0.1 0" rpy="-0.2 0.1 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" effort="100" velocity="10"/>
  </joint>
  <joint name="f_right_ankle_fixed" type="fixed">
    <parent link="right_thigh"/>
    <child link="right_foot"/>
    <origin xyz="0 0 -0.45" rpy="0 -0.3 0.2"/>
  </joint>
  <joint name="g_right_toe" type="revolute">
    <parent link="right_foot"/>
    <child link="right_toe"/>
    <origin xyz="0.1 0 -0.03" rpy="0 0 0"/>
    <axis xyz="0 1 1"/>
    <limit lower="-1" upper="1" effort="100" velocity="10"/>
  </joint>
</robot>
