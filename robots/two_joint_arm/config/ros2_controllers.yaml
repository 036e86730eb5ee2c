# ros2_control controllers of the example arm (a full ROS 2 install: ros2_control, ros2_controllers and, for
# the emulator, topic_based_hardware_interfaces). 100 Hz: the emulated motors' tick.
controller_manager:
  ros__parameters:
    update_rate: 100

joint_state_broadcaster:
  ros__parameters:
    type: joint_state_broadcaster/JointStateBroadcaster

joint_trajectory_controller:
  ros__parameters:
    type: joint_trajectory_controller/JointTrajectoryController
    joints: [shoulder, elbow]
    command_interfaces: [position]
    state_interfaces: [position, velocity]
    allow_partial_joints_goal: false
    # an ultrasonic joint lags at start (the driver's start-up sweep) and stops by friction within its
    # position loop's tolerance (robot.yaml): tolerances to match
    constraints:
      stopped_velocity_tolerance: 0.01
      goal_time: 1.0
      shoulder: {trajectory: 0.2, goal: 0.01}
      elbow: {trajectory: 0.2, goal: 0.01}
