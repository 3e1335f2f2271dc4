# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
The tracker's Kalman filter: predict and update every track at once, one column each (numpy).

``tracking.Tracker`` owns the tracks and their rules; this module is the filter under them.
Times in s, lengths in m, speeds in m/s.

**Model.**  Each track is a constant-velocity Kalman filter, state ``(x, y, vx, vy)``,
measurement the centre.  Over ``dt``: ``F = [[I, dt I], [0, I]]``; process noise white
acceleration of spectral density ``q`` (``accel_psd``, m^2/s^3), ``Q = q [[dt^3/3 I,
dt^2/2 I], [dt^2/2 I, dt I]]``; ``H = [I 0]``, ``R = sigma^2 I`` (``measurement_sigma``).
The x and y axes share F, Q, H, R and the initial covariance ``diag(sigma^2, max_speed^2)``,
so the 4x4 covariance stays ``kron(P2, I2)``: one 2x2 block ``P2 = [[p00, p01], [p01, p11]]``
per track is stored (exactly, not an approximation; ``Tracks.covariances`` gives the 4x4).
After every update the velocity is projected onto the disc ``|v| <= max_speed`` (the
tracker's rule 5).
"""

from __future__ import annotations

from typing import Union

import numpy as np

#: A running person; faster "obstacles" in the data are bad motion data (rule 5).
MAX_OBSTACLE_SPEED = 3.0
#: m^2/s^3: a walker's velocity drifts by about sqrt(q * 1 s) = 0.5 m/s in a second; a
#: harder manoeuvre is followed late or leaves the gate (a new, static track: safe).
ACCEL_PSD = 0.25
#: m: the jitter of a scan circle's centre (1 cm lidar noise plus re-cutting of clusters).
MEASUREMENT_SIGMA = 0.03

# The filter's rows of the tracker's float block (one column per track): state, covariance
# block; the tracker's own rows follow from STATE_ROWS.
X, Y, VX, VY, P00, P01, P11 = range(7)
STATE_ROWS = 7


def start(f: np.ndarray, centers: np.ndarray, r2: float, max_speed: float) -> None:
    """Start the (zeroed) columns of f at the centres (n, 2): velocity 0 (unknown), in place."""
    f[X:Y + 1] = centers.T
    f[P00], f[P11] = r2, max_speed ** 2


def mahalanobis2(f: np.ndarray, dt: np.ndarray, centers: np.ndarray, q: float, r2: float
                 ) -> np.ndarray:
    """Return (T, N) squared Mahalanobis distances of centres (N, 2) from f predicted by dt."""
    p00 = f[P00] + dt * (2.0 * f[P01] + dt * f[P11]) + q / 3.0 * dt ** 3
    dx = centers[:, 0] - (f[X] + f[VX] * dt)[:, None]
    dy = centers[:, 1] - (f[Y] + f[VY] * dt)[:, None]
    return (dx * dx + dy * dy) / (p00 + r2)[:, None]


def step(f: np.ndarray, dt: Union[float, np.ndarray], z: np.ndarray, q: float, r2: float,
         max_speed: float) -> None:
    """Predict the columns of f over dt and update them with z (2, n), in place."""
    p01, p11 = f[P01], f[P11]
    a = f[P00] + (2.0 * dt) * p01 + (dt * dt) * p11 + q / 3.0 * dt * dt * dt  # F P F^T + Q
    b = p01 + dt * p11 + 0.5 * q * dt * dt
    c = p11 + q * dt
    inverse = 1.0 / (a + r2)                                         # 1 / S
    k0, k1 = a * inverse, b * inverse                                # K = P H^T / S
    position, velocity = f[X:Y + 1], f[VX:VY + 1]
    position += velocity * dt
    innovation = z - position
    position += k0 * innovation
    velocity += k1 * innovation
    f[P00], f[P01], f[P11] = k0 * r2, k1 * r2, np.maximum(c - k1 * b, 0.0)  # (I - K H) P
    speed = np.hypot(velocity[0], velocity[1])
    fast = speed > max_speed                                         # rule 5
    if np.count_nonzero(fast):
        velocity[:, fast] *= max_speed / speed[fast]


def covariances(f: np.ndarray) -> np.ndarray:
    """Return the (T, 4, 4) covariances of (x, y, vx, vy): ``kron(P2, I2)`` per column."""
    block = np.stack([np.stack([f[P00], f[P01]], -1), np.stack([f[P01], f[P11]], -1)], -2)
    return np.kron(block, np.eye(2))
