<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>twm_model</name>
  <version>0.1.0</version>
  <description>Emulated Shinsei USR60 piezoelectric traveling-wave ultrasonic motor: the numpy/scipy physics core (twm_model.physics, no rclpy) and, in a later issue, the rclpy node around it.</description>
  <maintainer email="twm-emu@example.invalid">twm-emu team</maintainer>
  <license>TBD</license>

  <!-- physics core -->
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <!-- figures of the model (twm_model.physics.plots; imported lazily) -->
  <exec_depend>python3-matplotlib</exec_depend>
  <!-- optional accelerator (twm_model.physics.jit falls back to plain Python without it); pip-only on most systems -->
  <exec_depend>python3-numba</exec_depend>
  <exec_depend>python3-tqdm</exec_depend>

  <!-- the rclpy node (twm_model.node) -->
  <exec_depend>rclpy</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>builtin_interfaces</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>twm_msgs</exec_depend>
  <!-- the declared inputs and their one checker -->
  <exec_depend>twm_interface</exec_depend>

  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-hypothesis</test_depend>
  <test_depend>python3-catkin-pkg</test_depend>
  <test_depend>ament_index_python</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
