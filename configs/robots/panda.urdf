<?xml version="1.0"?>
<!--
  Franka Emika Panda (7 joints) with the Franka Hand's frames: KINEMATICS ONLY, no meshes, no
  inertia, no fingers (the two prismatic finger joints are left out: they are not on the arm's
  chain). Written for this project from Franka's published documentation (Franka Control
  Interface docs, "Robot and interface specifications"):
  - modified (Craig) DH parameters, per row (a, d, alpha):
      J1 (0, 0.333, 0), J2 (0, 0, -pi/2), J3 (0, 0.316, pi/2), J4 (0.0825, 0, pi/2),
      J5 (-0.0825, 0.384, -pi/2), J6 (0, 0, pi/2), J7 (0.088, 0, pi/2), flange (0, 0.107, 0);
    a row's transform Rx(alpha) Tx(a) Rz(theta) Tz(d) gives the joint's origin
    xyz = (a, -d sin(alpha), d cos(alpha)), rpy = (alpha, 0, 0), axis z;
  - joint limits (rad): q1 +-2.8973, q2 +-1.7628, q3 +-2.8973, q4 -3.0718 .. -0.0698,
    q5 +-2.8973, q6 -0.0175 .. 3.7525, q7 +-2.8973;
  - the Franka Hand: mounted on the flange turned by -pi/4 about z, its TCP 0.1034 m along the
    flange's z axis.
  At all angles zero (q4 = 0 is outside its limit, but the geometry is defined) the flange
  (panda_link8) is at (0.088, 0, 0.333 + 0.316 + 0.384 - 0.107) = (0.088, 0, 0.926) and the TCP
  at (0.088, 0, 0.8226).
  Use base link `panda_link0` and tip link `panda_link8` (flange) or `panda_hand_tcp`.
-->
<robot name="panda">
  <link name="panda_link0"/>
  <link name="panda_link1"/>
  <link name="panda_link2"/>
  <link name="panda_link3"/>
  <link name="panda_link4"/>
  <link name="panda_link5"/>
  <link name="panda_link6"/>
  <link name="panda_link7"/>
  <link name="panda_link8"/>
  <link name="panda_hand"/>
  <link name="panda_hand_tcp"/>

  <joint name="panda_joint1" type="revolute">
    <parent link="panda_link0"/>
    <child link="panda_link1"/>
    <origin xyz="0 0 0.333" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" effort="87" velocity="2.175"/>
  </joint>
  <joint name="panda_joint2" type="revolute">
    <parent link="panda_link1"/>
    <child link="panda_link2"/>
    <origin xyz="0 0 0" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.7628" upper="1.7628" effort="87" velocity="2.175"/>
  </joint>
  <joint name="panda_joint3" type="revolute">
    <parent link="panda_link2"/>
    <child link="panda_link3"/>
    <origin xyz="0 -0.316 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" effort="87" velocity="2.175"/>
  </joint>
  <joint name="panda_joint4" type="revolute">
    <parent link="panda_link3"/>
    <child link="panda_link4"/>
    <origin xyz="0.0825 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.0718" upper="-0.0698" effort="87" velocity="2.175"/>
  </joint>
  <joint name="panda_joint5" type="revolute">
    <parent link="panda_link4"/>
    <child link="panda_link5"/>
    <origin xyz="-0.0825 0.384 0" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" effort="12" velocity="2.61"/>
  </joint>
  <joint name="panda_joint6" type="revolute">
    <parent link="panda_link5"/>
    <child link="panda_link6"/>
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.0175" upper="3.7525" effort="12" velocity="2.61"/>
  </joint>
  <joint name="panda_joint7" type="revolute">
    <parent link="panda_link6"/>
    <child link="panda_link7"/>
    <origin xyz="0.088 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" effort="12" velocity="2.61"/>
  </joint>
  <!-- The flange: d = 0.107 along joint 7's axis. -->
  <joint name="panda_joint8" type="fixed">
    <parent link="panda_link7"/>
    <child link="panda_link8"/>
    <origin xyz="0 0 0.107" rpy="0 0 0"/>
  </joint>
  <joint name="panda_hand_joint" type="fixed">
    <parent link="panda_link8"/>
    <child link="panda_hand"/>
    <origin xyz="0 0 0" rpy="0 0 -0.7853981633974483"/>
  </joint>
  <joint name="panda_hand_tcp_joint" type="fixed">
    <parent link="panda_hand"/>
    <child link="panda_hand_tcp"/>
    <origin xyz="0 0 0.1034" rpy="0 0 0"/>
  </joint>
</robot>
