<?xml version="1.0"?>
<robot name="arm7">
  <link name="base_link">
    <inertial><origin xyz="0 0 0.1" rpy="0 0 0"/><mass value="5.0"/><inertia ixx="0.05" ixy="0" ixz="0" iyy="0.05" iyz="0" izz="0.03"/></inertial>
  </link>
  <link name="shoulder_link">
    <inertial><origin xyz="0 -0.03 0.12" rpy="0.1 0 0"/><mass value="4.0"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.09" iyz="0.01" izz="0.02"/></inertial>
  </link>
  <joint name="joint1" type="revolute">
    <parent link="base_link"/><child link="shoulder_link"/>
    <origin xyz="0 0 0.36" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9" upper="2.9" effort="100" velocity="2"/>
  </joint>
  <link name="upper_arm_link">
    <inertial><origin xyz="0.0003 0.059 0.042" rpy="0 0 0"/><mass value="4.0"/><inertia ixx="0.05" ixy="0" ixz="0" iyy="0.018" iyz="0.014" izz="0.044"/></inertial>
  </link>
  <joint name="joint2" type="revolute">
    <parent link="shoulder_link"/><child link="upper_arm_link"/>
    <origin xyz="0 0 0.0" rpy="1.5708 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.0" upper="2.0" effort="100" velocity="2"/>
  </joint>
  <link name="elbow_link">
    <inertial><origin xyz="0 0.03 0.13" rpy="0 0.2 0"/><mass value="3.0"/><inertia ixx="0.08" ixy="0" ixz="0" iyy="0.075" iyz="0.01" izz="0.01"/></inertial>
  </link>
  <joint name="joint3" type="revolute">
    <parent link="upper_arm_link"/><child link="elbow_link"/>
    <origin xyz="0 0.42 0" rpy="-1.5708 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9" upper="2.9" effort="100" velocity="2"/>
  </joint>
  <link name="forearm_link">
    <inertial><origin xyz="0 0.067 0.034" rpy="0 0 0"/><mass value="2.7"/><inertia ixx="0.03" ixy="0" ixz="0" iyy="0.01" iyz="0.005" izz="0.029"/></inertial>
  </link>
  <joint name="joint4" type="continuous">
    <parent link="elbow_link"/><child link="forearm_link"/>
    <origin xyz="0 0 0" rpy="1.5708 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>
  <link name="wrist1_link">
    <inertial><origin xyz="0.0001 0.021 0.076" rpy="0 0 0.3"/><mass value="1.7"/><inertia ixx="0.02" ixy="0" ixz="0" iyy="0.018" iyz="0.004" izz="0.005"/></inertial>
  </link>
  <joint name="joint5" type="revolute">
    <parent link="forearm_link"/><child link="wrist1_link"/>
    <origin xyz="0 0.4 0" rpy="-1.5708 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9" upper="2.9" effort="100" velocity="2"/>
  </joint>
  <link name="wrist2_link">
    <inertial><origin xyz="0 0.0006 0.0004" rpy="0 0 0"/><mass value="1.8"/><inertia ixx="0.005" ixy="0.0003" ixz="0" iyy="0.0036" iyz="0" izz="0.0047"/></inertial>
  </link>
  <joint name="joint6" type="revolute">
    <parent link="wrist1_link"/><child link="wrist2_link"/>
    <origin xyz="0 0 0" rpy="1.5708 0 0"/>
    <axis xyz="0.6 0 0.8"/>
    <limit lower="-2.0" upper="2.0" effort="100" velocity="2"/>
  </joint>
  <link name="flange_link">
    <inertial><origin xyz="0 0 0.02" rpy="0 0 0"/><mass value="0.3"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
  </link>
  <joint name="joint7" type="revolute">
    <parent link="wrist2_link"/><child link="flange_link"/>
    <origin xyz="0 0.081 0.01" rpy="-1.5708 0.2 0.1"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.0" upper="3.0" effort="100" velocity="2"/>
  </joint>
  <link name="tool"/>
  <joint name="tool_fixed" type="fixed"><parent link="flange_link"/><child link="tool"/><origin xyz="0 0 0.05" rpy="0 0 0.5"/></joint>
</robot>
