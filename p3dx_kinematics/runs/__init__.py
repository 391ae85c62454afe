"""A run on disk (no rclpy): recording, one folder per run, the files, reading them back."""
