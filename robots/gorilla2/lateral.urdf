<?xml version="1.0"?>
<!--
  The reference robot's lateral model: the Collision Inverted Pendulum Model of the PDAC paper
  (Sec. 3.2.2, Figs. 6-7), an inverted pendulum of variable length in the frontal plane, with the
  lateral values of robots/gorilla2/reference-params.json (m = 22 kg, J = 0.6 kg m^2, l0 = 0.6 m).

  The frontal plane is y-z (y to the side, z up); the stance foot is the world origin. Joint
  coordinates are the paper's (Fig. 7(a)):
    q_phi = phi, the pendulum's angle from vertical, about the axis -x, so that phi > 0 tilts the
            pendulum toward +y: the centre of mass is at l (sin phi, cos phi) in (y, z). The
            other foot is on the +y side, foot_width = 0.16 m away, so that phase (A) falls
            toward it with phi increasing (phi0 < phi1) and, in the frame of the new stance
            foot (the same orientation), phase (B) swings up with phi increasing from
            phi2 < 0 to phi3 < 0 (Eqs. 50-51).
    q_l   = l, the pendulum's length: a prismatic joint along the pendulum whose zero is at the
            foot, and the whole robot's centre of mass is the origin of its child link, so that
            the joint coordinate is l itself.
  The pendulum is massless; the whole robot is the body link: m = 22 kg at distance l from the
  foot, J = 0.6 kg m^2 about its centre of mass (ixx: the axis of phi; iyy and izz do not enter
  the planar motion and are set equal). Then M(q) = diag(m l^2 + J, m) and
  G = (m g l sin phi, -m g cos phi): Eq. (57).
-->
<robot name="gorilla2_lateral">
  <link name="world"/>
  <link name="leg"/>
  <link name="body">
    <!-- m = 22 kg at the link origin (distance l from the foot), J = 0.6 kg m^2 -->
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="22.0"/>
      <inertia ixx="0.6" ixy="0" ixz="0" iyy="0.6" iyz="0" izz="0.6"/>
    </inertial>
  </link>
  <joint name="phi" type="revolute">
    <parent link="world"/>
    <child link="leg"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="-1 0 0"/>
    <limit lower="-1.5707963267948966" upper="1.5707963267948966" effort="1000" velocity="100"/>
  </joint>
  <joint name="l" type="prismatic">
    <parent link="leg"/>
    <child link="body"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="0.3" upper="0.9" effort="1000" velocity="10"/>
  </joint>
</robot>
