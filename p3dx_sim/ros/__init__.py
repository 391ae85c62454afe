"""The simulator's ROS 2 shell: the p3dx_sim node, its TF, one simulator per domain."""
