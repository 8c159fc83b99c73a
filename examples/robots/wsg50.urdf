<?xml version="1.0"?>
<!--
  Schunk WSG-50-110 parallel gripper, assembled into one URDF for graspbo's robot description
  (wsg50.toml beside it). Plain boxes throughout, so the file needs no meshes.

  Where the numbers come from:
  - housing 146 x 50 x 72.5 mm: the bounding box of pybullet_data/gripper/meshes/WSG50_110.stl;
    1.2 kg: the base link of pybullet_data/gripper/wsg50_one_motor_gripper_new_free_base.sdf;
  - finger 23 x 30 mm in section (the bounding box of that package's WSG-FMF.stl standard
    finger), 81 mm long from the housing's top to the finger's tip (the tip of WSG-FMF.stl in
    the SDF's assembly), 0.2 kg (the SDF's finger link);
  - stroke 110 mm, i.e. 55 mm per finger, and 80 N grip force: Schunk's WSG-50 data sheet.
  Inertias are those of uniform boxes of these sizes and masses.

  Frames: the root link's origin is the centre of the housing's base (mounting face), +z out
  through the top where the fingers are; the fingers close along x. Each finger's link frame
  has its origin on the finger's inner (gripping) face at the housing's top, +x toward the
  other finger, +z toward the fingertip. Joint position 0 is fully open (inner faces 55 mm
  either side of the centre, a 110 mm gap); 0.055 is fully closed (the faces meet).
-->
<robot name="wsg50">
  <material name="grey">
    <color rgba="0.6 0.6 0.6 1"/>
  </material>
  <material name="dark">
    <color rgba="0.2 0.2 0.2 1"/>
  </material>

  <link name="wsg50_base">
    <inertial>
      <origin xyz="0 0 0.03625" rpy="0 0 0"/>
      <mass value="1.2"/>
      <inertia ixx="0.000775625" ixy="0" ixz="0" iyy="0.002657225" iyz="0" izz="0.0023816"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.03625" rpy="0 0 0"/>
      <geometry>
        <box size="0.146 0.050 0.0725"/>
      </geometry>
      <material name="grey"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.03625" rpy="0 0 0"/>
      <geometry>
        <box size="0.146 0.050 0.0725"/>
      </geometry>
    </collision>
  </link>

  <link name="wsg50_left_finger">
    <inertial>
      <origin xyz="-0.0115 0 0.0405" rpy="0 0 0"/>
      <mass value="0.2"/>
      <inertia ixx="0.00012435" ixy="0" ixz="0" iyy="0.000118167" iyz="0" izz="0.0000238167"/>
    </inertial>
    <visual>
      <origin xyz="-0.0115 0 0.0405" rpy="0 0 0"/>
      <geometry>
        <box size="0.023 0.030 0.081"/>
      </geometry>
      <material name="dark"/>
    </visual>
    <collision>
      <origin xyz="-0.0115 0 0.0405" rpy="0 0 0"/>
      <geometry>
        <box size="0.023 0.030 0.081"/>
      </geometry>
    </collision>
  </link>

  <link name="wsg50_right_finger">
    <inertial>
      <origin xyz="-0.0115 0 0.0405" rpy="0 0 0"/>
      <mass value="0.2"/>
      <inertia ixx="0.00012435" ixy="0" ixz="0" iyy="0.000118167" iyz="0" izz="0.0000238167"/>
    </inertial>
    <visual>
      <origin xyz="-0.0115 0 0.0405" rpy="0 0 0"/>
      <geometry>
        <box size="0.023 0.030 0.081"/>
      </geometry>
      <material name="dark"/>
    </visual>
    <collision>
      <origin xyz="-0.0115 0 0.0405" rpy="0 0 0"/>
      <geometry>
        <box size="0.023 0.030 0.081"/>
      </geometry>
    </collision>
  </link>

  <joint name="wsg50_left_joint" type="prismatic">
    <parent link="wsg50_base"/>
    <child link="wsg50_left_finger"/>
    <origin xyz="-0.055 0 0.0725" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="0" upper="0.055" effort="80" velocity="0.1"/>
  </joint>

  <joint name="wsg50_right_joint" type="prismatic">
    <parent link="wsg50_base"/>
    <child link="wsg50_right_finger"/>
    <origin xyz="0.055 0 0.0725" rpy="0 0 3.141592653589793"/>
    <axis xyz="1 0 0"/>
    <limit lower="0" upper="0.055" effort="80" velocity="0.1"/>
  </joint>
</robot>
