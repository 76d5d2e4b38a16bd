<?xml version="1.0"?>
<!-- seatwin manipulation twin (issue 21; thesis Ch.6 §3.2): the laser scanner's pan-and-tilt on the gantry head.
     Base link "head" is the gantry head frame of gantry_arm.urdf; the scanner frame S is the camera's optical frame
     (z forward along the optical axis, x right, y down); with pan = tilt = 0 the scanner looks straight down
     (S z = head -z). Frames and lengths: docs/manipulation.md. Units: metres, radians, rad/s. -->
<robot name="seatwin_pan_tilt">
  <link name="head"/>
  <link name="pan_link">
    <collision>
      <origin xyz="0 0 -0.04" rpy="0 0 0"/>
      <geometry><cylinder radius="0.05" length="0.08"/></geometry>
    </collision>
  </link>
  <link name="tilt_link">
    <collision>
      <origin xyz="0 0 -0.05" rpy="0 0 0"/>
      <geometry><box size="0.12 0.10 0.10"/></geometry>
    </collision>
  </link>
  <link name="scanner_optical"/>
  <joint name="pan" type="revolute">
    <parent link="head"/><child link="pan_link"/>
    <origin xyz="0.25 0 -0.05" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2.967" upper="2.967" velocity="0.5" effort="10"/>
  </joint>
  <joint name="tilt" type="revolute">
    <parent link="pan_link"/><child link="tilt_link"/>
    <origin xyz="0 0 -0.08" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-1.571" upper="1.571" velocity="0.5" effort="10"/>
  </joint>
  <joint name="scanner_mount" type="fixed">
    <parent link="tilt_link"/><child link="scanner_optical"/>
    <origin xyz="0 0 -0.10" rpy="3.141592653589793 0 0"/>
  </joint>
</robot>
