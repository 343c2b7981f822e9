<?xml version="1.0"?>
<!--
  Wright's four-link walking-vehicle leg on its vehicle body
  (A. B. Wright, "Derivation of Equations of Motion for a Four Link Robotic Leg for Walking Vehicle").

  Frames, exactly as the paper's eqs 11, 13 and 15 define them (see docs/wright.md):
    body   the vehicle body, REP-103 style: x forward, y left, z up; origin at the body CM (R0).
           This is the link the free-flyer root joint (root_joint) moves.
    e0     the paper's body frame (e01, e02, e03), fixed to the body at its CM:
           e01 = x (forward), e02 = -y, e03 = -z (down).  The equations (the Euler sequence of eq 11
           with psi about E3, the gravity direction of eq 18, the inverse kinematics of eq 43) treat
           E3 / e03 as the vertical pointing along gravity, although the text says E2 is; stridyn follows
           the equations, so with the URDF world z up the paper's inertial frame E is world rotated by
           pi about x, and Pinocchio's default gravity (0, 0, -g) is +g E3.
    link1  (e11, e12, e13) at the shoulder joint X0 (e0 components): eq 13, [A]_10 rows are e1i in e0,
           so at q1 = 0: e11 = e03, e12 = e02, e13 = -e01; joint q1 rotates about e11 (its x axis) and
           link 1 runs along e11.
    link2..link4  (ei1, ei2, ei3), eq 15: frame i = frame i-1 rotated by q_i about e_{i-1,3} (= e_i3),
           origin at joint i, which sits L_{i-1} along e_{i-1,1}; link i runs along e_i1.
    foot   the foot point, L4 along e41 from joint 4 (frame axes = link 4 axes).
  Each link's CM is at x_Ci along its e_i1 axis; its principal inertias I_i,11, I_i,22, I_i,33 are about
  that CM in the link frame.  The foot spring (torque -k q4 on joint q4, eq 18) is not a URDF concept:
  its stiffness is kept in the <stridyn:foot_spring> element (read by stridyn.wright.model).

  Every parameter is a xacro argument named as LegParameters.xacro_overrides() names it; the defaults
  are LegParameters.example() (stridyn's documented assumption: the paper gives no numbers).
  Units: lengths [m], masses [kg], inertias [kg m^2], k [N m/rad].
-->
<robot name="wright_leg" xmlns:xacro="http://www.ros.org/wiki/xacro"
       xmlns:stridyn="https://github.com/stridyn/stridyn">

  <!-- Leg: link lengths L_i, CM positions x_Ci along e_i1, masses m_i (defaults: LegParameters.example()) -->
  <xacro:arg name="L1" default="0.08"/>
  <xacro:arg name="L2" default="0.42"/>
  <xacro:arg name="L3" default="0.36"/>
  <xacro:arg name="L4" default="0.12"/>
  <xacro:arg name="xc1" default="0.035"/>
  <xacro:arg name="xc2" default="0.19"/>
  <xacro:arg name="xc3" default="0.16"/>
  <xacro:arg name="xc4" default="0.05"/>
  <xacro:arg name="m1" default="0.6"/>
  <xacro:arg name="m2" default="1.6"/>
  <xacro:arg name="m3" default="1.2"/>
  <xacro:arg name="m4" default="0.3"/>
  <!-- principal moments of inertia of link i about its CM, in its link frame -->
  <xacro:arg name="I1_11" default="0.000305"/>
  <xacro:arg name="I1_22" default="0.0004450000000000001"/>
  <xacro:arg name="I1_33" default="0.0005"/>
  <xacro:arg name="I2_11" default="0.0005466666666666668"/>
  <xacro:arg name="I2_22" default="0.02373333333333333"/>
  <xacro:arg name="I2_33" default="0.023853333333333334"/>
  <xacro:arg name="I3_11" default="0.00025"/>
  <xacro:arg name="I3_22" default="0.013049999999999999"/>
  <xacro:arg name="I3_33" default="0.013119999999999998"/>
  <xacro:arg name="I4_11" default="3.8125e-05"/>
  <xacro:arg name="I4_22" default="0.00037562500000000004"/>
  <xacro:arg name="I4_33" default="0.0003825"/>
  <!-- foot-spring stiffness [N m/rad] and shoulder position X0 relative to the body CM (e0 components) -->
  <xacro:arg name="k" default="40.0"/>
  <xacro:arg name="X0_1" default="0.25"/>
  <xacro:arg name="X0_2" default="0.1"/>
  <xacro:arg name="X0_3" default="0.15"/>
  <!-- Vehicle body: a solid box (mass [kg], size [m] along body x, y, z) with its CM at the body origin -->
  <xacro:arg name="body_mass" default="20.0"/>
  <xacro:arg name="body_length" default="0.7"/>
  <xacro:arg name="body_width" default="0.4"/>
  <xacro:arg name="body_height" default="0.15"/>

  <xacro:property name="bm" value="$(arg body_mass)"/>
  <xacro:property name="bl" value="$(arg body_length)"/>
  <xacro:property name="bw" value="$(arg body_width)"/>
  <xacro:property name="bh" value="$(arg body_height)"/>

  <material name="body_grey"><color rgba="0.55 0.58 0.62 1"/></material>
  <material name="link_blue"><color rgba="0.20 0.45 0.80 1"/></material>
  <material name="joint_orange"><color rgba="0.95 0.55 0.15 1"/></material>
  <material name="foot_black"><color rgba="0.10 0.10 0.10 1"/></material>

  <link name="body">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="${bm}"/>
      <inertia ixx="${bm * (bw**2 + bh**2) / 12}" ixy="0" ixz="0"
               iyy="${bm * (bl**2 + bh**2) / 12}" iyz="0" izz="${bm * (bl**2 + bw**2) / 12}"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="${bl} ${bw} ${bh}"/></geometry>
      <material name="body_grey"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><box size="${bl} ${bw} ${bh}"/></geometry>
    </collision>
  </link>

  <!-- The paper's body frame e0 = body rotated by pi about x: e01 = x, e02 = -y, e03 = -z (down). -->
  <link name="e0"/>
  <joint name="body_to_e0" type="fixed">
    <parent link="body"/>
    <child link="e0"/>
    <origin xyz="0 0 0" rpy="${pi} 0 0"/>
  </joint>

  <!-- One leg link: frame at its proximal joint, running along its x axis (e_i1) for `length`,
       CM at `xc` on that axis, principal inertias in the link frame; a box for the eye. -->
  <xacro:macro name="leg_link" params="n length xc mass i11 i22 i33 width height">
    <link name="link${n}">
      <inertial>
        <origin xyz="${xc} 0 0" rpy="0 0 0"/>
        <mass value="${mass}"/>
        <inertia ixx="${i11}" ixy="0" ixz="0" iyy="${i22}" iyz="0" izz="${i33}"/>
      </inertial>
      <visual>
        <origin xyz="${length / 2} 0 0" rpy="0 0 0"/>
        <geometry><box size="${length} ${width} ${height}"/></geometry>
        <material name="link_blue"/>
      </visual>
      <collision>
        <origin xyz="${length / 2} 0 0" rpy="0 0 0"/>
        <geometry><box size="${length} ${width} ${height}"/></geometry>
      </collision>
    </link>
  </xacro:macro>

  <!-- A revolute joint with (effectively) no limits: Pinocchio ignores limits in dynamics, and a
       continuous joint would become a unit-circle joint (nq = 2) instead of the paper's angle q_i. -->
  <xacro:macro name="leg_joint" params="n parent xyz rpy axis">
    <joint name="q${n}" type="revolute">
      <parent link="${parent}"/>
      <child link="link${n}"/>
      <origin xyz="${xyz}" rpy="${rpy}"/>
      <axis xyz="${axis}"/>
      <limit lower="${-2 * pi}" upper="${2 * pi}" effort="200" velocity="20"/>
      <dynamics damping="0" friction="0"/>
    </joint>
  </xacro:macro>

  <!-- eq 13: [A]_10 = Ry(-pi/2)^T Rx(q1)^T in e0, i.e. joint 1 about e11 = e03, placed at X0 -->
  <xacro:leg_joint n="1" parent="e0" xyz="$(arg X0_1) $(arg X0_2) $(arg X0_3)" rpy="0 ${-pi / 2} 0" axis="1 0 0"/>
  <xacro:leg_link n="1" length="$(arg L1)" xc="$(arg xc1)" mass="$(arg m1)"
                  i11="$(arg I1_11)" i22="$(arg I1_22)" i33="$(arg I1_33)" width="0.06" height="0.05"/>
  <!-- eq 15: [A]_{i,i-1} = Rz(q_i)^T, joint i at L_{i-1} along e_{i-1,1}, about e_i3 -->
  <xacro:leg_joint n="2" parent="link1" xyz="$(arg L1) 0 0" rpy="0 0 0" axis="0 0 1"/>
  <xacro:leg_link n="2" length="$(arg L2)" xc="$(arg xc2)" mass="$(arg m2)"
                  i11="$(arg I2_11)" i22="$(arg I2_22)" i33="$(arg I2_33)" width="0.05" height="0.04"/>
  <xacro:leg_joint n="3" parent="link2" xyz="$(arg L2) 0 0" rpy="0 0 0" axis="0 0 1"/>
  <xacro:leg_link n="3" length="$(arg L3)" xc="$(arg xc3)" mass="$(arg m3)"
                  i11="$(arg I3_11)" i22="$(arg I3_22)" i33="$(arg I3_33)" width="0.04" height="0.03"/>
  <xacro:leg_joint n="4" parent="link3" xyz="$(arg L3) 0 0" rpy="0 0 0" axis="0 0 1"/>
  <xacro:leg_link n="4" length="$(arg L4)" xc="$(arg xc4)" mass="$(arg m4)"
                  i11="$(arg I4_11)" i22="$(arg I4_22)" i33="$(arg I4_33)" width="0.03" height="0.03"/>

  <!-- the foot point, where the ground force F_G acts (eqs 2, 23) -->
  <link name="foot">
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.02"/></geometry>
      <material name="foot_black"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.02"/></geometry>
    </collision>
  </link>
  <joint name="foot_point" type="fixed">
    <parent link="link4"/>
    <child link="foot"/>
    <origin xyz="$(arg L4) 0 0" rpy="0 0 0"/>
  </joint>

  <!-- foot spring of eq 18: torque -k (q4 - rest) on joint q4, k [N m/rad] -->
  <stridyn:foot_spring joint="q4" stiffness="$(arg k)" rest="0"/>
</robot>
