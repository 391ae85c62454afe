"""Geometry and limits of a differential-drive robot; defaults are the Pioneer P3-DX."""

from dataclasses import dataclass
import math

from p3dx_kinematics.errors import InputError

P3DX_WHEEL_RADIUS_M = 0.0975
P3DX_WHEEL_SEPARATION_M = 0.33
P3DX_MAX_WHEEL_SPEED_RAD_S = 12.3
# The P3-DX body seen from above, centred on P (the simulator's chassis and the plots' robot).
P3DX_CHASSIS_LENGTH_M = 0.455
P3DX_CHASSIS_WIDTH_M = 0.381


@dataclass(frozen=True)
class DifferentialDriveGeometry:
    """
    Wheel radius r [m], wheel separation 2*l [m] and the motor speed limit [rad/s].

    The defaults are the P3-DX of the CoppeliaSim/Webots model (r = 0.0975 m,
    2l = 0.33 m, 12.3 rad/s, about 1.2 m/s at the wheel). The seed used l = 0.17275 m
    from the P3-DX manual; pass ``wheel_separation_m=0.3455`` to reproduce it.
    """

    wheel_radius_m: float = P3DX_WHEEL_RADIUS_M
    wheel_separation_m: float = P3DX_WHEEL_SEPARATION_M
    max_wheel_speed_rad_s: float = P3DX_MAX_WHEEL_SPEED_RAD_S

    def __post_init__(self):
        """Refuse non-finite or non-positive values: they would make the model meaningless."""
        for name in ('wheel_radius_m', 'wheel_separation_m', 'max_wheel_speed_rad_s'):
            value = getattr(self, name)
            if not isinstance(value, (int, float)) or not math.isfinite(value) or value <= 0.0:
                raise InputError(f'{name} must be a finite number > 0, got {value!r}')

    @property
    def half_separation_m(self):
        """Return l [m], the distance from P to each wheel's contact point."""
        return self.wheel_separation_m / 2.0

    @property
    def max_linear_speed_m_s(self):
        """Return the top forward speed [m/s], both wheels at their limit."""
        return self.wheel_radius_m * self.max_wheel_speed_rad_s
