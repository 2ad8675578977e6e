<?xml version="1.0"?>
<!-- KUKA LWR 4+ (7 DoF), kinematics only (no meshes, inertias or collision shapes), written for this project.
     Facts used (see models/SOURCES.md): base flange to A2 axis 0.3105 m (0.11 m to the A1 joint housing plus
     0.2005 m), A2 to A4 0.40 m, A4 to A6 0.39 m, A6 to the mounting flange 0.078 m; axis directions at q = 0
     (arm straight up) z, -y, z, y, z, -y, z; ranges +-170 deg (A1, A3, A5, A7), +-120 deg (A2, A4, A6).
     The same numbers are in the public LWR descriptions CentroEPiaggio/kuka-lwr (lwr_description
     kuka_lwr.urdf.xacro) and kuka-isir/rtt_lwr (lwr_description lwr.urdf.xacro); no text is copied
     from them.
     Frames: lwr_base = robot base (bottom of the base flange, on the A1 axis, z up); lwr_flange = mounting
     flange, z along A7 outwards, axes parallel to the base axes at q = 0 (= DH frame 7 of lwr4plus.toml).
     Joint position = KUKA axis angle A1..A7 (rad). velocity in <limit> is the joint's speed limit (rad/s):
     110 deg/s (A1, A2), 128 deg/s (A3, A4), 204 deg/s (A5), 184 deg/s (A6, A7), KUKA's LWR 4+ specification,
     as in kuka_lwr.urdf.xacro of CentroEPiaggio/kuka-lwr. effort is a placeholder (URDF requires it; this
     project does not use it), not the robot's rating. -->
<robot name="lwr4plus">
  <link name="lwr_base"/>
  <link name="lwr_link_1"/>
  <link name="lwr_link_2"/>
  <link name="lwr_link_3"/>
  <link name="lwr_link_4"/>
  <link name="lwr_link_5"/>
  <link name="lwr_link_6"/>
  <link name="lwr_link_7"/>
  <link name="lwr_flange"/>
  <joint name="a1" type="revolute">
    <parent link="lwr_base"/>
    <child link="lwr_link_1"/>
    <origin xyz="0 0 0.11" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9670597283903604" upper="2.9670597283903604" effort="1" velocity="1.9198621771937625"/>
  </joint>
  <joint name="a2" type="revolute">
    <parent link="lwr_link_1"/>
    <child link="lwr_link_2"/>
    <origin xyz="0 0 0.2005" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-2.0943951023931953" upper="2.0943951023931953" effort="1" velocity="1.9198621771937625"/>
  </joint>
  <joint name="a3" type="revolute">
    <parent link="lwr_link_2"/>
    <child link="lwr_link_3"/>
    <origin xyz="0 0 0.2" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9670597283903604" upper="2.9670597283903604" effort="1" velocity="2.234021442552742"/>
  </joint>
  <joint name="a4" type="revolute">
    <parent link="lwr_link_3"/>
    <child link="lwr_link_4"/>
    <origin xyz="0 0 0.2" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.0943951023931953" upper="2.0943951023931953" effort="1" velocity="2.234021442552742"/>
  </joint>
  <joint name="a5" type="revolute">
    <parent link="lwr_link_4"/>
    <child link="lwr_link_5"/>
    <origin xyz="0 0 0.2" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9670597283903604" upper="2.9670597283903604" effort="1" velocity="3.560471674068432"/>
  </joint>
  <joint name="a6" type="revolute">
    <parent link="lwr_link_5"/>
    <child link="lwr_link_6"/>
    <origin xyz="0 0 0.19" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-2.0943951023931953" upper="2.0943951023931953" effort="1" velocity="3.211405823669566"/>
  </joint>
  <joint name="a7" type="revolute">
    <parent link="lwr_link_6"/>
    <child link="lwr_link_7"/>
    <origin xyz="0 0 0.078" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9670597283903604" upper="2.9670597283903604" effort="1" velocity="3.211405823669566"/>
  </joint>
  <!-- lwr_link_7 is already at the flange; lwr_flange names the tool frame for attaching tools. -->
  <joint name="flange" type="fixed">
    <parent link="lwr_link_7"/>
    <child link="lwr_flange"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
</robot>
