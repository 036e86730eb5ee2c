<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>twm_driver_emu</name>
  <version>0.1.0</version>
  <description>Emulated Shinsei-style drive electronics for the USR60 model: the pure driver logic (twm_driver_emu.driver, no rclpy) and the rclpy node around it (twm_driver_emu.node).</description>
  <maintainer email="twm-emu@example.invalid">twm-emu team</maintainer>
  <license>TBD</license>

  <!-- driver logic (its codes are read from twm_msgs' interface files, found through the ament index) -->
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>ament_index_python</exec_depend>

  <!-- the rclpy node (twm_driver_emu.node) -->
  <exec_depend>rclpy</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>twm_msgs</exec_depend>
  <!-- the declared inputs and their one checker -->
  <exec_depend>twm_interface</exec_depend>

  <test_depend>python3-pytest</test_depend>
  <test_depend>rosgraph_msgs</test_depend>
  <test_depend>python3-catkin-pkg</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
