<?xml version="1.0"?>
<!-- glass.urdf : drinking tumbler, empty (0.20 kg).
     Root link `glass`: frame at the bottom centre, z up (axis).
     Cylinder r = 0.038 m, h = 0.11 m (solid primitive for visual/collision).
     COM z = 0.045 m; inertia of a thin wall (0.16 kg) + 10 mm base (0.04 kg)
     about the COM. Frames: glass_grasp (axis, z = 0.06), glass_rim (centre
     of the opening, axis, z = 0.11; a pouring spout must be above it), tags
     glass_tag_0 (+x face), glass_tag_1 (-x face), glass_tag_2 (+y face) and
     glass_tag_3 (-y face; four, so that one faces the camera at any heading) at z = 0.055 on the surface,
     AprilTag convention (x right, y down, z INTO the object).
     Pose = `glass` frame in the table frame. -->
<robot name="glass">
  <link name="glass">
    <inertial>
      <origin xyz="0 0 0.045" rpy="0 0 0"/>
      <mass value="0.2"/>
      <inertia ixx="0.000371626666667" ixy="0" ixz="0" iyy="0.000371626666667" iyz="0" izz="0.00025992"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.055" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.038" length="0.11"/>
      </geometry>
      <material name="glass_clear">
        <color rgba="0.85 0.92 0.95 0.4"/>
      </material>
    </visual>
    <collision>
      <origin xyz="0 0 0.055" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.038" length="0.11"/>
      </geometry>
    </collision>
  </link>
  <!-- Grasp point on the axis, same orientation as `glass`. -->
  <joint name="glass_grasp_joint" type="fixed">
    <origin xyz="0 0 0.06" rpy="0 0 0"/>
    <parent link="glass"/>
    <child link="glass_grasp"/>
  </joint>
  <link name="glass_grasp"/>
  <!-- Centre of the opening (rim plane), same orientation as `glass`. -->
  <joint name="glass_rim_joint" type="fixed">
    <origin xyz="0 0 0.11" rpy="0 0 0"/>
    <parent link="glass"/>
    <child link="glass_rim"/>
  </joint>
  <link name="glass_rim"/>
  <!-- glass_tag_0: tag x = +y_glass, tag y = -z_glass (down), tag z = -x_glass (into the surface). -->
  <joint name="glass_tag_0_joint" type="fixed">
    <origin xyz="0.038 0 0.055" rpy="-1.5707963267948966 0 1.5707963267948966"/>
    <parent link="glass"/>
    <child link="glass_tag_0"/>
  </joint>
  <link name="glass_tag_0"/>
  <!-- glass_tag_1: tag x = -y_glass, tag y = -z_glass (down), tag z = +x_glass (into the surface). -->
  <joint name="glass_tag_1_joint" type="fixed">
    <origin xyz="-0.038 0 0.055" rpy="-1.5707963267948966 0 -1.5707963267948966"/>
    <parent link="glass"/>
    <child link="glass_tag_1"/>
  </joint>
  <link name="glass_tag_1"/>
  <!-- glass_tag_2: tag x = -x_glass, tag y = -z_glass (down), tag z = -y_glass (into the surface). -->
  <joint name="glass_tag_2_joint" type="fixed">
    <origin xyz="0 0.038 0.055" rpy="-1.5707963267948966 0 3.141592653589793"/>
    <parent link="glass"/>
    <child link="glass_tag_2"/>
  </joint>
  <link name="glass_tag_2"/>
  <!-- glass_tag_3: tag x = +x_glass, tag y = -z_glass (down), tag z = +y_glass (into the surface). -->
  <joint name="glass_tag_3_joint" type="fixed">
    <origin xyz="0 -0.038 0.055" rpy="-1.5707963267948966 0 0"/>
    <parent link="glass"/>
    <child link="glass_tag_3"/>
  </joint>
  <link name="glass_tag_3"/>
</robot>
