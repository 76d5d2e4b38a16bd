<?xml version="1.0"?>
<!-- seatwin manipulation twin (issue 21; thesis Ch.6 §3.2): the 8-DoF fixed-base manipulator, a 2-DoF Cartesian
     gantry (X 3.85 m, Y 2.77 m; its 0.3 m Z axis unused) carrying a 6-DoF anthropomorphic arm of about 1 m reach
     modelled on the HDT Adroit-M. Frames and link lengths: docs/manipulation.md. Base frame W ("world"): the
     gantry head's reference point at X = Y = 0, z up; the arm hangs down (-z) from the head.
     Units: metres, radians, m/s and rad/s (URDF). Collision shapes: the links the planner checks. -->
<robot name="seatwin_gantry_arm">
  <link name="world"/>
  <link name="carriage_x"/>
  <link name="head">
    <collision>
      <origin xyz="0 0 0.03" rpy="0 0 0"/>
      <geometry><box size="0.30 0.30 0.10"/></geometry>
    </collision>
  </link>
  <link name="shoulder_link">
    <collision>
      <origin xyz="0 0 -0.04" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.08"/></geometry>
    </collision>
  </link>
  <link name="upper_arm_link">
    <collision>
      <origin xyz="0 0 -0.225" rpy="0 0 0"/>
      <geometry><cylinder radius="0.05" length="0.39"/></geometry>
    </collision>
  </link>
  <link name="forearm_link">
    <collision>
      <origin xyz="0 0 -0.20" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.34"/></geometry>
    </collision>
  </link>
  <link name="wrist_roll_link"/>
  <link name="wrist_pitch_link">
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.05"/></geometry>
    </collision>
  </link>
  <link name="flange_link"/>
  <link name="tool_link">
    <collision>
      <origin xyz="0 0 -0.05" rpy="0 0 0"/>
      <geometry><cylinder radius="0.03" length="0.08"/></geometry>
    </collision>
  </link>

  <joint name="gantry_x" type="prismatic">
    <parent link="world"/><child link="carriage_x"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="0" upper="3.85" velocity="0.2" effort="1000"/>
  </joint>
  <joint name="gantry_y" type="prismatic">
    <parent link="carriage_x"/><child link="head"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="0" upper="2.77" velocity="0.2" effort="1000"/>
  </joint>
  <joint name="shoulder_yaw" type="revolute">
    <parent link="head"/><child link="shoulder_link"/>
    <origin xyz="0 0 -0.10" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2.967" upper="2.967" velocity="1.0" effort="100"/>
  </joint>
  <joint name="shoulder_pitch" type="revolute">
    <parent link="shoulder_link"/><child link="upper_arm_link"/>
    <origin xyz="0 0 -0.10" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-2.094" upper="2.094" velocity="1.0" effort="100"/>
  </joint>
  <joint name="elbow_pitch" type="revolute">
    <parent link="upper_arm_link"/><child link="forearm_link"/>
    <origin xyz="0 0 -0.45" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-2.618" upper="2.618" velocity="1.0" effort="100"/>
  </joint>
  <joint name="wrist_roll" type="revolute">
    <parent link="forearm_link"/><child link="wrist_roll_link"/>
    <origin xyz="0 0 -0.40" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2.967" upper="2.967" velocity="1.5" effort="50"/>
  </joint>
  <joint name="wrist_pitch" type="revolute">
    <parent link="wrist_roll_link"/><child link="wrist_pitch_link"/>
    <origin xyz="0 0 -0.05" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-2.094" upper="2.094" velocity="1.5" effort="50"/>
  </joint>
  <joint name="flange_roll" type="revolute">
    <parent link="wrist_pitch_link"/><child link="flange_link"/>
    <origin xyz="0 0 -0.05" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2.967" upper="2.967" velocity="1.5" effort="50"/>
  </joint>
  <!-- the tool frame T (the end-effector): at the tool tip 0.10 m beyond the flange, its z axis the approach
       direction pointing out of the tool (rpy = [pi 0 0]), so with every joint at zero the tool looks straight
       down; the tool's cylinder lies between the tip and the flange (T z from -0.09 to -0.01) -->
  <joint name="tool_mount" type="fixed">
    <parent link="flange_link"/><child link="tool_link"/>
    <origin xyz="0 0 -0.10" rpy="3.141592653589793 0 0"/>
  </joint>
</robot>
