<?xml version="1.0"?>
<!--
  HyL: one leg of the HyQ quadruped on a vertical rail (paper-era parameters,
  Sept 2015 hyl-description). The prismatic joint `slider` is the 1-D floating
  base; its coordinate is the height of the trunk frame above the ground.
  Leg link frames follow the HyQ convention: x along the segment (pointing down
  at zero joint angles), z the joint axis (world +y), so the leg swings in the
  world x-z plane and a positive angle rotates about world +y. `foot` is the centre of the foot sphere (radius 0.02185 m) and is
  the contact point.
-->
<robot name="hyl">
  <link name="world"/>

  <joint name="slider" type="prismatic">
    <parent link="world"/>
    <child link="trunk"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="0.0" upper="2.0" effort="0.0" velocity="100.0"/>
  </joint>

  <link name="trunk">
    <inertial>
      <origin xyz="-0.08315 0.06849 -0.00654" rpy="0 0 0"/>
      <mass value="7.982"/>
      <inertia ixx="0.037131" iyy="0.087473" izz="0.112496"
               ixy="0.028543" ixz="-0.00097" iyz="0.003392"/>
    </inertial>
  </link>

  <joint name="hip_assembly_joint" type="fixed">
    <parent link="trunk"/>
    <child link="hip_assembly"/>
    <origin xyz="0 0 -0.0825" rpy="-1.5707963267948966 1.5707963267948966 0"/>
  </joint>

  <link name="hip_assembly">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.001"/>
      <inertia ixx="1e-6" iyy="1e-6" izz="1e-6" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>

  <joint name="hfe" type="revolute">
    <parent link="hip_assembly"/>
    <child link="upperleg"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.872665" upper="1.221730" effort="150.0" velocity="12.0"/>
  </joint>

  <link name="upperleg">
    <inertial>
      <origin xyz="0.14925 -0.02996 -0.00005" rpy="0 0 0"/>
      <mass value="2.06218"/>
      <inertia ixx="0.00464" iyy="0.07216" izz="0.07463"
               ixy="-0.00718" ixz="-0.00001" iyz="-0.00001"/>
    </inertial>
  </link>

  <joint name="kfe" type="revolute">
    <parent link="upperleg"/>
    <child link="lowerleg"/>
    <origin xyz="0.35 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.443461" upper="-0.349066" effort="150.0" velocity="12.0"/>
  </joint>

  <link name="lowerleg">
    <inertial>
      <origin xyz="0.12185 0.00058 -0.00012" rpy="0 0 0"/>
      <mass value="0.80669"/>
      <inertia ixx="0.00042" iyy="0.02202" izz="0.02183"
               ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>

  <joint name="foot_joint" type="fixed">
    <parent link="lowerleg"/>
    <child link="foot"/>
    <origin xyz="0.34 0 0" rpy="0 0 0"/>
  </joint>

  <link name="foot">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.01"/>
      <inertia ixx="1e-6" iyy="1e-6" izz="1e-6" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.02185"/></geometry>
    </collision>
  </link>
</robot>
