<?xml version="1.0"?>
<!-- Kinova JACO2 j2n6s300 arm (6 DoF, curved 60 deg wrist), kinematics only, written for this project.
     Joint origins, axes, types and limits follow Kinovarobotics/kinova-ros kinova_description/urdf/j2n6s300.xacro
     (BSD-3-Clause, (c) 2017 Kinova Robotics inc.; see models/SOURCES.md); meshes, inertias and the three
     fingers are left out.
     One change: the xacro rounds the offsets of joints 5 and 6 to (0, -0.03703, -0.06414) m; here they are
     computed from the wrist link lengths D4 = D5 = 0.0741 m of Kinova's DH table and the 60 deg wrist:
     (0, -D4 sin 30 deg, -D4 cos 30 deg) = (0, -0.03705, -0.0641724824204269) m, so that this file and
     jaco2_j2n6s300.toml agree to rounding (the xacro's rounding moves the hand by up to ~8e-5 m).
     Frames: root = Kinova API base ("root") frame = DH frame 0 of jaco2_j2n6s300.toml; j2n6s300_end_effector =
     Kinova's end-effector point (centre of the hand, z out of the hand) = DH frame 6.
     Joint position = Kinova actuator angle (API angular position, kinova-ros joint_states), rad. Joints 1, 4, 5
     and 6 are continuous as in the xacro; 2 and 3 have the mechanical stops 47..313 deg and 19..341 deg.
     velocity in <limit> is the joint's speed limit (rad/s) of the xacro: 36 deg/s for joints 1-3, 48 deg/s for
     joints 4-6 (joint_<i>_velocity_limit); the continuous joints get a <limit> for it, as in the xacro.
     effort is a placeholder (URDF requires it; this project does not use it). -->
<robot name="jaco2_j2n6s300">
  <link name="root"/>
  <link name="j2n6s300_link_base"/>
  <link name="j2n6s300_link_1"/>
  <link name="j2n6s300_link_2"/>
  <link name="j2n6s300_link_3"/>
  <link name="j2n6s300_link_4"/>
  <link name="j2n6s300_link_5"/>
  <link name="j2n6s300_link_6"/>
  <link name="j2n6s300_end_effector"/>
  <joint name="j2n6s300_joint_base" type="fixed">
    <parent link="root"/>
    <child link="j2n6s300_link_base"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <joint name="j2n6s300_joint_1" type="continuous">
    <parent link="j2n6s300_link_base"/>
    <child link="j2n6s300_link_1"/>
    <origin xyz="0 0 0.15675" rpy="0 3.141592653589793 0"/>
    <axis xyz="0 0 1"/>
    <limit effort="1" velocity="0.6283185307179586"/>
  </joint>
  <joint name="j2n6s300_joint_2" type="revolute">
    <parent link="j2n6s300_link_1"/>
    <child link="j2n6s300_link_2"/>
    <origin xyz="0 0.0016 -0.11875" rpy="-1.5707963267948966 0 3.141592653589793"/>
    <axis xyz="0 0 1"/>
    <limit lower="0.8203047484373349" upper="5.462880558742252" effort="1" velocity="0.6283185307179586"/>
  </joint>
  <joint name="j2n6s300_joint_3" type="revolute">
    <parent link="j2n6s300_link_2"/>
    <child link="j2n6s300_link_3"/>
    <origin xyz="0 -0.41 0" rpy="0 3.141592653589793 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="0.33161255787892263" upper="5.951572749300664" effort="1" velocity="0.6283185307179586"/>
  </joint>
  <joint name="j2n6s300_joint_4" type="continuous">
    <parent link="j2n6s300_link_3"/>
    <child link="j2n6s300_link_4"/>
    <origin xyz="0 0.2073 -0.0114" rpy="-1.5707963267948966 0 3.141592653589793"/>
    <axis xyz="0 0 1"/>
    <limit effort="1" velocity="0.8377580409572781"/>
  </joint>
  <joint name="j2n6s300_joint_5" type="continuous">
    <parent link="j2n6s300_link_4"/>
    <child link="j2n6s300_link_5"/>
    <origin xyz="0 -0.03705 -0.0641724824204269" rpy="1.0471975511965976 0 3.141592653589793"/>
    <axis xyz="0 0 1"/>
    <limit effort="1" velocity="0.8377580409572781"/>
  </joint>
  <joint name="j2n6s300_joint_6" type="continuous">
    <parent link="j2n6s300_link_5"/>
    <child link="j2n6s300_link_6"/>
    <origin xyz="0 -0.03705 -0.0641724824204269" rpy="1.0471975511965976 0 3.141592653589793"/>
    <axis xyz="0 0 1"/>
    <limit effort="1" velocity="0.8377580409572781"/>
  </joint>
  <joint name="j2n6s300_joint_end_effector" type="fixed">
    <parent link="j2n6s300_link_6"/>
    <child link="j2n6s300_end_effector"/>
    <origin xyz="0 0 -0.16" rpy="3.141592653589793 0 1.5707963267948966"/>
  </joint>
</robot>
