<?xml version="1.0"?>
<!-- A three-joint arm carrying a two-finger gripper: finger_r mimics finger_l with
     multiplier -1 and an offset, as parallel-jaw grippers are described in URDF. The golden
     values in gripper.json are Pinocchio's for this file (see make_golden.py). -->
<robot name="gripper">
  <link name="base">
    <inertial>
      <origin xyz="0 0 0.05"/>
      <mass value="2.0"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/>
    </inertial>
  </link>
  <link name="upper">
    <inertial>
      <origin xyz="0.02 0.01 0.15" rpy="0.1 -0.2 0.3"/>
      <mass value="1.3"/>
      <inertia ixx="0.012" ixy="0.001" ixz="-0.0005" iyy="0.011" iyz="0.0007" izz="0.004"/>
    </inertial>
  </link>
  <link name="fore">
    <inertial>
      <origin xyz="0.12 -0.01 0.02"/>
      <mass value="0.9"/>
      <inertia ixx="0.002" ixy="0.0002" ixz="0" iyy="0.008" iyz="-0.0003" izz="0.0085"/>
    </inertial>
  </link>
  <link name="wrist">
    <inertial>
      <origin xyz="0.03 0 0.005"/>
      <mass value="0.4"/>
      <inertia ixx="0.0004" ixy="0" ixz="0.00005" iyy="0.0005" iyz="0" izz="0.0006"/>
    </inertial>
  </link>
  <link name="palm">
    <inertial>
      <origin xyz="0.02 0 0"/>
      <mass value="0.25"/>
      <inertia ixx="0.0002" ixy="0" ixz="0" iyy="0.0003" iyz="0" izz="0.0003"/>
    </inertial>
  </link>
  <link name="finger_left">
    <inertial>
      <origin xyz="0.03 0.005 0"/>
      <mass value="0.06"/>
      <inertia ixx="0.00001" ixy="0.000002" ixz="0" iyy="0.00003" iyz="0" izz="0.00003"/>
    </inertial>
  </link>
  <link name="finger_right">
    <inertial>
      <origin xyz="0.03 -0.004 0.001"/>
      <mass value="0.07"/>
      <inertia ixx="0.000012" ixy="-0.000002" ixz="0" iyy="0.000031" iyz="0" izz="0.000033"/>
    </inertial>
  </link>

  <joint name="shoulder" type="revolute">
    <parent link="base"/><child link="upper"/>
    <origin xyz="0 0 0.1"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="10" velocity="5"/>
  </joint>
  <joint name="elbow" type="revolute">
    <parent link="upper"/><child link="fore"/>
    <origin xyz="0.01 0 0.3" rpy="0 0.2 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.5" upper="2.5" effort="10" velocity="5"/>
  </joint>
  <joint name="wrist" type="continuous">
    <parent link="fore"/><child link="wrist"/>
    <origin xyz="0.25 0 0" rpy="0.1 0 -0.15"/>
    <axis xyz="1 0 0.2"/>
  </joint>
  <joint name="palm_mount" type="fixed">
    <parent link="wrist"/><child link="palm"/>
    <origin xyz="0.06 0 0" rpy="0 0 0.05"/>
  </joint>
  <joint name="finger_l" type="prismatic">
    <parent link="palm"/><child link="finger_left"/>
    <origin xyz="0.04 0.01 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="0.04" effort="20" velocity="0.2"/>
  </joint>
  <joint name="finger_r" type="prismatic">
    <parent link="palm"/><child link="finger_right"/>
    <origin xyz="0.04 -0.01 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.04" upper="0" effort="20" velocity="0.2"/>
    <mimic joint="finger_l" multiplier="-1" offset="0.005"/>
  </joint>
</robot>
