# Assignment point 1 as a pose_calculator problem file:
#   pose_calculator --problem point1_assignment.yaml --method both
# Frames: R = robot frame [x_dot_R, y_dot_R, theta_dot], I = global frame
# [x_dot_I, y_dot_I, theta_dot]; m/s, m/s, rad/s; durations in s.
# Numbers may be written as expressions in pi (pi/4, -pi).
initial_pose: [1, -2, -pi]
motions:
  - {frame: R, velocity: [-0.5, 1.5, pi/4], duration: 1.5}
  - {frame: R, velocity: [0, 2, -pi/4], duration: 2}
  - {frame: I, velocity: [2, 2, 0], duration: 3}
