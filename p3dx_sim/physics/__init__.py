"""The P3-DX physics (no rclpy): pymunk body, tyres, motors, ramps, URDF."""
