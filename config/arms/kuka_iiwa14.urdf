<?xml version="1.0"?>
<!--
  KUKA LBR iiwa 14 R820, 7 degrees of freedom: the kinematic chain only (no meshes, inertias or
  transmissions), written for graspmap to show that arms are data (docs/arm.md, "Other arms").
  Numbers only, from two public sources; nothing of their text is copied:
  - KUKA's data sheet of the LBR iiwa 14 R820: the link lengths between the axis intersections,
    0.360 m (base to A2), 0.420 m (A2 to A4), 0.400 m (A4 to A6), 0.126 m (A6 to the flange), and
    the axis ranges ±170°, ±120°, ±170°, ±120°, ±170°, ±120°, ±175° (A1 to A7);
  - the split of those lengths between the links' frames, from IFL-CAMP/iiwa_stack,
    iiwa_description/urdf/iiwa14.xacro (BSD-2-Clause): 0.1575 + 0.2025, 0.2045 + 0.2155,
    0.1845 + 0.2155, 0.081 + 0.045.
  At q = 0 the arm stands straight up: the flange is at (0, 0, 1.306) m. A1, A3, A5 and A7 turn about
  the local z, A2 and A6 about +y and A4 about -y (KUKA's sense: A2 and A4 positive bend the arm
  opposite ways). Every frame keeps the base's orientation at q = 0, so the flange's z is the base's.
  Lengths in metres, angles in radians. Checks: tests/arm/arm_files_test.cpp.
  The hand mounts on the flange ("tool0"); graspmap's mount transform (docs/arm.md) is identity by
  default: the hand frame's z (palm towards the fingertips) along the flange's z.
-->
<robot name="kuka_lbr_iiwa_14_r820">
  <link name="link_0"/>
  <link name="link_1"/>
  <link name="link_2"/>
  <link name="link_3"/>
  <link name="link_4"/>
  <link name="link_5"/>
  <link name="link_6"/>
  <link name="link_7"/>
  <link name="tool0"/>

  <joint name="A1" type="revolute">
    <origin xyz="0 0 0.1575" rpy="0 0 0"/>
    <parent link="link_0"/>
    <child link="link_1"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9670597283903604" upper="2.9670597283903604" effort="320" velocity="1.4835"/>
  </joint>
  <joint name="A2" type="revolute">
    <origin xyz="0 0 0.2025" rpy="0 0 0"/>
    <parent link="link_1"/>
    <child link="link_2"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.0943951023931953" upper="2.0943951023931953" effort="320" velocity="1.4835"/>
  </joint>
  <joint name="A3" type="revolute">
    <origin xyz="0 0 0.2045" rpy="0 0 0"/>
    <parent link="link_2"/>
    <child link="link_3"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9670597283903604" upper="2.9670597283903604" effort="176" velocity="1.7453"/>
  </joint>
  <joint name="A4" type="revolute">
    <origin xyz="0 0 0.2155" rpy="0 0 0"/>
    <parent link="link_3"/>
    <child link="link_4"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-2.0943951023931953" upper="2.0943951023931953" effort="176" velocity="1.3090"/>
  </joint>
  <joint name="A5" type="revolute">
    <origin xyz="0 0 0.1845" rpy="0 0 0"/>
    <parent link="link_4"/>
    <child link="link_5"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9670597283903604" upper="2.9670597283903604" effort="110" velocity="2.2689"/>
  </joint>
  <joint name="A6" type="revolute">
    <origin xyz="0 0 0.2155" rpy="0 0 0"/>
    <parent link="link_5"/>
    <child link="link_6"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.0943951023931953" upper="2.0943951023931953" effort="40" velocity="2.3562"/>
  </joint>
  <joint name="A7" type="revolute">
    <origin xyz="0 0 0.081" rpy="0 0 0"/>
    <parent link="link_6"/>
    <child link="link_7"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.0543261909900767" upper="3.0543261909900767" effort="40" velocity="2.3562"/>
  </joint>
  <joint name="flange" type="fixed">
    <origin xyz="0 0 0.045" rpy="0 0 0"/>
    <parent link="link_7"/>
    <child link="tool0"/>
  </joint>
</robot>
