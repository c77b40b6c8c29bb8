<?xml version="1.0"?>
<!-- A cabinet with a sliding drawer, made by tools/make_models.py: the front faces -x; the drawer slides out along -x on 'drawer_slide' (0 to 0.18 m); its handle is the link 'handle'. -->
<robot name="cabinet">
  <link name="carcass">
    <inertial>
      <origin xyz="0.0000 0.0000 0.0775"/>
      <mass value="5.0"/>
      <inertia ixx="0.002" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="0.002"/>
    </inertial>
    <visual>
      <origin xyz="0.0000 0.0000 0.0075"/>
      <geometry><box size="0.2500 0.3000 0.0150"/></geometry>
      <material name="c0.62_0.45_0.30_1"><color rgba="0.62 0.45 0.30 1"/></material>
    </visual>
    <collision>
      <origin xyz="0.0000 0.0000 0.0075"/>
      <geometry><box size="0.2500 0.3000 0.0150"/></geometry>
    </collision>
    <visual>
      <origin xyz="0.0000 0.0000 0.1475"/>
      <geometry><box size="0.2500 0.3000 0.0150"/></geometry>
      <material name="c0.62_0.45_0.30_1"><color rgba="0.62 0.45 0.30 1"/></material>
    </visual>
    <collision>
      <origin xyz="0.0000 0.0000 0.1475"/>
      <geometry><box size="0.2500 0.3000 0.0150"/></geometry>
    </collision>
    <visual>
      <origin xyz="0.0000 0.1425 0.0775"/>
      <geometry><box size="0.2500 0.0150 0.1550"/></geometry>
      <material name="c0.62_0.45_0.30_1"><color rgba="0.62 0.45 0.30 1"/></material>
    </visual>
    <collision>
      <origin xyz="0.0000 0.1425 0.0775"/>
      <geometry><box size="0.2500 0.0150 0.1550"/></geometry>
    </collision>
    <visual>
      <origin xyz="0.0000 -0.1425 0.0775"/>
      <geometry><box size="0.2500 0.0150 0.1550"/></geometry>
      <material name="c0.62_0.45_0.30_1"><color rgba="0.62 0.45 0.30 1"/></material>
    </visual>
    <collision>
      <origin xyz="0.0000 -0.1425 0.0775"/>
      <geometry><box size="0.2500 0.0150 0.1550"/></geometry>
    </collision>
    <visual>
      <origin xyz="0.1175 0.0000 0.0775"/>
      <geometry><box size="0.0150 0.3000 0.1550"/></geometry>
      <material name="c0.62_0.45_0.30_1"><color rgba="0.62 0.45 0.30 1"/></material>
    </visual>
    <collision>
      <origin xyz="0.1175 0.0000 0.0775"/>
      <geometry><box size="0.0150 0.3000 0.1550"/></geometry>
    </collision>
  </link>
  <link name="drawer">
    <inertial>
      <origin xyz="-0.0150 0.0000 0.0475"/>
      <mass value="0.5"/>
      <inertia ixx="0.002" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="0.002"/>
    </inertial>
    <visual>
      <origin xyz="-0.0150 0.0000 0.0050"/>
      <geometry><box size="0.2200 0.2600 0.0100"/></geometry>
      <material name="c0.85_0.80_0.70_1"><color rgba="0.85 0.80 0.70 1"/></material>
    </visual>
    <collision>
      <origin xyz="-0.0150 0.0000 0.0050"/>
      <geometry><box size="0.2200 0.2600 0.0100"/></geometry>
    </collision>
    <visual>
      <origin xyz="-0.1200 0.0000 0.0475"/>
      <geometry><box size="0.0100 0.2600 0.0950"/></geometry>
      <material name="c0.85_0.80_0.70_1"><color rgba="0.85 0.80 0.70 1"/></material>
    </visual>
    <collision>
      <origin xyz="-0.1200 0.0000 0.0475"/>
      <geometry><box size="0.0100 0.2600 0.0950"/></geometry>
    </collision>
    <visual>
      <origin xyz="0.0900 0.0000 0.0475"/>
      <geometry><box size="0.0100 0.2600 0.0950"/></geometry>
      <material name="c0.85_0.80_0.70_1"><color rgba="0.85 0.80 0.70 1"/></material>
    </visual>
    <collision>
      <origin xyz="0.0900 0.0000 0.0475"/>
      <geometry><box size="0.0100 0.2600 0.0950"/></geometry>
    </collision>
    <visual>
      <origin xyz="-0.0150 0.1250 0.0475"/>
      <geometry><box size="0.2200 0.0100 0.0950"/></geometry>
      <material name="c0.85_0.80_0.70_1"><color rgba="0.85 0.80 0.70 1"/></material>
    </visual>
    <collision>
      <origin xyz="-0.0150 0.1250 0.0475"/>
      <geometry><box size="0.2200 0.0100 0.0950"/></geometry>
    </collision>
    <visual>
      <origin xyz="-0.0150 -0.1250 0.0475"/>
      <geometry><box size="0.2200 0.0100 0.0950"/></geometry>
      <material name="c0.85_0.80_0.70_1"><color rgba="0.85 0.80 0.70 1"/></material>
    </visual>
    <collision>
      <origin xyz="-0.0150 -0.1250 0.0475"/>
      <geometry><box size="0.2200 0.0100 0.0950"/></geometry>
    </collision>
  </link>
  <link name="handle">
    <inertial>
      <origin xyz="-0.0350 0.0000 0.0000"/>
      <mass value="0.05"/>
      <inertia ixx="0.002" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="0.002"/>
    </inertial>
    <visual>
      <origin xyz="-0.0350 0.0000 0.0000"/>
      <geometry><box size="0.0700 0.0200 0.0300"/></geometry>
      <material name="c0.25_0.25_0.28_1"><color rgba="0.25 0.25 0.28 1"/></material>
    </visual>
    <collision>
      <origin xyz="-0.0350 0.0000 0.0000"/>
      <geometry><box size="0.0700 0.0200 0.0300"/></geometry>
    </collision>
  </link>
  <joint name="drawer_slide" type="prismatic">
    <parent link="carcass"/>
    <child link="drawer"/>
    <origin xyz="0 0 0.0170"/>
    <axis xyz="-1 0 0"/>
    <limit lower="0" upper="0.18" effort="100" velocity="0.5"/>
    <dynamics damping="2.0" friction="0.5"/>
  </joint>
  <joint name="handle_mount" type="fixed">
    <parent link="drawer"/>
    <child link="handle"/>
    <origin xyz="-0.1250 0 0.0570"/>
  </joint>
</robot>
