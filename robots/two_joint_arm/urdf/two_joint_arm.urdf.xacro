<?xml version="1.0"?>
<!-- The example robot of twm-emu: a two-joint arm in the x-z plane (z up), its joints turning about -y so that a
     positive angle lifts the link. Links, masses and limits as in ../robot.yaml (the emulator's side).
     xacro two_joint_arm.urdf.xacro                      the emulated motors (twm up ../robot.yaml) behind
                                                         joint_state_topic_hardware_interface/JointStateTopicSystem
     xacro two_joint_arm.urdf.xacro mock_hardware:=true  ros2_control's mock_components/GenericSystem instead -->
<robot xmlns:xacro="http://www.ros.org/wiki/xacro" name="two_joint_arm">
  <xacro:arg name="mock_hardware" default="false"/>

  <xacro:macro name="rod" params="name length mass radius">
    <link name="${name}">
      <visual>
        <origin xyz="${length / 2} 0 0" rpy="0 ${pi / 2} 0"/>
        <geometry><cylinder length="${length}" radius="${radius}"/></geometry>
      </visual>
      <inertial>
        <origin xyz="${length / 2} 0 0"/>
        <mass value="${mass}"/>
        <inertia ixx="1e-6" ixy="0" ixz="0" iyy="${mass * length * length / 12}" iyz="0" izz="${mass * length * length / 12}"/>
      </inertial>
    </link>
  </xacro:macro>

  <link name="base_link"/>
  <xacro:rod name="upper_arm" length="0.3" mass="0.5" radius="0.02"/>
  <xacro:rod name="forearm" length="0.25" mass="0.25" radius="0.015"/>
  <link name="payload">
    <visual><geometry><sphere radius="0.03"/></geometry></visual>
    <inertial><mass value="0.1"/><inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial>
  </link>

  <!-- effort: about the holding torque through the gear (USR60 ~0.7 N m x 30); velocity: robot.yaml's limit -->
  <joint name="shoulder" type="revolute">
    <parent link="base_link"/>
    <child link="upper_arm"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-1.6" upper="1.6" velocity="0.6" effort="20"/>
  </joint>
  <joint name="elbow" type="revolute">
    <parent link="upper_arm"/>
    <child link="forearm"/>
    <origin xyz="0.3 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-2.4" upper="2.4" velocity="0.6" effort="20"/>
  </joint>
  <joint name="tool" type="fixed">
    <parent link="forearm"/>
    <child link="payload"/>
    <origin xyz="0.25 0 0"/>
  </joint>

  <ros2_control name="two_joint_arm" type="system">
    <hardware>
      <xacro:if value="$(arg mock_hardware)">
        <plugin>mock_components/GenericSystem</plugin>
        <param name="calculate_dynamics">false</param>
      </xacro:if>
      <xacro:unless value="$(arg mock_hardware)">
        <plugin>joint_state_topic_hardware_interface/JointStateTopicSystem</plugin>
        <param name="joint_commands_topic">/robot_joint_commands</param>
        <param name="joint_states_topic">/robot_joint_states</param>
        <!-- send every cycle (a negative threshold): in lockstep each tick of the emulator waits for a command -->
        <param name="trigger_joint_command_threshold">-1</param>
      </xacro:unless>
    </hardware>
    <joint name="shoulder">
      <command_interface name="position"/>
      <state_interface name="position"><param name="initial_value">0.0</param></state_interface>
      <state_interface name="velocity"/>
      <state_interface name="effort"/>
    </joint>
    <joint name="elbow">
      <command_interface name="position"/>
      <state_interface name="position"><param name="initial_value">0.0</param></state_interface>
      <state_interface name="velocity"/>
      <state_interface name="effort"/>
    </joint>
  </ros2_control>
</robot>
