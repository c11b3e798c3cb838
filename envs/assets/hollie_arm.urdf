<?xml version="1.0"?>
<!--
  A 6-DoF arm with HoLLiE-like kinematics, written for snn-bench (envs/arm_reach.py).
  Lengths of the public NRP HoLLiE model: the base frame is the mounting plate (placed
  1.00 m above the floor by the env), the shoulder is 0.11 m above it (1.11 m), the upper arm
  is 0.35 m, forearm + wrist + hand to the effector frame 0.565 m (0.15 + 0.25 + 0.065 + 0.10).
  With all joints at 0 the arm points straight up. Joint 2 turns about -y and joint 3 about +y,
  so that q2 in [-pi/2, 0] tilts the upper arm forward (+x, over the table) and q3 in [0, pi]
  bends the forearm further forward and down. Masses are plausible for a light service-robot
  arm; inertias are those of the solid cylinders and boxes drawn (m(3r^2+L^2)/12, m r^2/2,
  m(b^2+c^2)/12). Only the moving links from the upper arm on carry collision geometry.
-->
<robot name="hollie_arm">
  <material name="white"><color rgba="0.92 0.92 0.94 1"/></material>
  <material name="blue"><color rgba="0.15 0.35 0.75 1"/></material>
  <material name="dark"><color rgba="0.2 0.2 0.22 1"/></material>

  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0.045"/>
      <mass value="3.0"/>
      <inertia ixx="0.0057" iyy="0.0057" izz="0.00735" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.045"/>
      <geometry><cylinder radius="0.07" length="0.09"/></geometry>
      <material name="dark"/>
    </visual>
  </link>

  <joint name="shoulder_yaw" type="revolute">
    <parent link="base_link"/>
    <child link="shoulder_link"/>
    <origin xyz="0 0 0.11"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.5707963267948966" upper="1.5707963267948966" effort="150" velocity="2.0"/>
    <dynamics damping="1.0"/>
  </joint>

  <link name="shoulder_link">
    <inertial>
      <mass value="1.5"/>
      <inertia ixx="0.0038" iyy="0.0027" izz="0.0038" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <visual>
      <origin rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.06" length="0.14"/></geometry>
      <material name="blue"/>
    </visual>
  </link>

  <joint name="shoulder_pitch" type="revolute">
    <parent link="shoulder_link"/>
    <child link="upper_arm"/>
    <origin xyz="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-1.5707963267948966" upper="0" effort="150" velocity="2.0"/>
    <dynamics damping="1.0"/>
  </joint>

  <link name="upper_arm">
    <inertial>
      <origin xyz="0 0 0.175"/>
      <mass value="2.5"/>
      <inertia ixx="0.02679" iyy="0.02679" izz="0.00253" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.175"/>
      <geometry><cylinder radius="0.045" length="0.35"/></geometry>
      <material name="white"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.175"/>
      <geometry><cylinder radius="0.045" length="0.35"/></geometry>
    </collision>
  </link>

  <joint name="elbow_pitch" type="revolute">
    <parent link="upper_arm"/>
    <child link="forearm"/>
    <origin xyz="0 0 0.35"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="3.141592653589793" effort="100" velocity="2.0"/>
    <dynamics damping="1.0"/>
  </joint>

  <link name="forearm">
    <inertial>
      <origin xyz="0 0 0.075"/>
      <mass value="1.2"/>
      <inertia ixx="0.00273" iyy="0.00273" izz="0.00096" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <visual>
      <origin rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.05" length="0.11"/></geometry>
      <material name="blue"/>
    </visual>
    <visual>
      <origin xyz="0 0 0.075"/>
      <geometry><cylinder radius="0.04" length="0.15"/></geometry>
      <material name="white"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.075"/>
      <geometry><cylinder radius="0.04" length="0.15"/></geometry>
    </collision>
  </link>

  <joint name="forearm_roll" type="revolute">
    <parent link="forearm"/>
    <child link="forearm_lower"/>
    <origin xyz="0 0 0.15"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="40" velocity="3.0"/>
    <dynamics damping="0.5"/>
  </joint>

  <link name="forearm_lower">
    <inertial>
      <origin xyz="0 0 0.125"/>
      <mass value="1.3"/>
      <inertia ixx="0.00717" iyy="0.00717" izz="0.0008" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.125"/>
      <geometry><cylinder radius="0.035" length="0.25"/></geometry>
      <material name="white"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.125"/>
      <geometry><cylinder radius="0.035" length="0.25"/></geometry>
    </collision>
  </link>

  <joint name="wrist_pitch" type="revolute">
    <parent link="forearm_lower"/>
    <child link="wrist"/>
    <origin xyz="0 0 0.25"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.5707963267948966" upper="1.5707963267948966" effort="20" velocity="3.0"/>
    <dynamics damping="0.5"/>
  </joint>

  <link name="wrist">
    <inertial>
      <origin xyz="0 0 0.0325"/>
      <mass value="0.4"/>
      <inertia ixx="0.00026" iyy="0.00026" izz="0.000245" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <visual>
      <origin rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.04" length="0.08"/></geometry>
      <material name="blue"/>
    </visual>
    <visual>
      <origin xyz="0 0 0.0325"/>
      <geometry><cylinder radius="0.035" length="0.065"/></geometry>
      <material name="white"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.0325"/>
      <geometry><cylinder radius="0.035" length="0.065"/></geometry>
    </collision>
  </link>

  <joint name="wrist_roll" type="revolute">
    <parent link="wrist"/>
    <child link="hand"/>
    <origin xyz="0 0 0.065"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="20" velocity="3.0"/>
    <dynamics damping="0.5"/>
  </joint>

  <link name="hand">
    <inertial>
      <origin xyz="0 0 0.05"/>
      <mass value="0.4"/>
      <inertia ixx="0.000387" iyy="0.000497" izz="0.000217" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.025"/>
      <geometry><box size="0.08 0.04 0.05"/></geometry>
      <material name="dark"/>
    </visual>
    <visual>
      <origin xyz="0.03 0 0.075"/>
      <geometry><box size="0.015 0.03 0.05"/></geometry>
      <material name="dark"/>
    </visual>
    <visual>
      <origin xyz="-0.03 0 0.075"/>
      <geometry><box size="0.015 0.03 0.05"/></geometry>
      <material name="dark"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.05"/>
      <geometry><box size="0.08 0.04 0.10"/></geometry>
    </collision>
  </link>

  <joint name="effector_joint" type="fixed">
    <parent link="hand"/>
    <child link="effector"/>
    <origin xyz="0 0 0.10"/>
  </joint>

  <link name="effector">
    <inertial>
      <mass value="0.001"/>
      <inertia ixx="1e-7" iyy="1e-7" izz="1e-7" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
</robot>
