"""Keyboard driving (no rclpy): key decoding, keys to twists, the terminal screen."""
