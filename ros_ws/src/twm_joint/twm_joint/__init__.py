"""twm-emu robot joints: a robot's joints on emulated motors behind ros2_control's topic contract (the logic in
twm_joint.core, no rclpy) and the rclpy node twm_joint."""
