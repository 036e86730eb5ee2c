<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>twm_tools</name>
  <version>0.1.0</version>
  <description>twm-emu tools spanning both nodes: recorder, replay, Rerun conversion, scenarios and the `twm` command line. Kept apart so that neither node package depends on the other or on MCAP/Rerun.</description>
  <maintainer email="twm-emu@example.invalid">twm-emu team</maintainer>
  <license>TBD</license>

  <!-- the nodes that scenarios run -->
  <exec_depend>twm_model</exec_depend>
  <exec_depend>twm_driver_emu</exec_depend>
  <!-- the declared inputs and their one checker -->
  <exec_depend>twm_interface</exec_depend>
  <!-- robot files (twm up) -->
  <exec_depend>twm_joint</exec_depend>

  <!-- ROS -->
  <exec_depend>rclpy</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>ament_index_python</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>builtin_interfaces</exec_depend>
  <exec_depend>twm_msgs</exec_depend>

  <!-- analysis, recording and viewing; the last four are pip-only on most systems -->
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-tqdm</exec_depend>
  <exec_depend>python3-mcap-pip</exec_depend>
  <!-- chunk compression of the bags twm writes (twm_tools.mcap_file) -->
  <exec_depend>python3-zstandard</exec_depend>
  <exec_depend>python3-lz4</exec_depend>
  <exec_depend>python3-mcap-ros2-support-pip</exec_depend>
  <exec_depend>python3-rosbags-pip</exec_depend>
  <exec_depend>python3-rerun-sdk-pip</exec_depend>
  <!-- twm sweep: runs as Dask tasks, results as Parquet/CSV tables -->
  <exec_depend>python3-dask</exec_depend>
  <exec_depend>python3-distributed</exec_depend>
  <exec_depend>python3-pyarrow-pip</exec_depend>

  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-hypothesis</test_depend>
  <test_depend>python3-catkin-pkg</test_depend>
  <test_depend>ament_index_python</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
