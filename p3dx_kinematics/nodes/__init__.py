"""ROS 2 shells: thin nodes that wire the pure core modules to topics, parameters and timers."""
