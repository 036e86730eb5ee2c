"""twm-emu motor model: the physics core (twm_model.physics) and, later, its rclpy node."""
