<?xml version="1.0"?>
<!--
  The table and floor of the arm-reach env (envs/arm_reach.py), in world coordinates (load at
  the origin with a fixed base). The arm's base plate sits at (0, 0, 1.00) on a bracket at the
  table's near edge (x = 0.10); the table top, 0.80 m deep and 1.20 m wide, spans
  x in [0.10, 0.90], y in [-0.60, 0.60] with its upper face at z = 1.10 m.
  The top slab and the four legs are the collision geometry the
  env checks the arm against; the bracket and the floor are drawn only. One fixed link: its
  mass is irrelevant (a fixed base never moves), its inertia that of the slab.
-->
<robot name="reach_table">
  <material name="wood"><color rgba="0.62 0.45 0.28 1"/></material>
  <material name="steel"><color rgba="0.45 0.46 0.5 1"/></material>
  <material name="floor"><color rgba="0.78 0.78 0.74 1"/></material>

  <link name="table">
    <inertial>
      <origin xyz="0.5 0 1.08"/>
      <mass value="20"/>
      <inertia ixx="2.403" iyy="1.069" izz="3.467" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <visual>
      <origin xyz="0.5 0 1.08"/>
      <geometry><box size="0.8 1.2 0.04"/></geometry>
      <material name="wood"/>
    </visual>
    <collision>
      <origin xyz="0.5 0 1.08"/>
      <geometry><box size="0.8 1.2 0.04"/></geometry>
    </collision>
    <visual>
      <origin xyz="0.13 0.57 0.53"/>
      <geometry><box size="0.05 0.05 1.06"/></geometry>
      <material name="wood"/>
    </visual>
    <collision>
      <origin xyz="0.13 0.57 0.53"/>
      <geometry><box size="0.05 0.05 1.06"/></geometry>
    </collision>
    <visual>
      <origin xyz="0.13 -0.57 0.53"/>
      <geometry><box size="0.05 0.05 1.06"/></geometry>
      <material name="wood"/>
    </visual>
    <collision>
      <origin xyz="0.13 -0.57 0.53"/>
      <geometry><box size="0.05 0.05 1.06"/></geometry>
    </collision>
    <visual>
      <origin xyz="0.87 0.57 0.53"/>
      <geometry><box size="0.05 0.05 1.06"/></geometry>
      <material name="wood"/>
    </visual>
    <collision>
      <origin xyz="0.87 0.57 0.53"/>
      <geometry><box size="0.05 0.05 1.06"/></geometry>
    </collision>
    <visual>
      <origin xyz="0.87 -0.57 0.53"/>
      <geometry><box size="0.05 0.05 1.06"/></geometry>
      <material name="wood"/>
    </visual>
    <collision>
      <origin xyz="0.87 -0.57 0.53"/>
      <geometry><box size="0.05 0.05 1.06"/></geometry>
    </collision>
    <visual>
      <origin xyz="0.005 0 0.98"/>
      <geometry><box size="0.19 0.18 0.04"/></geometry>
      <material name="steel"/>
    </visual>
    <visual>
      <origin xyz="0.09 0 1.01"/>
      <geometry><box size="0.02 0.18 0.10"/></geometry>
      <material name="steel"/>
    </visual>
    <visual>
      <origin xyz="0.4 0 -0.01"/>
      <geometry><box size="4 4 0.02"/></geometry>
      <material name="floor"/>
    </visual>
  </link>
</robot>
