"""What commands the robot (no rclpy): the polar control law, its ideal twin, profiles."""
