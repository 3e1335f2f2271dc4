# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
The robot's recent poses, to place a scan at the pose it was taken from (the stamp rule).

The history keeps the last HISTORY (time, pose) pairs, times increasing: the odometry poses at
their stamps, or the simulated robot's pose at every tick.  ``pose_at`` interpolates between
two kept poses p0 (time t0) and p1 (t1), u = (t - t0) / (t1 - t0):
x = x0 + u (x1 - x0), y likewise, yaw = yaw0 + u wrap(yaw1 - yaw0) (the shorter arc).

The stamp rule: a pose is given only for a time the history knows,
oldest - STAMP_TOLERANCE <= t <= now + STAMP_TOLERANCE: between two kept poses, interpolated;
after the newest, the robot's pose now (a newer one would be in the history); up to the
tolerance before the oldest, the oldest.  Any other time raises StampError naming the offset.
Without the rule a scan stamped by another clock (time since boot, an unsynced computer)
would be placed at a pose seconds old, metres from where it was taken, and the safety check,
which uses the same points, would let the robot drive through the real obstacle.

Times go forward: a time before the newest by more than STAMP_TOLERANCE (the clock jumped
back: a simulation restarted) starts a new history; by less (a message reordered in
transport), the pose is dropped (the newer one is kept).
"""

from __future__ import annotations

import collections

import numpy as np

from ..config.numbers import number
from ..robot.plant import Pose2D, wrap_angle

#: Poses kept (at 20 Hz, the last 25 s; at 1 kHz, the last 0.5 s).
HISTORY = 500
#: A time up to this far (s) outside what is known is still placed (at the oldest pose, or at
#: the robot's pose now): clock jitter between two synced computers, a driver's stamping delay.
#: At 1 m/s it moves a scan by 0.05 m, the margin the planner keeps from scan circles.
STAMP_TOLERANCE = 0.05


class StampError(ValueError):
    """A time for which the history knows no pose; the text names the offset."""


class PoseHistory:
    """The last HISTORY (time, pose) pairs, and the pose at a time the stamp rule accepts."""

    def __init__(self, size: int = HISTORY) -> None:
        """Start empty, keeping at most ``size`` poses."""
        self._times: collections.deque = collections.deque(maxlen=size)
        self._poses: collections.deque = collections.deque(maxlen=size)

    def __len__(self) -> int:
        """Return the number of poses kept."""
        return len(self._times)

    def clear(self) -> None:
        """Forget every pose (the next one starts the history)."""
        self._times.clear()
        self._poses.clear()

    def add(self, time: float, pose: Pose2D) -> None:
        """Keep ``pose`` at ``time`` (s) by the rules of the module (times go forward)."""
        if self._times and time < self._times[-1]:
            if self._times[-1] - time <= STAMP_TOLERANCE:
                return  # reordered in transport: the newer pose is already kept
            self.clear()  # the clock jumped back
        self._times.append(float(time))
        self._poses.append(pose)

    def pose_at(self, time: float, now: float, current: Pose2D) -> Pose2D:
        """
        Return the pose at ``time`` (s) by the stamp rule; ``current`` is the pose at ``now``.

        Raise StampError for a time in the future or before the history (or no history).
        """
        if time > now + STAMP_TOLERANCE:
            raise StampError(f'stamped {number(time - now)} s after now (the future)')
        if not self._times:
            raise StampError(f'stamped {number(now - time)} s before now, and no pose is '
                             'kept yet')
        oldest, newest = self._times[0], self._times[-1]
        if time < oldest - STAMP_TOLERANCE:
            raise StampError(f'stamped {number(now - time)} s before now, before the pose '
                             f'history (its oldest pose: {number(now - oldest)} s before now)')
        if time >= newest:
            return current
        if time <= oldest:
            return self._poses[0]
        times = np.fromiter(self._times, float, len(self._times))
        i = int(np.searchsorted(times, time, side='right')) - 1
        t0, t1 = times[i], times[i + 1]
        p0, p1 = self._poses[i], self._poses[i + 1]
        u = (time - t0) / (t1 - t0) if t1 > t0 else 1.0
        return Pose2D(p0.x + u * (p1.x - p0.x), p0.y + u * (p1.y - p0.y),
                      p0.yaw + u * wrap_angle(p1.yaw - p0.yaw))
