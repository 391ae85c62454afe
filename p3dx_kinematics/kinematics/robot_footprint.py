"""
The P3-DX drawn from above: chassis, wheels and a nose, as polygons in frame I (no matplotlib).

The chassis is the simulator's box (``P3DX_CHASSIS_LENGTH_M`` x ``P3DX_CHASSIS_WIDTH_M``)
centred on P, the point midway between the wheels; the wheels sit at y_R = +-l with
length 2r; the nose is a triangle in the front half that shows the heading. Each polygon
is an (N, 2) array of [x, y] corners in metres, frame I, for a pose [x, y, theta].
"""

import math

import numpy as np
from p3dx_kinematics.kinematics.robot_geometry import (
    DifferentialDriveGeometry, P3DX_CHASSIS_LENGTH_M, P3DX_CHASSIS_WIDTH_M)

WHEEL_WIDTH_M = 0.047


def _box(length_m, width_m, centre_y_m=0.0):
    half_l, half_w = length_m / 2.0, width_m / 2.0
    return np.array([[half_l, centre_y_m + half_w], [-half_l, centre_y_m + half_w],
                     [-half_l, centre_y_m - half_w], [half_l, centre_y_m - half_w]])


def footprint_in_robot_frame(geometry=None, chassis_length_m=P3DX_CHASSIS_LENGTH_M,
                             chassis_width_m=P3DX_CHASSIS_WIDTH_M):
    """Return ``{'chassis', 'left_wheel', 'right_wheel', 'nose'}`` polygons in frame R."""
    geometry = geometry or DifferentialDriveGeometry()
    wheel_length = 2.0 * geometry.wheel_radius_m
    half_track = geometry.half_separation_m
    half_l, half_w = chassis_length_m / 2.0, chassis_width_m / 2.0
    return {
        'chassis': _box(chassis_length_m, chassis_width_m),
        'left_wheel': _box(wheel_length, WHEEL_WIDTH_M, half_track),
        'right_wheel': _box(wheel_length, WHEEL_WIDTH_M, -half_track),
        'nose': np.array([[0.9 * half_l, 0.0], [0.3 * half_l, 0.5 * half_w],
                          [0.3 * half_l, -0.5 * half_w]]),
    }


def place(polygons, pose):
    """Return ``polygons`` (frame R) moved to ``pose`` [x, y, theta] (frame I)."""
    x, y, theta = (float(value) for value in pose)
    c, s = math.cos(theta), math.sin(theta)
    rotation = np.array([[c, -s], [s, c]])
    return {name: corners @ rotation.T + (x, y) for name, corners in polygons.items()}
