"""The Qt windows (PyQt5; no rclpy): the speed window, display probing."""
