<?xml version="1.0"?>
<!--
  A planar Raibert-style hopper, after the hopper of the contact-implicit benchmarks
  (CALIPSO, ContactImplicitMPC): a 10 kg body, a telescopic leg whose 1 kg moving part
  is lumped at the foot, a point foot.

  The planar floating base is three joints: `base_x` (prismatic along world x),
  `base_z` (prismatic along world z) and `base_pitch` (revolute about world y). Their
  coordinates are the position of the body's centre of mass in the x-z plane and the
  body's pitch. The actuated leg is `hip` (revolute about y: the leg angle relative to
  the body, 0 = straight down, positive swings the foot backwards (-x)) and `leg`
  (prismatic: the leg length, hip to foot, along the leg's -z axis). `foot` is the contact
  point. Every parameter is listed in the template's README.
-->
<robot name="hopper">
  <link name="world"/>

  <joint name="base_x" type="prismatic">
    <parent link="world"/>
    <child link="base_x_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-5.0" upper="5.0" effort="0.0" velocity="100.0"/>
  </joint>
  <link name="base_x_link"/>

  <joint name="base_z" type="prismatic">
    <parent link="base_x_link"/>
    <child link="base_z_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="0.0" upper="3.0" effort="0.0" velocity="100.0"/>
  </joint>
  <link name="base_z_link"/>

  <joint name="base_pitch" type="revolute">
    <parent link="base_z_link"/>
    <child link="body"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.5707963267948966" upper="1.5707963267948966" effort="0.0" velocity="100.0"/>
  </joint>

  <link name="body">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="10.0"/>
      <inertia ixx="2.5" iyy="2.5" izz="2.5" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>

  <joint name="hip" type="revolute">
    <parent link="body"/>
    <child link="leg_housing"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.8" upper="0.8" effort="60.0" velocity="15.0"/>
  </joint>
  <link name="leg_housing"/>

  <joint name="leg" type="prismatic">
    <parent link="leg_housing"/>
    <child link="foot"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 -1"/>
    <limit lower="0.3" upper="0.7" effort="400.0" velocity="5.0"/>
  </joint>

  <link name="foot">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.25" iyy="0.25" izz="0.25" ixy="0" ixz="0" iyz="0"/>
    </inertial>
  </link>
</robot>
