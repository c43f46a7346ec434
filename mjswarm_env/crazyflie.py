"""Physical constants of the Crazyflie 2.1 and its rotor mixing (one place, SI units).

Frames: body x forward, y left, z up (FLU); world z up. Rotors in the firmware's order
M1..M4 = front-right, back-right, back-left, front-left; M1 and M3 spin counter-clockwise
seen from above, M2 and M4 clockwise. A rotor spinning CCW pushes the airframe CW, so its
reaction torque about body z is negative.

Inertia: QuadSwarm's values (the paper's own simulator) rather than the firmware's Förster
identification, so that policies see the dynamics the paper trained on.
"""
from __future__ import annotations

import numpy as np

GRAVITY = 9.81                                   # m/s^2
MASS = 0.028                                     # kg
INERTIA = (1.367e-5, 1.436e-5, 2.656e-5)         # kg m^2, principal, body frame
ARM_XY = 0.0325                                  # m, |x| = |y| of each rotor hub
ARM = float(np.hypot(ARM_XY, ARM_XY))            # m, hub to centre (0.046)
THRUST_TO_WEIGHT = 1.9
MAX_ROTOR_THRUST = THRUST_TO_WEIGHT * MASS * GRAVITY / 4.0   # N per rotor (0.1305)
HOVER_COMMAND = 1.0 / THRUST_TO_WEIGHT           # normalised command that hovers (0.526)
YAW_TORQUE_COEF = 0.006                          # m: reaction torque = coef * thrust
MOTOR_TIME_CONSTANT = 0.0375                     # s, first-order lag (settles in ~0.15 s)
COLLISION_RADIUS = 0.05                          # m, radius of the collision disc
COLLISION_HALF_HEIGHT = 0.015                    # m

# Ornstein-Uhlenbeck thrust noise (multiplicative, per rotor, per physics step).
THRUST_NOISE_THETA = 0.15
THRUST_NOISE_SIGMA = 0.01
# Own-state sensor noise standard deviations.
SENSOR_NOISE_POS = 0.005                         # m
SENSOR_NOISE_VEL = 0.01                          # m/s
SENSOR_NOISE_GYRO = 0.000175                     # rad/s

#: rotor hub positions [4, 2] (x, y) in the body frame, order M1..M4.
ROTOR_XY = ARM_XY * np.array([[1.0, -1.0], [-1.0, -1.0], [-1.0, 1.0], [1.0, 1.0]])
#: reaction-torque sign per rotor: -1 for CCW (M1, M3), +1 for CW (M2, M4).
ROTOR_YAW_SIGN = np.array([-1.0, 1.0, -1.0, 1.0])

#: MIXER @ rotor_thrusts[4] = (collective thrust N, roll, pitch, yaw torque N m), body frame.
MIXER = np.stack([
    np.ones(4),
    ROTOR_XY[:, 1],                   # tau_x = sum(y_i T_i)
    -ROTOR_XY[:, 0],                  # tau_y = -sum(x_i T_i)
    YAW_TORQUE_COEF * ROTOR_YAW_SIGN,
])
