<?xml version="1.0"?>
<!--
  UR5 (Universal Robots UR5, CB-series family): KINEMATICS ONLY, no meshes, no inertia, no
  dynamics. Written for this project from the standard Denavit-Hartenberg parameters that
  Universal Robots publishes for the UR5 ("DH parameters for calculations of kinematics and
  dynamics", Universal Robots support article):
    d1 = 0.089159, a2 = -0.425, a3 = -0.39225, d4 = 0.10915, d5 = 0.09465, d6 = 0.0823 (metres),
    alpha = [pi/2, 0, 0, pi/2, -pi/2, 0], a1 = a4 = a5 = a6 = 0, d2 = d3 = 0.
  Each DH row i (Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i)) becomes a joint about its z axis whose
  following fixed part Tz(d_i) Tx(a_i) Rx(alpha_i) is the next joint's origin:
  xyz = (a_i, 0, d_i), rpy = (alpha_i, 0, 0). Joint limits: +-2 pi on every joint, the range
  Universal Robots documents for the UR5's joints (+-360 degrees).
  Frames follow the DH convention, so base_link here is the DH base frame (Universal Robots'
  ROS description rotates its base_link by pi about z relative to it).
  At all angles zero the tool0 origin is at (a2 + a3, -(d4 + d6), d1 - d5)
  = (-0.81725, -0.19145, -0.005491).
  Use base link `base_link` and tip link `tool0`.
-->
<robot name="ur5">
  <link name="base_link"/>
  <link name="shoulder_link"/>
  <link name="upper_arm_link"/>
  <link name="forearm_link"/>
  <link name="wrist_1_link"/>
  <link name="wrist_2_link"/>
  <link name="wrist_3_link"/>
  <link name="tool0"/>

  <joint name="shoulder_pan_joint" type="revolute">
    <parent link="base_link"/>
    <child link="shoulder_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="150" velocity="3.15"/>
  </joint>
  <!-- DH row 1: d1 = 0.089159, alpha1 = pi/2 -->
  <joint name="shoulder_lift_joint" type="revolute">
    <parent link="shoulder_link"/>
    <child link="upper_arm_link"/>
    <origin xyz="0 0 0.089159" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="150" velocity="3.15"/>
  </joint>
  <!-- DH row 2: a2 = -0.425 -->
  <joint name="elbow_joint" type="revolute">
    <parent link="upper_arm_link"/>
    <child link="forearm_link"/>
    <origin xyz="-0.425 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="150" velocity="3.15"/>
  </joint>
  <!-- DH row 3: a3 = -0.39225 -->
  <joint name="wrist_1_joint" type="revolute">
    <parent link="forearm_link"/>
    <child link="wrist_1_link"/>
    <origin xyz="-0.39225 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="28" velocity="3.2"/>
  </joint>
  <!-- DH row 4: d4 = 0.10915, alpha4 = pi/2 -->
  <joint name="wrist_2_joint" type="revolute">
    <parent link="wrist_1_link"/>
    <child link="wrist_2_link"/>
    <origin xyz="0 0 0.10915" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="28" velocity="3.2"/>
  </joint>
  <!-- DH row 5: d5 = 0.09465, alpha5 = -pi/2 -->
  <joint name="wrist_3_joint" type="revolute">
    <parent link="wrist_2_link"/>
    <child link="wrist_3_link"/>
    <origin xyz="0 0 0.09465" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="28" velocity="3.2"/>
  </joint>
  <!-- DH row 6: d6 = 0.0823, the tool flange -->
  <joint name="wrist_3_link-tool0_fixed_joint" type="fixed">
    <parent link="wrist_3_link"/>
    <child link="tool0"/>
    <origin xyz="0 0 0.0823" rpy="0 0 0"/>
  </joint>
</robot>
