<?xml version="1.0"?>
<!-- A bowl made by tools/make_models.py (rim radius 0.1 m, height 0.05 m): scale it in the scene. -->
<robot name="bowl">
  <link name="base">
    <inertial>
      <origin xyz="0 0 0.015"/>
      <mass value="0.3"/>
      <inertia ixx="0.0008" ixy="0" ixz="0" iyy="0.0008" iyz="0" izz="0.0015"/>
    </inertial>
    <visual>
      <geometry><mesh filename="bowl.obj" scale="1 1 1"/></geometry>
      <material name="bowl"><color rgba="0.9 0.9 0.9 1"/></material>
    </visual>
    <collision>
      <origin xyz="0 0 0.00300"/>
      <geometry><cylinder radius="0.07500" length="0.00600"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.08450 0.00000 0.02500" rpy="0.00000 0.46365 0.00000"/>
      <geometry><box size="0.00600 0.03421 0.05590"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.08036 0.02611 0.02500" rpy="0.00000 0.46365 0.31416"/>
      <geometry><box size="0.00600 0.03421 0.05590"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.06836 0.04967 0.02500" rpy="0.00000 0.46365 0.62832"/>
      <geometry><box size="0.00600 0.03421 0.05590"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.04967 0.06836 0.02500" rpy="0.00000 0.46365 0.94248"/>
      <geometry><box size="0.00600 0.03421 0.05590"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.02611 0.08036 0.02500" rpy="0.00000 0.46365 1.25664"/>
      <geometry><box size="0.00600 0.03421 0.05590"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.00000 0.08450 0.02500" rpy="0.00000 0.46365 1.57080"/>
      <geometry><box size="0.00600 0.03421 0.05590"/></geometry>
    </collision>
    <collision>
      <origin xyz="-0.02611 0.08036 0.02500" rpy="0.00000 0.46365 1.88496"/>
      <geometry><box size="0.00600 0.03421 0.05590"/></geometry>
    </collision>
    <collision>
      <origin xyz="-0.04967 0.06836 0.02500" rpy="0.00000 0.46365 2.19911"/>
      <geometry><box size="0.00600 0.03421 0.05590"/></geometry>
    </collision>
    <collision>
      <origin xyz="-0.06836 0.04967 0.02500" rpy="0.00000 0.46365 2.51327"/>
      <geometry><box size="0.00600 0.03421 0.05590"/></geometry>
    </collision>
    <collision>
      <origin xyz="-0.08036 0.02611 0.02500" rpy="0.00000 0.46365 2.82743"/>
      <geometry><box size="0.00600 0.03421 0.05590"/></geometry>
    </collision>
    <collision>
      <origin xyz="-0.08450 0.00000 0.02500" rpy="0.00000 0.46365 3.14159"/>
      <geometry><box size="0.00600 0.03421 0.05590"/></geometry>
    </collision>
    <collision>
      <origin xyz="-0.08036 -0.02611 0.02500" rpy="0.00000 0.46365 3.45575"/>
      <geometry><box size="0.00600 0.03421 0.05590"/></geometry>
    </collision>
    <collision>
      <origin xyz="-0.06836 -0.04967 0.02500" rpy="0.00000 0.46365 3.76991"/>
      <geometry><box size="0.00600 0.03421 0.05590"/></geometry>
    </collision>
    <collision>
      <origin xyz="-0.04967 -0.06836 0.02500" rpy="0.00000 0.46365 4.08407"/>
      <geometry><box size="0.00600 0.03421 0.05590"/></geometry>
    </collision>
    <collision>
      <origin xyz="-0.02611 -0.08036 0.02500" rpy="0.00000 0.46365 4.39823"/>
      <geometry><box size="0.00600 0.03421 0.05590"/></geometry>
    </collision>
    <collision>
      <origin xyz="-0.00000 -0.08450 0.02500" rpy="0.00000 0.46365 4.71239"/>
      <geometry><box size="0.00600 0.03421 0.05590"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.02611 -0.08036 0.02500" rpy="0.00000 0.46365 5.02655"/>
      <geometry><box size="0.00600 0.03421 0.05590"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.04967 -0.06836 0.02500" rpy="0.00000 0.46365 5.34071"/>
      <geometry><box size="0.00600 0.03421 0.05590"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.06836 -0.04967 0.02500" rpy="0.00000 0.46365 5.65487"/>
      <geometry><box size="0.00600 0.03421 0.05590"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.08036 -0.02611 0.02500" rpy="0.00000 0.46365 5.96903"/>
      <geometry><box size="0.00600 0.03421 0.05590"/></geometry>
    </collision>
  </link>
</robot>
