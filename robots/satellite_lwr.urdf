<?xml version="1.0"?>
<!--
  Servicing satellite carrying a KUKA LWR 4+ (7 revolute joints), after De Stefano et al.,
  "An Energy-Based Approach for the Multi-Rate Control of a Manipulator on an Actuated Base".

  Sources and assumptions (SI units):
  * Base: 150 kg, inertia diag(38, 20, 23) kg m^2 about its centre of mass (paper, Sec. IV).
    The link frame origin is the centre of mass.
  * Arm kinematics: LWR 4+ standard DH of Gaz, Flacco and De Luca (ICRA 2014), a = 0,
    d = [0.3105, 0, 0.4, 0, 0.39, 0, 0.078] m, written as per-joint offsets along z with axes
    +z, -y, +z, +y, +z, -y, +z; at q = 0 the arm is straight along the mount's z axis.
  * Arm masses and principal inertias: the paper's Table I, taken about each link's centre of
    mass in that link's frame (the paper gives no frames; this is an assumption).
  * Link centres of mass (not in the paper, assumed): on the link axis, half way to the next
    joint; link 7 (4.1 kg, which suggests a tool is included) 0.05 m beyond joint 7.
  * Mounting (our choice): the arm base sits on the satellite's +x face, 0.25 m from the
    centre of mass (the base is about 0.45 x 1.28 x 1.18 m for a uniform box with these
    inertias), with the arm's z axis along the satellite's +x axis.
  * End effector `lwr_ee`: an assumed tool centre point 0.1 m beyond joint 7 (the flange).
  * Limits: +-170 deg (joints 1, 3, 5, 7), +-120 deg (2, 4, 6); effort 176, 176, 100, 100,
    100, 38, 38 N m. The dynamics do not enforce limits.
-->
<robot name="satellite_lwr">
  <link name="satellite">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="150.0"/>
      <inertia ixx="38.0" ixy="0" ixz="0" iyy="20.0" iyz="0" izz="23.0"/>
    </inertial>
  </link>
  <joint name="arm_mount" type="fixed">
    <parent link="satellite"/>
    <child link="lwr_base"/>
    <origin xyz="0.25 0 0" rpy="0 1.5707963267948966 0"/>
  </joint>
  <link name="lwr_base"/>
  <joint name="lwr_a1" type="revolute">
    <parent link="lwr_base"/>
    <child link="lwr_link_1"/>
    <origin xyz="0 0 0.1105" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.967060" upper="2.967060" effort="176" velocity="1.9"/>
  </joint>
  <link name="lwr_link_1">
    <inertial>
      <origin xyz="0 0 0.1" rpy="0 0 0"/>
      <mass value="2.71"/>
      <inertia ixx="0.023" ixy="0" ixz="0" iyy="0.023" iyz="0" izz="0.005"/>
    </inertial>
  </link>
  <joint name="lwr_a2" type="revolute">
    <parent link="lwr_link_1"/>
    <child link="lwr_link_2"/>
    <origin xyz="0 0 0.2" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-2.094395" upper="2.094395" effort="176" velocity="1.9"/>
  </joint>
  <link name="lwr_link_2">
    <inertial>
      <origin xyz="0 0 0.1" rpy="0 0 0"/>
      <mass value="2.71"/>
      <inertia ixx="0.024" ixy="0" ixz="0" iyy="0.005" iyz="0" izz="0.024"/>
    </inertial>
  </link>
  <joint name="lwr_a3" type="revolute">
    <parent link="lwr_link_2"/>
    <child link="lwr_link_3"/>
    <origin xyz="0 0 0.2" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.967060" upper="2.967060" effort="100" velocity="1.9"/>
  </joint>
  <link name="lwr_link_3">
    <inertial>
      <origin xyz="0 0 0.1" rpy="0 0 0"/>
      <mass value="2.54"/>
      <inertia ixx="0.013" ixy="0" ixz="0" iyy="0.013" iyz="0" izz="0.005"/>
    </inertial>
  </link>
  <joint name="lwr_a4" type="revolute">
    <parent link="lwr_link_3"/>
    <child link="lwr_link_4"/>
    <origin xyz="0 0 0.2" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.094395" upper="2.094395" effort="100" velocity="1.9"/>
  </joint>
  <link name="lwr_link_4">
    <inertial>
      <origin xyz="0 0 0.1" rpy="0 0 0"/>
      <mass value="2.5"/>
      <inertia ixx="0.023" ixy="0" ixz="0" iyy="0.005" iyz="0" izz="0.002"/>
    </inertial>
  </link>
  <joint name="lwr_a5" type="revolute">
    <parent link="lwr_link_4"/>
    <child link="lwr_link_5"/>
    <origin xyz="0 0 0.2" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.967060" upper="2.967060" effort="100" velocity="1.9"/>
  </joint>
  <link name="lwr_link_5">
    <inertial>
      <origin xyz="0 0 0.095" rpy="0 0 0"/>
      <mass value="1.3"/>
      <inertia ixx="0.023" ixy="0" ixz="0" iyy="0.022" iyz="0" izz="0.003"/>
    </inertial>
  </link>
  <joint name="lwr_a6" type="revolute">
    <parent link="lwr_link_5"/>
    <child link="lwr_link_6"/>
    <origin xyz="0 0 0.19" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-2.094395" upper="2.094395" effort="38" velocity="1.9"/>
  </joint>
  <link name="lwr_link_6">
    <inertial>
      <origin xyz="0 0 0.039" rpy="0 0 0"/>
      <mass value="1.57"/>
      <inertia ixx="0.003" ixy="0" ixz="0" iyy="0.003" iyz="0" izz="0.003"/>
    </inertial>
  </link>
  <joint name="lwr_a7" type="revolute">
    <parent link="lwr_link_6"/>
    <child link="lwr_link_7"/>
    <origin xyz="0 0 0.078" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.967060" upper="2.967060" effort="38" velocity="1.9"/>
  </joint>
  <link name="lwr_link_7">
    <inertial>
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <mass value="4.1"/>
      <inertia ixx="0.024" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="0.024"/>
    </inertial>
  </link>
  <joint name="lwr_tool" type="fixed">
    <parent link="lwr_link_7"/>
    <child link="lwr_ee"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/>
  </joint>
  <link name="lwr_ee"/>
</robot>
