"""twm-emu drive-electronics emulation: the driver logic and, later, its rclpy node."""
