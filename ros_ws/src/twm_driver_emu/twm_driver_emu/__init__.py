"""twm-emu drive-electronics emulation: the driver logic (twm_driver_emu.driver) and its rclpy node."""
