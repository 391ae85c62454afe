"""The figures of a run (matplotlib, Agg; no rclpy)."""
