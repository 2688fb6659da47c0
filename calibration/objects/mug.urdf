<?xml version="1.0"?>
<!-- mug.urdf : ceramic coffee mug, empty (0.35 kg).
     Root link `mug`: frame at the bottom centre, z up (axis), handle on +x.
     Body cylinder r = 0.041 m, h = 0.095 m; handle box 0.04 (x) x 0.012 (y)
     x 0.07 (z) m centred at x = 0.061, z = 0.05. COM (0.005, 0, 0.045);
     inertia about the COM from wall (0.2995 kg) + 8 mm base (0.0218 kg)
     + handle (0.0287 kg).
     Frames: mug_power_grasp (axis, z = 0.05), mug_handle (handle centre,
     pinch grasp closes along y across the 0.012 m handle thickness),
     mug_rim (centre of the opening, z = 0.095), tags mug_tag_0 (-x face,
     opposite the handle) / mug_tag_1 (+y face) at z = 0.05 on the surface,
     AprilTag convention (x right, y down, z INTO the object).
     All frames except the tags have the orientation of `mug`.
     Pose = `mug` frame in the table frame. -->
<robot name="mug">
  <link name="mug">
    <inertial>
      <origin xyz="0.005 0 0.045" rpy="0 0 0"/>
      <mass value="0.35"/>
      <inertia ixx="0.000537549976446" ixy="0" ixz="-8.75e-6" iyy="0.000639030850763" iyz="0" izz="0.000624001592237"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.0475" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.041" length="0.095"/>
      </geometry>
      <material name="mug_white">
        <color rgba="0.95 0.95 0.92 1"/>
      </material>
    </visual>
    <collision>
      <origin xyz="0 0 0.0475" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.041" length="0.095"/>
      </geometry>
    </collision>
    <visual>
      <origin xyz="0.061 0 0.05" rpy="0 0 0"/>
      <geometry>
        <box size="0.04 0.012 0.07"/>
      </geometry>
      <material name="mug_white">
        <color rgba="0.95 0.95 0.92 1"/>
      </material>
    </visual>
    <collision>
      <origin xyz="0.061 0 0.05" rpy="0 0 0"/>
      <geometry>
        <box size="0.04 0.012 0.07"/>
      </geometry>
    </collision>
  </link>
  <!-- Power-grasp point on the axis, same orientation as `mug`. -->
  <joint name="mug_power_grasp_joint" type="fixed">
    <origin xyz="0 0 0.05" rpy="0 0 0"/>
    <parent link="mug"/>
    <child link="mug_power_grasp"/>
  </joint>
  <link name="mug_power_grasp"/>
  <!-- Handle centre, same orientation as `mug`; pinch grasp closes along y (handle thickness). -->
  <joint name="mug_handle_joint" type="fixed">
    <origin xyz="0.061 0 0.05" rpy="0 0 0"/>
    <parent link="mug"/>
    <child link="mug_handle"/>
  </joint>
  <link name="mug_handle"/>
  <!-- Centre of the opening (rim plane), same orientation as `mug`. -->
  <joint name="mug_rim_joint" type="fixed">
    <origin xyz="0 0 0.095" rpy="0 0 0"/>
    <parent link="mug"/>
    <child link="mug_rim"/>
  </joint>
  <link name="mug_rim"/>
  <!-- mug_tag_0: tag x = -y_mug, tag y = -z_mug (down), tag z = +x_mug (into the surface). -->
  <joint name="mug_tag_0_joint" type="fixed">
    <origin xyz="-0.041 0 0.05" rpy="-1.5707963267948966 0 -1.5707963267948966"/>
    <parent link="mug"/>
    <child link="mug_tag_0"/>
  </joint>
  <link name="mug_tag_0"/>
  <!-- mug_tag_1: tag x = -x_mug, tag y = -z_mug (down), tag z = -y_mug (into the surface). -->
  <joint name="mug_tag_1_joint" type="fixed">
    <origin xyz="0 0.041 0.05" rpy="-1.5707963267948966 0 -3.141592653589793"/>
    <parent link="mug"/>
    <child link="mug_tag_1"/>
  </joint>
  <link name="mug_tag_1"/>
</robot>
