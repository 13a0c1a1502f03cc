<?xml version="1.0"?>
<!-- KUKA LBR iiwa 14 R820, from machines-in-motion/robot_properties_kuka (BSD-3-Clause, (c) Machines in Motion Laboratory),
     commit 4ed15819ff2f6b858ed6045140cbd95d61bd27bb, src/robot_properties_kuka/robot_properties_kuka/xacro/iiwa.urdf.xacro + iiwa.xacro,
     xacro expanded by hand (origin 0), visual/collision/self_collision_checking/bullet-contact/gazebo elements removed. See SOURCE.md. -->
<!-- Test fixture (tests/robots/mimic7): robot/iiwa14/iiwa14.urdf with one line added, a <mimic> on A7:
     A7 follows A6, q7 = -0.5 q6 + 0.1. Seven moving joints, six coordinates. -->
<robot name="KUKAiiwa14_mimic7">
  <link name="world" />
  <joint name="A0" type="fixed">
    <origin xyz="0 0 0" rpy="0 0 0" />
    <parent link="world" />
    <child link="iiwa_base" />
  </joint>
  <link name="iiwa_base">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0" />
      <mass value="5" />
      <inertia ixx="0.05" ixy="0" ixz="0" iyy="0.06" iyz="0" izz="0.03" />
    </inertial>
  </link>
  <joint name="A1" type="revolute">
    <origin xyz="0.00000 0.00000 0.15750" rpy="0.0 0.0 0.0" />
    <parent link="iiwa_base" />
    <child link="L1" />
    <axis xyz="0 0 1" />
    <limit lower="-2.96706" upper="2.96706" velocity="1.48353" effort="320" />
  </joint>
  <link name="L1">
    <inertial>
      <origin xyz="0.00000 0.00000 0.00000" />
      <mass value="3.94781" />
      <inertia ixx="0.00455" iyy="0.00454" izz="0.00029" ixy="0.00000" ixz="-0.00000" iyz="-0.00001" />
    </inertial>
  </link>
  <joint name="A2" type="revolute">
    <origin xyz="0.00000 0.00000 0.20250" rpy="2.3561944901923457 -1.5707962635746238 2.3561944901923457" />
    <parent link="L1" />
    <child link="L2" />
    <axis xyz="0 0 1" />
    <limit lower="-2.0944" upper="2.0944" velocity="1.48353" effort="320" />
  </joint>
  <link name="L2">
    <inertial>
      <origin xyz="0.0003 0.059 0.042" rpy="0 0 0" />
      <mass value="4.50275" />
      <inertia ixx="0.00032" ixy="0" ixz="0" iyy="0.00010" iyz="0" izz="0.00042" />
    </inertial>
  </link>
  <joint name="A3" type="revolute">
    <origin xyz="0.20450 0.00000 0.00000" rpy="1.5707963267948948 -4.371139000186238E-8 1.5707963705062866" />
    <parent link="L2" />
    <child link="L3" />
    <axis xyz="0 0 1" />
    <limit lower="-2.96706" upper="2.96706" velocity="1.74533" effort="176" />
  </joint>
  <link name="L3">
    <inertial>
      <origin xyz="0 0.03 0.13" rpy="0 0 0" />
      <mass value="2.45520" />
      <inertia ixx="0.00223" ixy="-0.00005" ixz="0.00007" iyy="0.00219" iyz="0.00007" izz="0.00073" />
    </inertial>
  </link>
  <joint name="A4" type="revolute">
    <origin xyz="0.00000 0.00000 0.21550" rpy="1.5707963705062866 -0.0 0.0" />
    <parent link="L3" />
    <child link="L4" />
    <axis xyz="0 0 1" />
    <limit lower="-2.0944" upper="2.0944" velocity="1.309" effort="176" />
  </joint>
  <link name="L4">
    <inertial>
      <origin xyz="0 0.067 0.034" rpy="0 0 0" />
      <mass value="2.61155" />
      <inertia ixx="0.03844" ixy="0.00088" ixz="-0.00112" iyy="0.01144" iyz="-0.00111" izz="0.04958" />
    </inertial>
  </link>
  <joint name="A5" type="revolute">
    <origin xyz="0.00000 0.18450 0.00000" rpy="-1.5707963705062866 0.0 -0.0" />
    <parent link="L4" />
    <child link="L5" />
    <axis xyz="0 0 1" />
    <limit lower="-2.96706" upper="2.96706" velocity="2.26893" effort="110" />
  </joint>
  <link name="L5">
    <inertial>
      <origin xyz="0.0001 0.021 0.076" rpy="0 0 0" />
      <mass value="3.41000" />
      <inertia ixx="0.00277" ixy="-0.00001" ixz="0.00001" iyy="0.00284" iyz="0" izz="0.00012" />
    </inertial>
  </link>
  <joint name="A6" type="revolute">
    <origin xyz="0.00000 -0.06070 0.21550" rpy="2.3561944901923457 -1.5707962635746238 2.3561944901923457" />
    <parent link="L5" />
    <child link="L6" />
    <axis xyz="0 0 1" />
    <limit lower="-2.0944" upper="2.0944" velocity="2.35619" effort="40" />
  </joint>
  <link name="L6">
    <inertial>
      <origin xyz="0 0.0006 0.0004" rpy="0 0 0" />
      <mass value="3.38795" />
      <inertia ixx="0.00050" ixy="-0.00005" ixz="-0.00003" iyy="0.00281" iyz="-0.00004" izz="0.00232" />
    </inertial>
  </link>
  <joint name="A7" type="revolute">
    <origin xyz="0.08100 0.00000 0.06070" rpy="1.5707963267948948 -4.371139000186238E-8 1.5707963705062866" />
    <parent link="L6" />
    <child link="L7" />
    <axis xyz="0 0 1" />
    <limit lower="-3.05433" upper="3.05433" velocity="2.35619" effort="40" />
    <mimic joint="A6" multiplier="-0.5" offset="0.1" />
  </joint>
  <link name="L7">
    <inertial>
      <origin xyz="0 0 0.02" rpy="0 0 0" />
      <mass value="0.35432" />
      <inertia ixx="0.00795" ixy="0.00022" ixz="-0.00029" iyy="0.01083" iyz="-0.00029" izz="0.00294" />
    </inertial>
  </link>
  <joint name="EE" type="fixed">
    <parent link="L7" />
    <child link="contact" />
    <origin rpy="0 0 0" xyz="0 0.0 0.04" />
    <limit effort="1000" lower="-10" upper="10" velocity="1000" />
    <dynamics damping="0.0" friction="0.0" />
  </joint>
  <link name="contact">
    <inertial>
      <origin rpy="0 0 0" xyz="0 0 0.0" />
      <mass value="0.057" />
      <inertia ixx="0.0000354" ixy="0.0" ixz="0.0" iyy="0.0000354" iyz="0.0" izz="0.0000354" />
    </inertial>
  </link>
</robot>
