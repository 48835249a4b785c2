<?xml version="1.0"?>
<robot name="biped12">
  <!-- A generic 12-leg-DoF biped (1.0 m, ~24 kg), written for bipedlab's import tests and examples. -->
  <link name="base_link"/>
  <joint name="base_to_pelvis" type="fixed"><parent link="base_link"/><child link="pelvis"/><origin xyz="0 0 0" rpy="0 0 0"/></joint>
  <link name="pelvis">
    <inertial><origin xyz="0 0 0.0" rpy="0 0 0"/><mass value="6.0"/><inertia ixx="0.03845" iyy="0.01845" izz="0.0425" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0 0.0" rpy="0 0 0"/><geometry><box size="0.15 0.25 0.12"/></geometry></visual>
    <collision><origin xyz="0 0 0.0" rpy="0 0 0"/><geometry><box size="0.15 0.25 0.12"/></geometry></collision>
  </link>
  <link name="torso">
    <inertial><origin xyz="0 0 0.175" rpy="0 0 0.1"/><mass value="8.0"/><inertia ixx="0.133933" iyy="0.0966667" izz="0.0672667" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0 0.175" rpy="0 0 0.1"/><geometry><box size="0.15 0.28 0.35"/></geometry></visual>
    <collision><origin xyz="0 0 0.175" rpy="0 0 0.1"/><geometry><box size="0.15 0.28 0.35"/></geometry></collision>
  </link>
  <joint name="waist_yaw" type="revolute"><parent link="pelvis"/><child link="torso"/><origin xyz="0 0 0.06" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-0.8" upper="0.8" effort="80" velocity="8"/><dynamics damping="0.1"/></joint>
  <link name="l_hip_yaw_link">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.6"/><inertia ixx="0.00025" iyy="0.00025" izz="0.00025" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><box size="0.05 0.05 0.05"/></geometry></visual>
    <collision><origin xyz="0 0 0" rpy="0 0 0"/><geometry><box size="0.05 0.05 0.05"/></geometry></collision>
  </link>
  <link name="l_hip_roll_link">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.6"/><inertia ixx="0.00025" iyy="0.00025" izz="0.00025" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><box size="0.05 0.05 0.05"/></geometry></visual>
    <collision><origin xyz="0 0 0" rpy="0 0 0"/><geometry><box size="0.05 0.05 0.05"/></geometry></collision>
  </link>
  <link name="l_thigh">
    <inertial><origin xyz="0 0 -0.15" rpy="0 0 0"/><mass value="2.5"/><inertia ixx="0.0197708" iyy="0.0197708" izz="0.00204167" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0 -0.15" rpy="0 0 0"/><geometry><box size="0.07 0.07 0.3"/></geometry></visual>
    <collision><origin xyz="0 0 -0.15" rpy="0 0 0"/><geometry><box size="0.07 0.07 0.3"/></geometry></collision>
  </link>
  <link name="l_shank">
    <inertial><origin xyz="0 0 -0.15" rpy="0 0 0"/><mass value="1.8"/><inertia ixx="0.01404" iyy="0.01404" izz="0.00108" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0 -0.15" rpy="0 0 0"/><geometry><box size="0.06 0.06 0.3"/></geometry></visual>
    <collision><origin xyz="0 0 -0.15" rpy="0 0 0"/><geometry><box size="0.06 0.06 0.3"/></geometry></collision>
  </link>
  <link name="l_ankle_pitch_link">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.3"/><inertia ixx="8e-05" iyy="8e-05" izz="8e-05" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><box size="0.04 0.04 0.04"/></geometry></visual>
    <collision><origin xyz="0 0 0" rpy="0 0 0"/><geometry><box size="0.04 0.04 0.04"/></geometry></collision>
  </link>
  <link name="l_foot">
    <inertial><origin xyz="0.02 0 -0.03" rpy="0 0 0"/><mass value="0.7"/><inertia ixx="0.000565833" iyy="0.00198333" izz="0.0023625" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0.02 0 -0.03" rpy="0 0 0"/><geometry><box size="0.18 0.09 0.04"/></geometry></visual>
    <collision><origin xyz="0.02 0 -0.03" rpy="0 0 0"/><geometry><box size="0.18 0.09 0.04"/></geometry></collision>
  </link>
  <joint name="l_hip_yaw" type="revolute"><parent link="pelvis"/><child link="l_hip_yaw_link"/><origin xyz="0 0.08 -0.08" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-0.6" upper="0.6" effort="80" velocity="8"/><dynamics damping="0.1"/></joint>
  <joint name="l_hip_roll" type="revolute"><parent link="l_hip_yaw_link"/><child link="l_hip_roll_link"/><origin xyz="0 0 -0.04" rpy="0 0 0"/><axis xyz="1 0 0"/><limit lower="-0.5" upper="0.5" effort="80" velocity="8"/><dynamics damping="0.1"/></joint>
  <joint name="l_hip_pitch" type="revolute"><parent link="l_hip_roll_link"/><child link="l_thigh"/><origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-1.6" upper="0.6" effort="80" velocity="8"/><dynamics damping="0.1"/></joint>
  <joint name="l_knee" type="revolute"><parent link="l_thigh"/><child link="l_shank"/><origin xyz="0 0 -0.3" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="0.0" upper="2.2" effort="80" velocity="8"/><dynamics damping="0.1"/></joint>
  <joint name="l_ankle_pitch" type="revolute"><parent link="l_shank"/><child link="l_ankle_pitch_link"/><origin xyz="0 0 -0.3" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-1.0" upper="1.0" effort="80" velocity="8"/><dynamics damping="0.1"/></joint>
  <joint name="l_ankle_roll" type="revolute"><parent link="l_ankle_pitch_link"/><child link="l_foot"/><origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="1 0 0"/><limit lower="-0.5" upper="0.5" effort="80" velocity="8"/><dynamics damping="0.1"/></joint>
  <link name="l_sole"/>
  <joint name="l_sole_joint" type="fixed"><parent link="l_foot"/><child link="l_sole"/><origin xyz="0.02 0 -0.05" rpy="0 0 0"/></joint>
  <link name="r_hip_yaw_link">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.6"/><inertia ixx="0.00025" iyy="0.00025" izz="0.00025" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><box size="0.05 0.05 0.05"/></geometry></visual>
    <collision><origin xyz="0 0 0" rpy="0 0 0"/><geometry><box size="0.05 0.05 0.05"/></geometry></collision>
  </link>
  <link name="r_hip_roll_link">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.6"/><inertia ixx="0.00025" iyy="0.00025" izz="0.00025" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><box size="0.05 0.05 0.05"/></geometry></visual>
    <collision><origin xyz="0 0 0" rpy="0 0 0"/><geometry><box size="0.05 0.05 0.05"/></geometry></collision>
  </link>
  <link name="r_thigh">
    <inertial><origin xyz="0 0 -0.15" rpy="0 0 0"/><mass value="2.5"/><inertia ixx="0.0197708" iyy="0.0197708" izz="0.00204167" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0 -0.15" rpy="0 0 0"/><geometry><box size="0.07 0.07 0.3"/></geometry></visual>
    <collision><origin xyz="0 0 -0.15" rpy="0 0 0"/><geometry><box size="0.07 0.07 0.3"/></geometry></collision>
  </link>
  <link name="r_shank">
    <inertial><origin xyz="0 0 -0.15" rpy="0 0 0"/><mass value="1.8"/><inertia ixx="0.01404" iyy="0.01404" izz="0.00108" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0 -0.15" rpy="0 0 0"/><geometry><box size="0.06 0.06 0.3"/></geometry></visual>
    <collision><origin xyz="0 0 -0.15" rpy="0 0 0"/><geometry><box size="0.06 0.06 0.3"/></geometry></collision>
  </link>
  <link name="r_ankle_pitch_link">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.3"/><inertia ixx="8e-05" iyy="8e-05" izz="8e-05" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0 0 0" rpy="0 0 0"/><geometry><box size="0.04 0.04 0.04"/></geometry></visual>
    <collision><origin xyz="0 0 0" rpy="0 0 0"/><geometry><box size="0.04 0.04 0.04"/></geometry></collision>
  </link>
  <link name="r_foot">
    <inertial><origin xyz="0.02 0 -0.03" rpy="0 0 0"/><mass value="0.7"/><inertia ixx="0.000565833" iyy="0.00198333" izz="0.0023625" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="0.02 0 -0.03" rpy="0 0 0"/><geometry><box size="0.18 0.09 0.04"/></geometry></visual>
    <collision><origin xyz="0.02 0 -0.03" rpy="0 0 0"/><geometry><box size="0.18 0.09 0.04"/></geometry></collision>
  </link>
  <joint name="r_hip_yaw" type="revolute"><parent link="pelvis"/><child link="r_hip_yaw_link"/><origin xyz="0 -0.08 -0.08" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-0.6" upper="0.6" effort="80" velocity="8"/><dynamics damping="0.1"/></joint>
  <joint name="r_hip_roll" type="revolute"><parent link="r_hip_yaw_link"/><child link="r_hip_roll_link"/><origin xyz="0 0 -0.04" rpy="0 0 0"/><axis xyz="1 0 0"/><limit lower="-0.5" upper="0.5" effort="80" velocity="8"/><dynamics damping="0.1"/></joint>
  <joint name="r_hip_pitch" type="revolute"><parent link="r_hip_roll_link"/><child link="r_thigh"/><origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-1.6" upper="0.6" effort="80" velocity="8"/><dynamics damping="0.1"/></joint>
  <joint name="r_knee" type="revolute"><parent link="r_thigh"/><child link="r_shank"/><origin xyz="0 0 -0.3" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="0.0" upper="2.2" effort="80" velocity="8"/><dynamics damping="0.1"/></joint>
  <joint name="r_ankle_pitch" type="revolute"><parent link="r_shank"/><child link="r_ankle_pitch_link"/><origin xyz="0 0 -0.3" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-1.0" upper="1.0" effort="80" velocity="8"/><dynamics damping="0.1"/></joint>
  <joint name="r_ankle_roll" type="revolute"><parent link="r_ankle_pitch_link"/><child link="r_foot"/><origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="1 0 0"/><limit lower="-0.5" upper="0.5" effort="80" velocity="8"/><dynamics damping="0.1"/></joint>
  <link name="r_sole"/>
  <joint name="r_sole_joint" type="fixed"><parent link="r_foot"/><child link="r_sole"/><origin xyz="0.02 0 -0.05" rpy="0 0 0"/></joint>
</robot>
