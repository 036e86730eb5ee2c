cmake_minimum_required(VERSION 3.16)
project(twm_msgs)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(std_msgs REQUIRED)

# Every file in msg/ and srv/ must be listed here (tests/test_twm_msgs.py checks it).
rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/DriveCommand.msg"
  "msg/DriverCommand.msg"
  "msg/DriverStatus.msg"
  "msg/ElectricalFeedback.msg"
  "msg/MotorState.msg"
  "msg/ShaftLoad.msg"
  "srv/InjectFault.srv"
  "srv/Reset.srv"
  "srv/SetLoad.srv"
  DEPENDENCIES std_msgs
)

ament_export_dependencies(rosidl_default_runtime)
ament_package()
