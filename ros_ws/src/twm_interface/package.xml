<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>twm_interface</name>
  <version>0.1.0</version>
  <description>How twm-emu declares and checks its inputs: a field with its type, SI unit and allowed range, the one checker every node, service, parameter and scenario file uses (refusals name field, value and range, with a did-you-mean for unknown names), exact counts of taken, refused and lost messages, and deterministic (zero-padded) CDR serialisation. Pure Python: no rclpy, no message packages.</description>
  <maintainer email="twm-emu@example.invalid">twm-emu team</maintainer>
  <license>TBD</license>

  <exec_depend>ament_index_python</exec_depend>

  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-hypothesis</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
