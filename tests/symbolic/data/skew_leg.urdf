<?xml version="1.0"?>
<!-- A test leg for the equation generator: skewed joint axes, rotated joint origins and inertial frames,
     products of inertia, a prismatic and a continuous joint, a massive link folded in by a fixed joint,
     a second leg (another branch) and a planar-jointed arm (a chain the generator must refuse). -->
<robot name="skew_leg">
  <link name="body">
    <inertial><origin xyz="0.01 -0.02 0.03" rpy="0.1 0.2 0.3"/><mass value="8.0"/>
      <inertia ixx="0.3" ixy="0.01" ixz="-0.02" iyy="0.4" iyz="0.015" izz="0.5"/></inertial>
  </link>
  <link name="hip">
    <inertial><origin xyz="0.02 0.01 -0.03" rpy="0.4 -0.3 0.2"/><mass value="0.9"/>
      <inertia ixx="0.004" ixy="0.0004" ixz="-0.0003" iyy="0.005" iyz="0.0002" izz="0.003"/></inertial>
  </link>
  <joint name="hip_skew" type="revolute">
    <parent link="body"/><child link="hip"/>
    <origin xyz="0.25 0.12 -0.05" rpy="0.3 -0.2 0.5"/><axis xyz="0.3 0.5 0.81"/>
    <limit lower="-3" upper="3" effort="50" velocity="10"/>
  </joint>
  <link name="thigh">
    <inertial><origin xyz="0.05 -0.01 -0.12" rpy="-0.5 0.25 0.7"/><mass value="1.7"/>
      <inertia ixx="0.02" ixy="-0.002" ixz="0.001" iyy="0.018" iyz="0.0015" izz="0.006"/></inertial>
  </link>
  <joint name="thigh_spin" type="continuous">
    <parent link="hip"/><child link="thigh"/>
    <origin xyz="0.03 0.06 -0.04" rpy="0 0.6 -0.4"/><axis xyz="0 -0.6 0.8"/>
  </joint>
  <link name="slider">
    <inertial><origin xyz="0.0 0.02 -0.06" rpy="0.2 0.1 -0.3"/><mass value="0.6"/>
      <inertia ixx="0.003" ixy="0.0002" ixz="0.0001" iyy="0.0025" iyz="-0.0003" izz="0.001"/></inertial>
  </link>
  <joint name="shin_slide" type="prismatic">
    <parent link="thigh"/><child link="slider"/>
    <origin xyz="0.02 -0.01 -0.3" rpy="0.1 -0.3 0.2"/><axis xyz="0.2 -0.1 -0.97"/>
    <limit lower="-0.1" upper="0.1" effort="100" velocity="1"/>
  </joint>
  <link name="shank">
    <inertial><origin xyz="0.01 0.0 -0.11" rpy="0.3 0.3 0.3"/><mass value="0.8"/>
      <inertia ixx="0.008" ixy="0.0003" ixz="-0.0004" iyy="0.0075" iyz="0.0002" izz="0.0012"/></inertial>
  </link>
  <joint name="knee" type="revolute">
    <parent link="slider"/><child link="shank"/>
    <origin xyz="0.0 0.03 -0.08" rpy="-0.2 0.1 0.0"/><axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="50" velocity="10"/>
  </joint>
  <!-- a massive foot folded into the shank -->
  <link name="foot_pad">
    <inertial><origin xyz="0.01 0.005 -0.01" rpy="0.5 0 0.2"/><mass value="0.25"/>
      <inertia ixx="0.0004" ixy="0.00002" ixz="0.0" iyy="0.0005" iyz="0.00001" izz="0.0003"/></inertial>
  </link>
  <joint name="ankle_fixed" type="fixed">
    <parent link="shank"/><child link="foot_pad"/><origin xyz="0.02 0.0 -0.25" rpy="0.2 -0.1 0.4"/>
  </joint>
  <link name="foot"/>
  <joint name="foot_point" type="fixed">
    <parent link="foot_pad"/><child link="foot"/><origin xyz="0.0 0.01 -0.03" rpy="0.3 0.2 0.1"/>
  </joint>
  <!-- another leg: a branch the generator ignores -->
  <link name="other">
    <inertial><origin xyz="0 0 -0.1"/><mass value="1.2"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.002"/></inertial>
  </link>
  <joint name="other_hip" type="revolute">
    <parent link="body"/><child link="other"/><origin xyz="-0.25 0.12 -0.05"/><axis xyz="1 0 0"/>
    <limit lower="-3" upper="3" effort="50" velocity="10"/>
  </joint>
  <!-- an arm on a planar joint: not a 1-DoF chain -->
  <link name="arm_base">
    <inertial><origin xyz="0 0 0.05"/><mass value="0.5"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
  </link>
  <joint name="arm_planar" type="planar">
    <parent link="body"/><child link="arm_base"/><origin xyz="0 0 0.1"/><axis xyz="0 0 1"/>
  </joint>
  <link name="hand">
    <inertial><origin xyz="0 0 0.1"/><mass value="0.3"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.0005"/></inertial>
  </link>
  <joint name="wrist" type="revolute">
    <parent link="arm_base"/><child link="hand"/><origin xyz="0 0 0.2"/><axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="5" velocity="10"/>
  </joint>
  <!-- a drone on a floating joint: not a 1-DoF chain either -->
  <link name="drone">
    <inertial><origin xyz="0 0 0"/><mass value="0.4"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.002"/></inertial>
  </link>
  <joint name="drone_float" type="floating">
    <parent link="body"/><child link="drone"/><origin xyz="0 0 0.5"/>
  </joint>
  <link name="rotor">
    <inertial><origin xyz="0 0 0"/><mass value="0.05"/><inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.0001" iyz="0" izz="0.0002"/></inertial>
  </link>
  <joint name="rotor_spin" type="continuous">
    <parent link="drone"/><child link="rotor"/><origin xyz="0 0 0.05"/><axis xyz="0 0 1"/>
  </joint>
</robot>
