"""The joint bridge without ROS: robot files, the arm's dynamics, the joints, the bridge."""
