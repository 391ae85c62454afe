"""Pioneer P3-DX kinematics: pure core modules (no rclpy) and ROS 2 nodes in ``nodes``."""
