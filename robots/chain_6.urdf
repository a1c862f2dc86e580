<?xml version='1.0' encoding='ASCII'?>
<robot name="chain_6">
  <link name="base_link">
    <visual name="base_visual">
      <geometry>
        <cylinder radius="0.06" length="0.02"/>
      </geometry>
      <origin xyz="0.0 0.0 -0.01" rpy="0.0 -0.0 0.0"/>
      <material name="ptc_dark">
        <color rgba="0.2 0.2 0.22 1.0"/>
      </material>
    </visual>
  </link>
  <link name="link_1">
    <inertial>
      <origin xyz="0.0 0.0 0.15" rpy="0.0 -0.0 0.0"/>
      <mass value="2.0"/>
      <inertia ixx="0.0158" ixy="0.0" ixz="0.0" iyy="0.0158" iyz="0.0" izz="0.0016"/>
    </inertial>
    <visual name="link_1_visual">
      <geometry>
        <cylinder radius="0.04" length="0.3"/>
      </geometry>
      <origin xyz="0.0 0.0 0.15" rpy="0.0 -0.0 0.0"/>
      <material name="ptc_orange">
        <color rgba="0.93 0.53 0.13 1.0"/>
      </material>
    </visual>
  </link>
  <link name="link_2">
    <inertial>
      <origin xyz="0.0 0.0 0.15" rpy="0.0 -0.0 0.0"/>
      <mass value="1.7"/>
      <inertia ixx="0.01332800069" ixy="0.0" ixz="0.0" iyy="0.01332800069" iyz="0.0" izz="0.00115600139"/>
    </inertial>
    <visual name="link_2_visual">
      <geometry>
        <cylinder radius="0.0368782" length="0.3"/>
      </geometry>
      <origin xyz="0.0 0.0 0.15" rpy="0.0 -0.0 0.0"/>
      <material name="ptc_grey">
        <color rgba="0.62 0.64 0.68 1.0"/>
      </material>
    </visual>
  </link>
  <link name="link_3">
    <inertial>
      <origin xyz="0.0 0.0 0.15" rpy="0.0 -0.0 0.0"/>
      <mass value="1.445"/>
      <inertia ixx="0.011255105" ixy="0.0" ixz="0.0" iyy="0.011255105" iyz="0.0" izz="0.00083521"/>
    </inertial>
    <visual name="link_3_visual">
      <geometry>
        <cylinder radius="0.034" length="0.3"/>
      </geometry>
      <origin xyz="0.0 0.0 0.15" rpy="0.0 -0.0 0.0"/>
      <material name="ptc_orange">
        <color rgba="0.93 0.53 0.13 1.0"/>
      </material>
    </visual>
  </link>
  <link name="link_4">
    <inertial>
      <origin xyz="0.0 0.0 0.15" rpy="0.0 -0.0 0.0"/>
      <mass value="1.22825"/>
      <inertia ixx="0.009513595553" ixy="0.0" ixz="0.0" iyy="0.009513595553" iyz="0.0" izz="0.0006034411056"/>
    </inertial>
    <visual name="link_4_visual">
      <geometry>
        <cylinder radius="0.0313465" length="0.3"/>
      </geometry>
      <origin xyz="0.0 0.0 0.15" rpy="0.0 -0.0 0.0"/>
      <material name="ptc_grey">
        <color rgba="0.62 0.64 0.68 1.0"/>
      </material>
    </visual>
  </link>
  <link name="link_5">
    <inertial>
      <origin xyz="0.0 0.0 0.15" rpy="0.0 -0.0 0.0"/>
      <mass value="1.04401"/>
      <inertia ixx="0.008048066898" ixy="0.0" ixz="0.0" iyy="0.008048066898" iyz="0.0" izz="0.0004359837961"/>
    </inertial>
    <visual name="link_5_visual">
      <geometry>
        <cylinder radius="0.0289" length="0.3"/>
      </geometry>
      <origin xyz="0.0 0.0 0.15" rpy="0.0 -0.0 0.0"/>
      <material name="ptc_orange">
        <color rgba="0.93 0.53 0.13 1.0"/>
      </material>
    </visual>
  </link>
  <link name="link_6">
    <inertial>
      <origin xyz="0.0 0.0 0.15" rpy="0.0 -0.0 0.0"/>
      <mass value="0.887411"/>
      <inertia ixx="0.006813082285" ixy="0.0" ixz="0.0" iyy="0.006813082285" iyz="0.0" izz="0.0003149995706"/>
    </inertial>
    <visual name="link_6_visual">
      <geometry>
        <cylinder radius="0.0266445" length="0.3"/>
      </geometry>
      <origin xyz="0.0 0.0 0.15" rpy="0.0 -0.0 0.0"/>
      <material name="ptc_grey">
        <color rgba="0.62 0.64 0.68 1.0"/>
      </material>
    </visual>
  </link>
  <link name="tip"/>
  <joint name="joint_1" type="revolute">
    <parent link="base_link"/>
    <child link="link_1"/>
    <origin xyz="0.0 0.0 0.0" rpy="0.0 -0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit effort="186.0" velocity="3.0" lower="-2.827433388" upper="2.827433388"/>
  </joint>
  <joint name="joint_2" type="revolute">
    <parent link="link_1"/>
    <child link="link_2"/>
    <origin xyz="0.0 0.0 0.3" rpy="0.0 -0.0 0.0"/>
    <axis xyz="0.0 1.0 0.0"/>
    <limit effort="122.0" velocity="3.0" lower="-2.827433388" upper="2.827433388"/>
  </joint>
  <joint name="joint_3" type="revolute">
    <parent link="link_2"/>
    <child link="link_3"/>
    <origin xyz="0.0 0.0 0.3" rpy="0.0 -0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit effort="74.0" velocity="3.0" lower="-2.827433388" upper="2.827433388"/>
  </joint>
  <joint name="joint_4" type="revolute">
    <parent link="link_3"/>
    <child link="link_4"/>
    <origin xyz="0.0 0.0 0.3" rpy="0.0 -0.0 0.0"/>
    <axis xyz="0.0 1.0 0.0"/>
    <limit effort="39.0" velocity="3.0" lower="-2.827433388" upper="2.827433388"/>
  </joint>
  <joint name="joint_5" type="revolute">
    <parent link="link_4"/>
    <child link="link_5"/>
    <origin xyz="0.0 0.0 0.3" rpy="0.0 -0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit effort="17.0" velocity="3.0" lower="-2.827433388" upper="2.827433388"/>
  </joint>
  <joint name="joint_6" type="revolute">
    <parent link="link_5"/>
    <child link="link_6"/>
    <origin xyz="0.0 0.0 0.3" rpy="0.0 -0.0 0.0"/>
    <axis xyz="0.0 1.0 0.0"/>
    <limit effort="4.0" velocity="3.0" lower="-2.827433388" upper="2.827433388"/>
  </joint>
  <joint name="tip_joint" type="fixed">
    <parent link="link_6"/>
    <child link="tip"/>
    <origin xyz="0.0 0.0 0.3" rpy="0.0 -0.0 0.0"/>
  </joint>
</robot>
