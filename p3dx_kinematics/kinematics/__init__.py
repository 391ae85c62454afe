"""Kinematics of the P3-DX (no rclpy): SE(2) arcs, the wheel model, geometry, point 1."""
