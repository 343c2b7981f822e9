<?xml version="1.0"?>
<!--
  STriDER, the three-legged robot of Ren, Morazzani and Hong, "Forward and inverse displacement analysis
  of a novel three-legged mobile robot based on the kinematics of in-parallel manipulators" (DETC2007-34606).

  Frames (see docs/strider.md):
    body            body frame {x_B, y_B, z_B}: origin at the body centre, z_B normal to the body (up in
                    the nominal stance), x_B toward leg 1.  The free-flyer root joint (root_joint) moves it.
    legI_link0      frame 0i: body frame rotated by the leg angle phi_i (0, 120, 240 deg) about z_B and
                    moved L0 along the rotated x axis (the hip; body link L0).
    legI_hip        DH frame 1i = frame 0i * A_1, A_1 = Rz(theta1 + 90 deg) Tx(L1) Rx(90 deg) (Table 2
                    link 1).  z_1i is the rotator axis J2; here it points radially outward.
    legI_pelvis     frame 1i rotated by Θ2 about z_1i (joint legI_J2, the hip rotator).
    legI_thigh      frame 2i rotated by Θ3 about z_2i (joint legI_J3, the hip flexure), where frame 2i =
                    pelvis * Rz(-90 deg) Tz(L2) Rx(90 deg) (Table 2 link 2 with alpha_2 = 90 deg: the
                    printed alpha_2 = 0 would make J2, J3, J4 parallel and does not reproduce Table 5).
    legI_shank      frame 3i rotated by Θ4 about z_3i (joint legI_J4, the knee); frame 3i = thigh * Tx(L3).
    legI_foot       DH frame 4i = shank * Tx(L4): its origin is the foot contact point P_i.
  So the thigh and shank run along their link x axes, the pelvis along its z axis, exactly as the
  standard DH product A_1(Θ1) A_2(Θ2) A_3(Θ3) A_4(Θ4) of the corrected Table 2.

  The hip abductor J1 is not an active joint in the paper (one motor aligns all three, Θ1 = 0 during
  the analysis): it is the FIXED joint legI_J1 with the angle theta1 baked into its origin, so
  nq = 7 + 9 = 16 and nv = 6 + 9 = 15 for the free-flyer model.  J2-J4 are revolute joints with nominal
  limits (-pi, pi]; nothing in stridyn clamps them.

  Masses and inertias are NOT in the paper.  Assumed (documented in docs/strider.md): body 2.5 kg solid
  cylinder (radius body_radius, height body_height), pelvis 0.2 kg, thigh 0.5 kg, shank 0.7 kg, each a
  solid rod of radius link_radius with its centre of mass at its midpoint; total 6.7 kg.
  Units: lengths [m], angles [rad], masses [kg].
-->
<robot name="strider" xmlns:xacro="http://www.ros.org/wiki/xacro">

  <!-- §4.1 link lengths [m] and the (constant) abductor angle [rad] -->
  <xacro:arg name="L0" default="0.0935"/>
  <xacro:arg name="L1" default="0.0"/>
  <xacro:arg name="L2" default="0.0935"/>
  <xacro:arg name="L3" default="0.5"/>
  <xacro:arg name="L4" default="1.3"/>
  <xacro:arg name="theta1" default="0.0"/>
  <!-- assumed masses [kg] (not in the paper) -->
  <xacro:arg name="m_body" default="2.5"/>
  <xacro:arg name="m_pelvis" default="0.2"/>
  <xacro:arg name="m_thigh" default="0.5"/>
  <xacro:arg name="m_shank" default="0.7"/>
  <!-- assumed shape for inertia and visuals [m] -->
  <xacro:arg name="body_radius" default="0.12"/>
  <xacro:arg name="body_height" default="0.06"/>
  <xacro:arg name="link_radius" default="0.015"/>

  <xacro:property name="L0" value="$(arg L0)"/>
  <xacro:property name="L1" value="$(arg L1)"/>
  <xacro:property name="L2" value="$(arg L2)"/>
  <xacro:property name="L3" value="$(arg L3)"/>
  <xacro:property name="L4" value="$(arg L4)"/>
  <xacro:property name="theta1" value="$(arg theta1)"/>
  <xacro:property name="m_body" value="$(arg m_body)"/>
  <xacro:property name="m_pelvis" value="$(arg m_pelvis)"/>
  <xacro:property name="m_thigh" value="$(arg m_thigh)"/>
  <xacro:property name="m_shank" value="$(arg m_shank)"/>
  <xacro:property name="rb" value="$(arg body_radius)"/>
  <xacro:property name="hb" value="$(arg body_height)"/>
  <xacro:property name="rl" value="$(arg link_radius)"/>

  <material name="body_grey"><color rgba="0.35 0.35 0.4 1"/></material>
  <material name="link_orange"><color rgba="0.95 0.55 0.15 1"/></material>
  <material name="link_blue"><color rgba="0.2 0.45 0.85 1"/></material>
  <material name="foot_black"><color rgba="0.1 0.1 0.1 1"/></material>

  <!-- Solid rod of mass m, length len, along axis "x" or "z" of its link, from the origin. -->
  <xacro:macro name="rod_inertial" params="m length axis">
    <xacro:property name="Ia" value="${m * rl * rl / 2}"/>
    <xacro:property name="It" value="${m * (3 * rl * rl + length * length) / 12}"/>
    <inertial>
      <xacro:if value="${axis == 'x'}">
        <origin xyz="${length / 2} 0 0" rpy="0 0 0"/>
        <mass value="${m}"/>
        <inertia ixx="${Ia}" ixy="0" ixz="0" iyy="${It}" iyz="0" izz="${It}"/>
      </xacro:if>
      <xacro:if value="${axis == 'z'}">
        <origin xyz="0 0 ${length / 2}" rpy="0 0 0"/>
        <mass value="${m}"/>
        <inertia ixx="${It}" ixy="0" ixz="0" iyy="${It}" iyz="0" izz="${Ia}"/>
      </xacro:if>
    </inertial>
  </xacro:macro>

  <xacro:macro name="rod_visual" params="length axis material">
    <xacro:if value="${length > 0}">
      <visual>
        <xacro:if value="${axis == 'x'}"><origin xyz="${length / 2} 0 0" rpy="0 ${pi / 2} 0"/></xacro:if>
        <xacro:if value="${axis == 'z'}"><origin xyz="0 0 ${length / 2}" rpy="0 0 0"/></xacro:if>
        <geometry><cylinder radius="${rl}" length="${length}"/></geometry>
        <material name="${material}"/>
      </visual>
    </xacro:if>
  </xacro:macro>

  <link name="body">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="${m_body}"/>
      <inertia ixx="${m_body * (3 * rb * rb + hb * hb) / 12}" ixy="0" ixz="0"
               iyy="${m_body * (3 * rb * rb + hb * hb) / 12}" iyz="0" izz="${m_body * rb * rb / 2}"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="${rb}" length="${hb}"/></geometry>
      <material name="body_grey"/>
    </visual>
    <visual>  <!-- marker on +x_B (toward leg 1) -->
      <origin xyz="${rb} 0 ${hb / 2}" rpy="0 0 0"/>
      <geometry><box size="0.03 0.03 0.01"/></geometry>
      <material name="link_orange"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="${rb}" length="${hb}"/></geometry>
    </collision>
  </link>

  <!-- One leg, number n, at angle phi [rad] about z_B from x_B. -->
  <xacro:macro name="strider_leg" params="n phi">
    <joint name="leg${n}_hip_mount" type="fixed">
      <parent link="body"/>
      <child link="leg${n}_link0"/>
      <origin xyz="${L0 * cos(phi)} ${L0 * sin(phi)} 0" rpy="0 0 ${phi}"/>
    </joint>
    <link name="leg${n}_link0"/>

    <!-- Abductor J1 held at theta1: Table 2 link 1, A_1 = Rz(theta1 + pi/2) Tx(L1) Rx(pi/2) -->
    <joint name="leg${n}_J1" type="fixed">
      <parent link="leg${n}_link0"/>
      <child link="leg${n}_hip"/>
      <origin xyz="${L1 * cos(theta1 + pi / 2)} ${L1 * sin(theta1 + pi / 2)} 0" rpy="${pi / 2} 0 ${theta1 + pi / 2}"/>
    </joint>
    <link name="leg${n}_hip">
      <visual>
        <geometry><sphere radius="${1.6 * rl}"/></geometry>
        <material name="body_grey"/>
      </visual>
    </link>

    <!-- Hip rotator J2 about z_1i -->
    <joint name="leg${n}_J2" type="revolute">
      <parent link="leg${n}_hip"/>
      <child link="leg${n}_pelvis"/>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <axis xyz="0 0 1"/>
      <limit lower="${-pi}" upper="${pi}" effort="50" velocity="10"/>
    </joint>
    <link name="leg${n}_pelvis">
      <xacro:rod_inertial m="${m_pelvis}" length="${L2}" axis="z"/>
      <xacro:rod_visual length="${L2}" axis="z" material="body_grey"/>
    </link>

    <!-- Hip flexure J3 about z_2i; Table 2 link 2 (corrected): Rz(Θ2 - pi/2) Tz(L2) Rx(pi/2) -->
    <joint name="leg${n}_J3" type="revolute">
      <parent link="leg${n}_pelvis"/>
      <child link="leg${n}_thigh"/>
      <origin xyz="0 0 ${L2}" rpy="${pi / 2} 0 ${-pi / 2}"/>
      <axis xyz="0 0 1"/>
      <limit lower="${-pi}" upper="${pi}" effort="50" velocity="10"/>
    </joint>
    <link name="leg${n}_thigh">
      <xacro:rod_inertial m="${m_thigh}" length="${L3}" axis="x"/>
      <xacro:rod_visual length="${L3}" axis="x" material="link_orange"/>
      <visual>
        <geometry><sphere radius="${1.4 * rl}"/></geometry>
        <material name="body_grey"/>
      </visual>
    </link>

    <!-- Knee J4 about z_3i; Table 2 link 3: Rz(Θ3) Tx(L3) -->
    <joint name="leg${n}_J4" type="revolute">
      <parent link="leg${n}_thigh"/>
      <child link="leg${n}_shank"/>
      <origin xyz="${L3} 0 0" rpy="0 0 0"/>
      <axis xyz="0 0 1"/>
      <limit lower="${-pi}" upper="${pi}" effort="50" velocity="10"/>
    </joint>
    <link name="leg${n}_shank">
      <xacro:rod_inertial m="${m_shank}" length="${L4}" axis="x"/>
      <xacro:rod_visual length="${L4}" axis="x" material="link_blue"/>
      <visual>
        <geometry><sphere radius="${1.4 * rl}"/></geometry>
        <material name="body_grey"/>
      </visual>
    </link>

    <!-- Foot contact point P_i; Table 2 link 4: Rz(Θ4) Tx(L4) -->
    <joint name="leg${n}_foot_joint" type="fixed">
      <parent link="leg${n}_shank"/>
      <child link="leg${n}_foot"/>
      <origin xyz="${L4} 0 0" rpy="0 0 0"/>
    </joint>
    <link name="leg${n}_foot">
      <visual>
        <geometry><sphere radius="${1.5 * rl}"/></geometry>
        <material name="foot_black"/>
      </visual>
      <collision>
        <geometry><sphere radius="${1.5 * rl}"/></geometry>
      </collision>
    </link>
  </xacro:macro>

  <xacro:strider_leg n="1" phi="0.0"/>
  <xacro:strider_leg n="2" phi="${2 * pi / 3}"/>
  <xacro:strider_leg n="3" phi="${4 * pi / 3}"/>
</robot>
