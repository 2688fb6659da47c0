<?xml version="1.0"?>
<!-- =====================================================================
     bimanual_iiwa14.urdf : two KUKA LBR iiwa 14 R820 arms on a fixed torso,
     each with a parallel two-finger gripper (Robotiq 2F-85-like).

     Sources:
       * Joint origins (xyz/rpy) and link inertials (COM, mass, inertia) are
         copied from Drake's iiwa14 URDF,
         RobotLocomotion/drake manipulation/models/iiwa_description/urdf/
         iiwa14_no_collision.urdf (BSD-3-Clause, see Drake's LICENSE.TXT).
       * Joint limits are the KUKA LBR iiwa 14 R820 specification values:
         position +-170/120/170/120/170/120/175 deg, velocity
         85/85/100/75/130/135/135 deg/s, max torque 320/320/176/176/110/40/40 Nm
         (identical to the values in Drake's file).
       * Meshes are replaced by primitive cylinders/boxes (visual = collision).
       * Gripper: generic parallel gripper with Robotiq 2F-85-like numbers
         (85 mm stroke, 0.925 kg total = 0.9 kg body + 2 x 0.0125 kg fingers,
         235 N grip force, 0.15 m/s finger speed).

     Layout (SI units: m, kg, rad):
       torso              root; frame on the floor at the robot base centre,
                          x forward (toward the table), y left, z up.
                          Box 0.3 x 0.6 x 0.75 m, 40 kg.
       left_arm_mount     torso -> left_iiwa_link_0  at (0, +0.35, 0.75), upright
       right_arm_mount    torso -> right_iiwa_link_0 at (0, -0.35, 0.75), upright
       <side>_iiwa_joint_1..7   revolute about local +z (Drake kinematics);
                          at q = 0 the arm stands straight up and the flange is
                          1.306 m above the arm base (z = 2.056 m in torso).
       <side>_iiwa_link_ee      flange frame, 0.045 m along link 7 +z,
                          same orientation as iiwa_link_7 (z out of the flange).
       <side>_gripper_base      gripper body, fixed to the flange (identity).
       <side>_gripper_finger_{left,right}_joint  prismatic, axis +y / -y of
                          the gripper base, 0 (closed, fingers touching at y = 0)
                          .. 0.0425 m each (0.085 m total opening).
       <side>_tcp         tool centre point, 0.13 m along flange +z (pad centre), same
                          orientation as the flange: z = approach direction,
                          y = finger closing direction.
     DoF: 2 x (7 arm + 2 finger) = 18.
     ===================================================================== -->
<robot name="bimanual_iiwa14">
  <!-- Fixed torso (root link). Frame on the floor at the base centre, x toward the table, z up. -->
  <link name="torso">
    <inertial>
      <origin xyz="0 0 0.375" rpy="0 0 0"/>
      <mass value="40"/>
      <inertia ixx="3.075" ixy="0" ixz="0" iyy="2.175" iyz="0" izz="1.5"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.375" rpy="0 0 0"/>
      <geometry>
        <box size="0.3 0.6 0.75"/>
      </geometry>
      <material name="torso_blue">
        <color rgba="0.25 0.3 0.4 1"/>
      </material>
    </visual>
    <collision>
      <origin xyz="0 0 0.375" rpy="0 0 0"/>
      <geometry>
        <box size="0.3 0.6 0.75"/>
      </geometry>
    </collision>
  </link>

  <!-- ==================== LEFT ARM (KUKA LBR iiwa 14 R820) ==================== -->
  <joint name="left_arm_mount" type="fixed">
    <origin xyz="0 0.35 0.75" rpy="0 0 0"/>
    <parent link="torso"/>
    <child link="left_iiwa_link_0"/>
  </joint>
  <link name="left_iiwa_link_0">
    <inertial>
      <origin xyz="-0.1 0 0.07" rpy="0 0 0"/>
      <mass value="5"/>
      <inertia ixx="0.05" ixy="0" ixz="0" iyy="0.06" iyz="0" izz="0.03"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.07875" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.1" length="0.1575"/>
      </geometry>
      <material name="iiwa_grey">
        <color rgba="0.4 0.4 0.4 1"/>
      </material>
    </visual>
    <collision>
      <origin xyz="0 0 0.07875" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.1" length="0.1575"/>
      </geometry>
    </collision>
  </link>
  <joint name="left_iiwa_joint_1" type="revolute">
    <origin xyz="0 0 0.1575" rpy="0 0 0"/>
    <parent link="left_iiwa_link_0"/>
    <child link="left_iiwa_link_1"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.96705972839" upper="2.96705972839" effort="320" velocity="1.4835298642"/>
    <dynamics damping="0.5" friction="0"/>
  </joint>
  <link name="left_iiwa_link_1">
    <inertial>
      <origin xyz="0 -0.03 0.12" rpy="0 0 0"/>
      <mass value="5.76"/>
      <inertia ixx="0.033" ixy="0" ixz="0" iyy="0.0333" iyz="0" izz="0.0123"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.10125" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.075" length="0.2025"/>
      </geometry>
      <material name="iiwa_grey">
        <color rgba="0.4 0.4 0.4 1"/>
      </material>
    </visual>
    <collision>
      <origin xyz="0 0 0.10125" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.075" length="0.2025"/>
      </geometry>
    </collision>
  </link>
  <joint name="left_iiwa_joint_2" type="revolute">
    <origin xyz="0 0 0.2025" rpy="1.5707963267948966 0 3.141592653589793"/>
    <parent link="left_iiwa_link_1"/>
    <child link="left_iiwa_link_2"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.09439510239" upper="2.09439510239" effort="320" velocity="1.4835298642"/>
    <dynamics damping="0.5" friction="0"/>
  </joint>
  <link name="left_iiwa_link_2">
    <inertial>
      <origin xyz="0.0003 0.059 0.042" rpy="0 0 0"/>
      <mass value="6.35"/>
      <inertia ixx="0.0305" ixy="0" ixz="0" iyy="0.0304" iyz="0" izz="0.011"/>
    </inertial>
    <visual>
      <origin xyz="0 0.10225 0" rpy="1.5707963267948966 0 0"/>
      <geometry>
        <cylinder radius="0.075" length="0.2045"/>
      </geometry>
      <material name="iiwa_orange">
        <color rgba="1 0.4235 0.0392 1"/>
      </material>
    </visual>
    <collision>
      <origin xyz="0 0.10225 0" rpy="1.5707963267948966 0 0"/>
      <geometry>
        <cylinder radius="0.075" length="0.2045"/>
      </geometry>
    </collision>
  </link>
  <joint name="left_iiwa_joint_3" type="revolute">
    <origin xyz="0 0.2045 0" rpy="1.5707963267948966 0 3.141592653589793"/>
    <parent link="left_iiwa_link_2"/>
    <child link="left_iiwa_link_3"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.96705972839" upper="2.96705972839" effort="176" velocity="1.74532925199"/>
    <dynamics damping="0.5" friction="0"/>
  </joint>
  <link name="left_iiwa_link_3">
    <inertial>
      <origin xyz="0 0.03 0.13" rpy="0 0 0"/>
      <mass value="3.5"/>
      <inertia ixx="0.025" ixy="0" ixz="0" iyy="0.0238" iyz="0" izz="0.0076"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.10775" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.07" length="0.2155"/>
      </geometry>
      <material name="iiwa_grey">
        <color rgba="0.4 0.4 0.4 1"/>
      </material>
    </visual>
    <collision>
      <origin xyz="0 0 0.10775" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.07" length="0.2155"/>
      </geometry>
    </collision>
  </link>
  <joint name="left_iiwa_joint_4" type="revolute">
    <origin xyz="0 0 0.2155" rpy="1.5707963267948966 0 0"/>
    <parent link="left_iiwa_link_3"/>
    <child link="left_iiwa_link_4"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.09439510239" upper="2.09439510239" effort="176" velocity="1.308996939"/>
    <dynamics damping="0.5" friction="0"/>
  </joint>
  <link name="left_iiwa_link_4">
    <inertial>
      <origin xyz="0 0.067 0.034" rpy="0 0 0"/>
      <mass value="3.5"/>
      <inertia ixx="0.017" ixy="0" ixz="0" iyy="0.0164" iyz="0" izz="0.006"/>
    </inertial>
    <visual>
      <origin xyz="0 0.09225 0" rpy="1.5707963267948966 0 0"/>
      <geometry>
        <cylinder radius="0.07" length="0.1845"/>
      </geometry>
      <material name="iiwa_orange">
        <color rgba="1 0.4235 0.0392 1"/>
      </material>
    </visual>
    <collision>
      <origin xyz="0 0.09225 0" rpy="1.5707963267948966 0 0"/>
      <geometry>
        <cylinder radius="0.07" length="0.1845"/>
      </geometry>
    </collision>
  </link>
  <joint name="left_iiwa_joint_5" type="revolute">
    <origin xyz="0 0.1845 0" rpy="-1.5707963267948966 3.141592653589793 0"/>
    <parent link="left_iiwa_link_4"/>
    <child link="left_iiwa_link_5"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.96705972839" upper="2.96705972839" effort="110" velocity="2.26892802759"/>
    <dynamics damping="0.5" friction="0"/>
  </joint>
  <link name="left_iiwa_link_5">
    <inertial>
      <origin xyz="0.0001 0.021 0.076" rpy="0 0 0"/>
      <mass value="3.5"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.0087" iyz="0" izz="0.00449"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.10775" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.065" length="0.2155"/>
      </geometry>
      <material name="iiwa_grey">
        <color rgba="0.4 0.4 0.4 1"/>
      </material>
    </visual>
    <collision>
      <origin xyz="0 0 0.10775" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.065" length="0.2155"/>
      </geometry>
    </collision>
  </link>
  <joint name="left_iiwa_joint_6" type="revolute">
    <origin xyz="0 0 0.2155" rpy="1.5707963267948966 0 0"/>
    <parent link="left_iiwa_link_5"/>
    <child link="left_iiwa_link_6"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.09439510239" upper="2.09439510239" effort="40" velocity="2.35619449019"/>
    <dynamics damping="0.5" friction="0"/>
  </joint>
  <link name="left_iiwa_link_6">
    <inertial>
      <origin xyz="0 0.0006 0.0004" rpy="0 0 0"/>
      <mass value="1.8"/>
      <inertia ixx="0.0049" ixy="0" ixz="0" iyy="0.0047" iyz="0" izz="0.0036"/>
    </inertial>
    <visual>
      <origin xyz="0 0.0405 0" rpy="1.5707963267948966 0 0"/>
      <geometry>
        <cylinder radius="0.065" length="0.081"/>
      </geometry>
      <material name="iiwa_orange">
        <color rgba="1 0.4235 0.0392 1"/>
      </material>
    </visual>
    <collision>
      <origin xyz="0 0.0405 0" rpy="1.5707963267948966 0 0"/>
      <geometry>
        <cylinder radius="0.065" length="0.081"/>
      </geometry>
    </collision>
  </link>
  <joint name="left_iiwa_joint_7" type="revolute">
    <origin xyz="0 0.081 0" rpy="-1.5707963267948966 3.141592653589793 0"/>
    <parent link="left_iiwa_link_6"/>
    <child link="left_iiwa_link_7"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.05432619099" upper="3.05432619099" effort="40" velocity="2.35619449019"/>
    <dynamics damping="0.5" friction="0"/>
  </joint>
  <link name="left_iiwa_link_7">
    <inertial>
      <origin xyz="0 0 0.02" rpy="0 0 0"/>
      <mass value="1.2"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.0225" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.045" length="0.045"/>
      </geometry>
      <material name="iiwa_grey">
        <color rgba="0.4 0.4 0.4 1"/>
      </material>
    </visual>
    <collision>
      <origin xyz="0 0 0.0225" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.045" length="0.045"/>
      </geometry>
    </collision>
  </link>
  <!-- Flange (media flange mounting face), massless frame; z points out of the flange. -->
  <joint name="left_iiwa_joint_ee" type="fixed">
    <origin xyz="0 0 0.045" rpy="0 0 0"/>
    <parent link="left_iiwa_link_7"/>
    <child link="left_iiwa_link_ee"/>
  </joint>
  <link name="left_iiwa_link_ee"/>
  <!-- left gripper: parallel two-finger gripper (Robotiq 2F-85-like), body 0.9 kg. -->
  <joint name="left_gripper_mount" type="fixed">
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <parent link="left_iiwa_link_ee"/>
    <child link="left_gripper_base"/>
  </joint>
  <link name="left_gripper_base">
    <inertial>
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <mass value="0.9"/>
      <inertia ixx="0.0024375" ixy="0" ixz="0" iyy="0.00123" iyz="0" izz="0.0021675"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <geometry>
        <box size="0.08 0.15 0.1"/>
      </geometry>
      <material name="gripper_dark">
        <color rgba="0.15 0.15 0.15 1"/>
      </material>
    </visual>
    <collision>
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <geometry>
        <box size="0.08 0.15 0.1"/>
      </geometry>
    </collision>
  </link>
  <!-- Fingers: frame origin on the finger's inner (contact) face at z = 0.13 from the flange;
       q = opening of that finger from the centre line, 0 = fingers touching at y = 0. -->
  <joint name="left_gripper_finger_left_joint" type="prismatic">
    <origin xyz="0 0 0.13" rpy="0 0 0"/>
    <parent link="left_gripper_base"/>
    <child link="left_gripper_finger_left"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="0.0425" effort="235" velocity="0.15"/>
  </joint>
  <link name="left_gripper_finger_left">
    <inertial>
      <origin xyz="0 0.01 0" rpy="0 0 0"/>
      <mass value="0.0125"/>
      <inertia ixx="2.526042e-6" ixy="0" ixz="0" iyy="2.526042e-6" iyz="0" izz="8.333333e-7"/>
    </inertial>
    <visual>
      <origin xyz="0 0.01 0" rpy="0 0 0"/>
      <geometry>
        <box size="0.02 0.02 0.045"/>
      </geometry>
      <material name="finger_grey">
        <color rgba="0.6 0.6 0.6 1"/>
      </material>
    </visual>
    <collision>
      <origin xyz="0 0.01 0" rpy="0 0 0"/>
      <geometry>
        <box size="0.02 0.02 0.045"/>
      </geometry>
    </collision>
  </link>
  <joint name="left_gripper_finger_right_joint" type="prismatic">
    <origin xyz="0 0 0.13" rpy="0 0 0"/>
    <parent link="left_gripper_base"/>
    <child link="left_gripper_finger_right"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="0.0425" effort="235" velocity="0.15"/>
  </joint>
  <link name="left_gripper_finger_right">
    <inertial>
      <origin xyz="0 -0.01 0" rpy="0 0 0"/>
      <mass value="0.0125"/>
      <inertia ixx="2.526042e-6" ixy="0" ixz="0" iyy="2.526042e-6" iyz="0" izz="8.333333e-7"/>
    </inertial>
    <visual>
      <origin xyz="0 -0.01 0" rpy="0 0 0"/>
      <geometry>
        <box size="0.02 0.02 0.045"/>
      </geometry>
      <material name="finger_grey">
        <color rgba="0.6 0.6 0.6 1"/>
      </material>
    </visual>
    <collision>
      <origin xyz="0 -0.01 0" rpy="0 0 0"/>
      <geometry>
        <box size="0.02 0.02 0.045"/>
      </geometry>
    </collision>
  </link>
  <!-- Tool centre point: 0.13 m along the flange z (centre of the finger pads), same orientation as the flange
       (z = approach direction, y = closing direction). -->
  <joint name="left_tcp_joint" type="fixed">
    <origin xyz="0 0 0.13" rpy="0 0 0"/>
    <parent link="left_iiwa_link_ee"/>
    <child link="left_tcp"/>
  </joint>
  <link name="left_tcp"/>

  <!-- ==================== RIGHT ARM (KUKA LBR iiwa 14 R820) ==================== -->
  <joint name="right_arm_mount" type="fixed">
    <origin xyz="0 -0.35 0.75" rpy="0 0 0"/>
    <parent link="torso"/>
    <child link="right_iiwa_link_0"/>
  </joint>
  <link name="right_iiwa_link_0">
    <inertial>
      <origin xyz="-0.1 0 0.07" rpy="0 0 0"/>
      <mass value="5"/>
      <inertia ixx="0.05" ixy="0" ixz="0" iyy="0.06" iyz="0" izz="0.03"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.07875" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.1" length="0.1575"/>
      </geometry>
      <material name="iiwa_grey">
        <color rgba="0.4 0.4 0.4 1"/>
      </material>
    </visual>
    <collision>
      <origin xyz="0 0 0.07875" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.1" length="0.1575"/>
      </geometry>
    </collision>
  </link>
  <joint name="right_iiwa_joint_1" type="revolute">
    <origin xyz="0 0 0.1575" rpy="0 0 0"/>
    <parent link="right_iiwa_link_0"/>
    <child link="right_iiwa_link_1"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.96705972839" upper="2.96705972839" effort="320" velocity="1.4835298642"/>
    <dynamics damping="0.5" friction="0"/>
  </joint>
  <link name="right_iiwa_link_1">
    <inertial>
      <origin xyz="0 -0.03 0.12" rpy="0 0 0"/>
      <mass value="5.76"/>
      <inertia ixx="0.033" ixy="0" ixz="0" iyy="0.0333" iyz="0" izz="0.0123"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.10125" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.075" length="0.2025"/>
      </geometry>
      <material name="iiwa_grey">
        <color rgba="0.4 0.4 0.4 1"/>
      </material>
    </visual>
    <collision>
      <origin xyz="0 0 0.10125" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.075" length="0.2025"/>
      </geometry>
    </collision>
  </link>
  <joint name="right_iiwa_joint_2" type="revolute">
    <origin xyz="0 0 0.2025" rpy="1.5707963267948966 0 3.141592653589793"/>
    <parent link="right_iiwa_link_1"/>
    <child link="right_iiwa_link_2"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.09439510239" upper="2.09439510239" effort="320" velocity="1.4835298642"/>
    <dynamics damping="0.5" friction="0"/>
  </joint>
  <link name="right_iiwa_link_2">
    <inertial>
      <origin xyz="0.0003 0.059 0.042" rpy="0 0 0"/>
      <mass value="6.35"/>
      <inertia ixx="0.0305" ixy="0" ixz="0" iyy="0.0304" iyz="0" izz="0.011"/>
    </inertial>
    <visual>
      <origin xyz="0 0.10225 0" rpy="1.5707963267948966 0 0"/>
      <geometry>
        <cylinder radius="0.075" length="0.2045"/>
      </geometry>
      <material name="iiwa_orange">
        <color rgba="1 0.4235 0.0392 1"/>
      </material>
    </visual>
    <collision>
      <origin xyz="0 0.10225 0" rpy="1.5707963267948966 0 0"/>
      <geometry>
        <cylinder radius="0.075" length="0.2045"/>
      </geometry>
    </collision>
  </link>
  <joint name="right_iiwa_joint_3" type="revolute">
    <origin xyz="0 0.2045 0" rpy="1.5707963267948966 0 3.141592653589793"/>
    <parent link="right_iiwa_link_2"/>
    <child link="right_iiwa_link_3"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.96705972839" upper="2.96705972839" effort="176" velocity="1.74532925199"/>
    <dynamics damping="0.5" friction="0"/>
  </joint>
  <link name="right_iiwa_link_3">
    <inertial>
      <origin xyz="0 0.03 0.13" rpy="0 0 0"/>
      <mass value="3.5"/>
      <inertia ixx="0.025" ixy="0" ixz="0" iyy="0.0238" iyz="0" izz="0.0076"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.10775" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.07" length="0.2155"/>
      </geometry>
      <material name="iiwa_grey">
        <color rgba="0.4 0.4 0.4 1"/>
      </material>
    </visual>
    <collision>
      <origin xyz="0 0 0.10775" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.07" length="0.2155"/>
      </geometry>
    </collision>
  </link>
  <joint name="right_iiwa_joint_4" type="revolute">
    <origin xyz="0 0 0.2155" rpy="1.5707963267948966 0 0"/>
    <parent link="right_iiwa_link_3"/>
    <child link="right_iiwa_link_4"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.09439510239" upper="2.09439510239" effort="176" velocity="1.308996939"/>
    <dynamics damping="0.5" friction="0"/>
  </joint>
  <link name="right_iiwa_link_4">
    <inertial>
      <origin xyz="0 0.067 0.034" rpy="0 0 0"/>
      <mass value="3.5"/>
      <inertia ixx="0.017" ixy="0" ixz="0" iyy="0.0164" iyz="0" izz="0.006"/>
    </inertial>
    <visual>
      <origin xyz="0 0.09225 0" rpy="1.5707963267948966 0 0"/>
      <geometry>
        <cylinder radius="0.07" length="0.1845"/>
      </geometry>
      <material name="iiwa_orange">
        <color rgba="1 0.4235 0.0392 1"/>
      </material>
    </visual>
    <collision>
      <origin xyz="0 0.09225 0" rpy="1.5707963267948966 0 0"/>
      <geometry>
        <cylinder radius="0.07" length="0.1845"/>
      </geometry>
    </collision>
  </link>
  <joint name="right_iiwa_joint_5" type="revolute">
    <origin xyz="0 0.1845 0" rpy="-1.5707963267948966 3.141592653589793 0"/>
    <parent link="right_iiwa_link_4"/>
    <child link="right_iiwa_link_5"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.96705972839" upper="2.96705972839" effort="110" velocity="2.26892802759"/>
    <dynamics damping="0.5" friction="0"/>
  </joint>
  <link name="right_iiwa_link_5">
    <inertial>
      <origin xyz="0.0001 0.021 0.076" rpy="0 0 0"/>
      <mass value="3.5"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.0087" iyz="0" izz="0.00449"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.10775" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.065" length="0.2155"/>
      </geometry>
      <material name="iiwa_grey">
        <color rgba="0.4 0.4 0.4 1"/>
      </material>
    </visual>
    <collision>
      <origin xyz="0 0 0.10775" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.065" length="0.2155"/>
      </geometry>
    </collision>
  </link>
  <joint name="right_iiwa_joint_6" type="revolute">
    <origin xyz="0 0 0.2155" rpy="1.5707963267948966 0 0"/>
    <parent link="right_iiwa_link_5"/>
    <child link="right_iiwa_link_6"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.09439510239" upper="2.09439510239" effort="40" velocity="2.35619449019"/>
    <dynamics damping="0.5" friction="0"/>
  </joint>
  <link name="right_iiwa_link_6">
    <inertial>
      <origin xyz="0 0.0006 0.0004" rpy="0 0 0"/>
      <mass value="1.8"/>
      <inertia ixx="0.0049" ixy="0" ixz="0" iyy="0.0047" iyz="0" izz="0.0036"/>
    </inertial>
    <visual>
      <origin xyz="0 0.0405 0" rpy="1.5707963267948966 0 0"/>
      <geometry>
        <cylinder radius="0.065" length="0.081"/>
      </geometry>
      <material name="iiwa_orange">
        <color rgba="1 0.4235 0.0392 1"/>
      </material>
    </visual>
    <collision>
      <origin xyz="0 0.0405 0" rpy="1.5707963267948966 0 0"/>
      <geometry>
        <cylinder radius="0.065" length="0.081"/>
      </geometry>
    </collision>
  </link>
  <joint name="right_iiwa_joint_7" type="revolute">
    <origin xyz="0 0.081 0" rpy="-1.5707963267948966 3.141592653589793 0"/>
    <parent link="right_iiwa_link_6"/>
    <child link="right_iiwa_link_7"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.05432619099" upper="3.05432619099" effort="40" velocity="2.35619449019"/>
    <dynamics damping="0.5" friction="0"/>
  </joint>
  <link name="right_iiwa_link_7">
    <inertial>
      <origin xyz="0 0 0.02" rpy="0 0 0"/>
      <mass value="1.2"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.0225" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.045" length="0.045"/>
      </geometry>
      <material name="iiwa_grey">
        <color rgba="0.4 0.4 0.4 1"/>
      </material>
    </visual>
    <collision>
      <origin xyz="0 0 0.0225" rpy="0 0 0"/>
      <geometry>
        <cylinder radius="0.045" length="0.045"/>
      </geometry>
    </collision>
  </link>
  <!-- Flange (media flange mounting face), massless frame; z points out of the flange. -->
  <joint name="right_iiwa_joint_ee" type="fixed">
    <origin xyz="0 0 0.045" rpy="0 0 0"/>
    <parent link="right_iiwa_link_7"/>
    <child link="right_iiwa_link_ee"/>
  </joint>
  <link name="right_iiwa_link_ee"/>
  <!-- right gripper: parallel two-finger gripper (Robotiq 2F-85-like), body 0.9 kg. -->
  <joint name="right_gripper_mount" type="fixed">
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <parent link="right_iiwa_link_ee"/>
    <child link="right_gripper_base"/>
  </joint>
  <link name="right_gripper_base">
    <inertial>
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <mass value="0.9"/>
      <inertia ixx="0.0024375" ixy="0" ixz="0" iyy="0.00123" iyz="0" izz="0.0021675"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <geometry>
        <box size="0.08 0.15 0.1"/>
      </geometry>
      <material name="gripper_dark">
        <color rgba="0.15 0.15 0.15 1"/>
      </material>
    </visual>
    <collision>
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <geometry>
        <box size="0.08 0.15 0.1"/>
      </geometry>
    </collision>
  </link>
  <!-- Fingers: frame origin on the finger's inner (contact) face at z = 0.13 from the flange;
       q = opening of that finger from the centre line, 0 = fingers touching at y = 0. -->
  <joint name="right_gripper_finger_left_joint" type="prismatic">
    <origin xyz="0 0 0.13" rpy="0 0 0"/>
    <parent link="right_gripper_base"/>
    <child link="right_gripper_finger_left"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="0.0425" effort="235" velocity="0.15"/>
  </joint>
  <link name="right_gripper_finger_left">
    <inertial>
      <origin xyz="0 0.01 0" rpy="0 0 0"/>
      <mass value="0.0125"/>
      <inertia ixx="2.526042e-6" ixy="0" ixz="0" iyy="2.526042e-6" iyz="0" izz="8.333333e-7"/>
    </inertial>
    <visual>
      <origin xyz="0 0.01 0" rpy="0 0 0"/>
      <geometry>
        <box size="0.02 0.02 0.045"/>
      </geometry>
      <material name="finger_grey">
        <color rgba="0.6 0.6 0.6 1"/>
      </material>
    </visual>
    <collision>
      <origin xyz="0 0.01 0" rpy="0 0 0"/>
      <geometry>
        <box size="0.02 0.02 0.045"/>
      </geometry>
    </collision>
  </link>
  <joint name="right_gripper_finger_right_joint" type="prismatic">
    <origin xyz="0 0 0.13" rpy="0 0 0"/>
    <parent link="right_gripper_base"/>
    <child link="right_gripper_finger_right"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="0.0425" effort="235" velocity="0.15"/>
  </joint>
  <link name="right_gripper_finger_right">
    <inertial>
      <origin xyz="0 -0.01 0" rpy="0 0 0"/>
      <mass value="0.0125"/>
      <inertia ixx="2.526042e-6" ixy="0" ixz="0" iyy="2.526042e-6" iyz="0" izz="8.333333e-7"/>
    </inertial>
    <visual>
      <origin xyz="0 -0.01 0" rpy="0 0 0"/>
      <geometry>
        <box size="0.02 0.02 0.045"/>
      </geometry>
      <material name="finger_grey">
        <color rgba="0.6 0.6 0.6 1"/>
      </material>
    </visual>
    <collision>
      <origin xyz="0 -0.01 0" rpy="0 0 0"/>
      <geometry>
        <box size="0.02 0.02 0.045"/>
      </geometry>
    </collision>
  </link>
  <!-- Tool centre point: 0.13 m along the flange z (centre of the finger pads), same orientation as the flange
       (z = approach direction, y = closing direction). -->
  <joint name="right_tcp_joint" type="fixed">
    <origin xyz="0 0 0.13" rpy="0 0 0"/>
    <parent link="right_iiwa_link_ee"/>
    <child link="right_tcp"/>
  </joint>
  <link name="right_tcp"/>
</robot>
