<?xml version="1.0"?>
<!-- bottle.urdf : 0.5 L PET bottle, full (0.52 kg).
     Root link `bottle`: frame at the bottom centre (on the table when
     upright), z along the bottle axis, up. Cylinder r = 0.033 m, h = 0.23 m.
     COM z = 0.10 m; inertia = solid cylinder (m, r, h) about the COM.
     Frames: bottle_grasp (power grasp, axis, z = 0.10), bottle_spout
     (opening, axis, z = 0.23), tags bottle_tag_0 (+x face), bottle_tag_1 (-x face), bottle_tag_2 (+y face) and
     bottle_tag_3 (-y face; four, so that one faces the camera at any heading) at z = 0.12 on the surface, AprilTag convention (x right,
     y down, z INTO the object). Pose = `bottle` frame in the table frame. -->
<robot name="bottle">
  <link name="bottle">
    <inertial>
      <origin xyz="0 0 0.1" rpy="0 0 0"/>
      <mass value="0.52"/>
      <inertia ixx="0.00243390333333" ixy="0" ixz="0" iyy="0.00243390333333" iyz="0" izz="0.00028314"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.115" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.033" length="0.23"/>
      </geometry>
      <material name="pet_clear">
        <color rgba="0.7 0.85 0.95 0.6"/>
      </material>
    </visual>
    <collision>
      <origin xyz="0 0 0.115" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.033" length="0.23"/>
      </geometry>
    </collision>
  </link>
  <!-- Power-grasp point on the axis, same orientation as `bottle`. -->
  <joint name="bottle_grasp_joint" type="fixed">
    <origin xyz="0 0 0.1" rpy="0 0 0"/>
    <parent link="bottle"/>
    <child link="bottle_grasp"/>
  </joint>
  <link name="bottle_grasp"/>
  <!-- Centre of the opening (top of the bottle), same orientation as `bottle`. -->
  <joint name="bottle_spout_joint" type="fixed">
    <origin xyz="0 0 0.23" rpy="0 0 0"/>
    <parent link="bottle"/>
    <child link="bottle_spout"/>
  </joint>
  <link name="bottle_spout"/>
  <!-- bottle_tag_0: tag x = +y_bottle, tag y = -z_bottle (down), tag z = -x_bottle (into the surface). -->
  <joint name="bottle_tag_0_joint" type="fixed">
    <origin xyz="0.033 0 0.12" rpy="-1.5707963267948966 0 1.5707963267948966"/>
    <parent link="bottle"/>
    <child link="bottle_tag_0"/>
  </joint>
  <link name="bottle_tag_0"/>
  <!-- bottle_tag_1: tag x = -y_bottle, tag y = -z_bottle (down), tag z = +x_bottle (into the surface). -->
  <joint name="bottle_tag_1_joint" type="fixed">
    <origin xyz="-0.033 0 0.12" rpy="-1.5707963267948966 0 -1.5707963267948966"/>
    <parent link="bottle"/>
    <child link="bottle_tag_1"/>
  </joint>
  <link name="bottle_tag_1"/>
  <!-- bottle_tag_2: tag x = -x_bottle, tag y = -z_bottle (down), tag z = -y_bottle (into the surface). -->
  <joint name="bottle_tag_2_joint" type="fixed">
    <origin xyz="0 0.033 0.12" rpy="-1.5707963267948966 0 3.141592653589793"/>
    <parent link="bottle"/>
    <child link="bottle_tag_2"/>
  </joint>
  <link name="bottle_tag_2"/>
  <!-- bottle_tag_3: tag x = +x_bottle, tag y = -z_bottle (down), tag z = +y_bottle (into the surface). -->
  <joint name="bottle_tag_3_joint" type="fixed">
    <origin xyz="0 -0.033 0.12" rpy="-1.5707963267948966 0 0"/>
    <parent link="bottle"/>
    <child link="bottle_tag_3"/>
  </joint>
  <link name="bottle_tag_3"/>
</robot>
