<?xml version="1.0"?>
<!-- table.urdf : work table (world frame of the project).
     Root link `table`: frame at the centre of the top surface, x along the
     1.20 m side, y along the 0.80 m side, z up. Top 1.20 x 0.80 x 0.04 m,
     top surface 0.74 m above the floor, four 0.05 x 0.05 x 0.70 m legs whose
     outer faces are inset 0.05 m from the edges (leg centres x = +-0.525,
     y = +-0.325). Mass 25 kg (top 19 kg + 4 x 1.5 kg legs), one inertial,
     COM z = -0.1088 m.
     Frames: table_floor (floor under the table centre, z = -0.74) and the
     AprilTags table_tag_0..3 lying on the top surface (z = 0) 0.08 m in from
     each edge. AprilTag convention: tag x right, tag y down, tag z INTO the
     tag (here: into the table), i.e. rpy = (pi, 0, 0) w.r.t. `table`:
     tag x = +x_table, tag y = -y_table, tag z = -z_table. -->
<robot name="table">
  <link name="table">
    <inertial>
      <origin xyz="0 0 -0.1088" rpy="0 0 0"/>
      <mass value="25"/>
      <inertia ixx="2.52013066667" ixy="0" ixz="0" iyy="4.80679733333" iyz="0" izz="5.58333333333"/>
    </inertial>
    <visual>
      <origin xyz="0 0 -0.02" rpy="0 0 0"/>
      <geometry>
        <box size="1.2 0.8 0.04"/>
      </geometry>
      <material name="table_wood">
        <color rgba="0.76 0.6 0.42 1"/>
      </material>
    </visual>
    <collision>
      <origin xyz="0 0 -0.02" rpy="0 0 0"/>
      <geometry>
        <box size="1.2 0.8 0.04"/>
      </geometry>
    </collision>
    <visual>
      <origin xyz="0.525 0.325 -0.39" rpy="0 0 0"/>
      <geometry>
        <box size="0.05 0.05 0.7"/>
      </geometry>
      <material name="table_leg">
        <color rgba="0.3 0.3 0.3 1"/>
      </material>
    </visual>
    <collision>
      <origin xyz="0.525 0.325 -0.39" rpy="0 0 0"/>
      <geometry>
        <box size="0.05 0.05 0.7"/>
      </geometry>
    </collision>
    <visual>
      <origin xyz="-0.525 0.325 -0.39" rpy="0 0 0"/>
      <geometry>
        <box size="0.05 0.05 0.7"/>
      </geometry>
      <material name="table_leg">
        <color rgba="0.3 0.3 0.3 1"/>
      </material>
    </visual>
    <collision>
      <origin xyz="-0.525 0.325 -0.39" rpy="0 0 0"/>
      <geometry>
        <box size="0.05 0.05 0.7"/>
      </geometry>
    </collision>
    <visual>
      <origin xyz="-0.525 -0.325 -0.39" rpy="0 0 0"/>
      <geometry>
        <box size="0.05 0.05 0.7"/>
      </geometry>
      <material name="table_leg">
        <color rgba="0.3 0.3 0.3 1"/>
      </material>
    </visual>
    <collision>
      <origin xyz="-0.525 -0.325 -0.39" rpy="0 0 0"/>
      <geometry>
        <box size="0.05 0.05 0.7"/>
      </geometry>
    </collision>
    <visual>
      <origin xyz="0.525 -0.325 -0.39" rpy="0 0 0"/>
      <geometry>
        <box size="0.05 0.05 0.7"/>
      </geometry>
      <material name="table_leg">
        <color rgba="0.3 0.3 0.3 1"/>
      </material>
    </visual>
    <collision>
      <origin xyz="0.525 -0.325 -0.39" rpy="0 0 0"/>
      <geometry>
        <box size="0.05 0.05 0.7"/>
      </geometry>
    </collision>
  </link>
  <!-- Floor directly below the table frame. -->
  <joint name="table_floor_joint" type="fixed">
    <origin xyz="0 0 -0.74" rpy="0 0 0"/>
    <parent link="table"/>
    <child link="table_floor"/>
  </joint>
  <link name="table_floor"/>
  <!-- table_tag_0: +x +y corner; tag x = +x_table, tag y = -y_table, tag z = -z_table (into the table). -->
  <joint name="table_tag_0_joint" type="fixed">
    <origin xyz="0.52 0.32 0" rpy="3.141592653589793 0 0"/>
    <parent link="table"/>
    <child link="table_tag_0"/>
  </joint>
  <link name="table_tag_0"/>
  <!-- table_tag_1: -x +y corner; tag x = +x_table, tag y = -y_table, tag z = -z_table (into the table). -->
  <joint name="table_tag_1_joint" type="fixed">
    <origin xyz="-0.52 0.32 0" rpy="3.141592653589793 0 0"/>
    <parent link="table"/>
    <child link="table_tag_1"/>
  </joint>
  <link name="table_tag_1"/>
  <!-- table_tag_2: -x -y corner; tag x = +x_table, tag y = -y_table, tag z = -z_table (into the table). -->
  <joint name="table_tag_2_joint" type="fixed">
    <origin xyz="-0.52 -0.32 0" rpy="3.141592653589793 0 0"/>
    <parent link="table"/>
    <child link="table_tag_2"/>
  </joint>
  <link name="table_tag_2"/>
  <!-- table_tag_3: +x -y corner; tag x = +x_table, tag y = -y_table, tag z = -z_table (into the table). -->
  <joint name="table_tag_3_joint" type="fixed">
    <origin xyz="0.52 -0.32 0" rpy="3.141592653589793 0 0"/>
    <parent link="table"/>
    <child link="table_tag_3"/>
  </joint>
  <link name="table_tag_3"/>
</robot>
