<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>twm_joint</name>
  <version>0.1.0</version>
  <description>Robot joints on the emulated motors: the joint bridge twm_joint speaks ros2_control's topic contract (joint_state_topic_hardware_interface/JointStateTopicSystem: JointState commands and states) for a robot file's joints, each on one emulated motor and driver, with the arm's gravity and inertia as the motors' load. Its logic (twm_joint.core) imports no rclpy.</description>
  <maintainer email="twm-emu@example.invalid">twm-emu team</maintainer>
  <license>TBD</license>

  <!-- robot files -->
  <exec_depend>python3-yaml</exec_depend>

  <!-- the rclpy node (twm_joint.node) -->
  <exec_depend>rclpy</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>std_srvs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>twm_msgs</exec_depend>

  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-numpy</test_depend>
  <test_depend>python3-catkin-pkg</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
