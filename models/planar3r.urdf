<?xml version="1.0"?>
<!-- Planar 3R arm of the paper's simulated Cases I-III, written for this project.
     Link lengths 1.0, 1.0, 0.5 m are this project's choice: the paper gives none. Joints are continuous
     (unbounded) revolute joints about z; joint limits belong to the scenario files. The tool frame is at the
     end of link 3 with the orientation of link 3. Same arm as planar3r.toml; see models/SOURCES.md. -->
<robot name="planar3r">
  <link name="base"/>
  <link name="link1"/>
  <link name="link2"/>
  <link name="link3"/>
  <link name="tool"/>
  <joint name="q1" type="continuous">
    <parent link="base"/>
    <child link="link1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>
  <joint name="q2" type="continuous">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="1.0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>
  <joint name="q3" type="continuous">
    <parent link="link2"/>
    <child link="link3"/>
    <origin xyz="1.0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>
  <joint name="tool_mount" type="fixed">
    <parent link="link3"/>
    <child link="tool"/>
    <origin xyz="0.5 0 0" rpy="0 0 0"/>
  </joint>
</robot>
