# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
A robot base that drives as a real one does: commands held, late or lost; odometry late.

The ideal SimulatedPlant (robot/plant.py) moves by each command for exactly one period from
the pose the planner saw.  A real base does not: it drives the newest cmd_vel it received
until the next one arrives, and its odometry reaches the planner after a delay.
``HeldCommandBase`` does that, exactly (robot/plant.predict between events), with the rules:

- **commands**: each command sent at time t arrives at t (on time), at t + period (one
  period late, probability ``late``) or never (lost, probability ``lost``), drawn per command
  from a seeded generator.  The base drives the newest command received (by the order they
  were sent: a late command that arrives with or after a newer one is dropped) and holds it
  until the next one arrives, at most ``hold_periods`` periods after it was sent: then its
  watchdog stops it (the cmd_vel timeout of a real base).  So every command drives the
  robot for at most hold_periods periods from its sending, starting up to a period late.
- **odometry**: the true pose is sampled every 1 / ``odometry_rate`` s (50 Hz; the samples'
  phase is ``odometry_phase``) and each sample reaches the planner ``odometry_latency`` s
  later (transport): at time t the newest odometry is the newest sample s <= t - latency,
  stamped s, so the planner's pose is up to 1 / rate + latency old.
- **the truth**: the pose at any past time (``pose_at``), and the positions along the motion
  every at most SUBSTEP s (``positions``): the body's clearance is measured along the
  motion, not only at the ticks.

Default delays: LATE and LOST, a base on a loaded network; the planner's safety check must
keep the body off every real shape with them (test/test_real_base.py).
"""

from __future__ import annotations

import bisect
import math
from typing import List, Optional, Tuple

import numpy as np

from ..robot.plant import BodyTwist, Pose2D, predict, STOP

#: A real base's odometry rate (Hz) and its transport delay (s).
ODOMETRY_RATE = 50.0
ODOMETRY_LATENCY = 0.005
#: The odometry samples' phase (s): not in step with the control ticks.
ODOMETRY_PHASE = 0.007
#: A command is held at most this many control periods after it was sent (the watchdog).
HOLD_PERIODS = 2.0
#: Per command: the probability that it arrives a period late, or never.
LATE, LOST = 0.3, 0.2
#: The truth is recorded every at most this long (s): 3 mm apart at 1.5 m/s.
SUBSTEP = 0.002


class HeldCommandBase:
    """A base that holds late or lost commands, and whose odometry is late (module's rules)."""

    def __init__(self, pose: Pose2D, period: float, seed: int = 0,
                 hold_periods: float = HOLD_PERIODS, late: Optional[float] = None,
                 lost: Optional[float] = None,
                 odometry_rate: float = ODOMETRY_RATE,
                 odometry_latency: float = ODOMETRY_LATENCY,
                 odometry_phase: float = ODOMETRY_PHASE) -> None:
        """Place the base at ``pose`` at rest at time 0; ``period``: the control period (s)."""
        late = LATE if late is None else late
        lost = LOST if lost is None else lost
        if not 0.0 <= late + lost <= 1.0:
            raise ValueError(f'late + lost must be a probability, got {late} + {lost}')
        self.period, self.hold = float(period), float(hold_periods) * float(period)
        self._fates = (1.0 - late - lost, late, lost)
        self._rng = np.random.default_rng(seed)
        self._odometry_period = 1.0 / float(odometry_rate)
        self._latency, self._phase = float(odometry_latency), float(odometry_phase)
        self.time, self.pose = 0.0, pose
        self._command, self._sent, self._index = STOP, -math.inf, -1
        self._sends = 0
        self._pending: List[Tuple[float, int, float, BodyTwist]] = []
        # the truth: motion segments (start time, start pose, twist), positions
        self._starts: List[float] = [0.0]
        self._segments: List[Tuple[Pose2D, BodyTwist]] = [(pose, STOP)]
        self._positions: List[np.ndarray] = [np.array([[pose.x, pose.y]])]
        self.late_commands = self.lost_commands = self.watchdog_stops = 0

    # ----------------------------------------------------------------- the planner's side
    def send(self, twist: BodyTwist, now: float) -> None:
        """Send a command at time ``now`` (after ``advance(now)``): on time, late or lost."""
        index, self._sends = self._sends, self._sends + 1
        fate = int(self._rng.choice(3, p=self._fates))
        if fate == 2:
            self.lost_commands += 1
            return
        if fate == 1:
            self.late_commands += 1
        self._pending.append((now + fate * self.period, index, now, twist))

    def odometry(self, now: float) -> Tuple[Pose2D, float]:
        """Return the newest odometry at ``now``: (the true pose at its stamp, the stamp)."""
        newest = now - self._latency
        count = math.floor((newest - self._phase) / self._odometry_period + 1e-9)
        stamp = max(0.0, self._phase + count * self._odometry_period)
        return self.pose_at(stamp), stamp

    # ----------------------------------------------------------------- the motion
    def advance(self, until: float) -> Pose2D:
        """Drive until time ``until`` (the module's rules); return the true pose then."""
        while True:
            events = [arrival for arrival, *_ in self._pending if arrival <= until]
            if self._command != STOP:
                events.append(max(self.time, self._sent + self.hold))
            moment = min([e for e in events if e <= until], default=until)
            self._drive(moment)
            self._arrive(moment)
            if moment >= until and not any(a <= until for a, *_ in self._pending):
                return self.pose

    def _arrive(self, moment: float) -> None:
        """Take the commands that arrived by ``moment``, then the watchdog's stop."""
        arrived = sorted((p for p in self._pending if p[0] <= moment), key=lambda p: p[1])
        self._pending = [p for p in self._pending if p[0] > moment]
        command = self._command
        for _, index, sent, twist in arrived:
            if index > self._index:
                command, self._sent, self._index = twist, sent, index
        if command != STOP and moment >= self._sent + self.hold:
            command = STOP
            self.watchdog_stops += 1
        if command != self._command:
            self._command = command
            self._starts.append(self.time)
            self._segments.append((self.pose, command))

    def _drive(self, moment: float) -> None:
        """Move at the command in force from self.time to ``moment``, recording the truth."""
        duration = moment - self.time
        if duration <= 0.0:
            return
        start, twist = self._segments[-1]
        begun = self._starts[-1]
        if twist != STOP:
            count = max(1, math.ceil(duration / SUBSTEP))
            times = self.time - begun + duration * np.arange(1, count + 1) / count
            self._positions.append(np.array([predict(start, twist, t).position
                                             for t in times]))
        self.time = moment
        self.pose = predict(start, twist, moment - begun)

    # ----------------------------------------------------------------- the truth
    def pose_at(self, time: float) -> Pose2D:
        """Return the true pose at a past ``time`` (s), at most self.time."""
        time = min(time, self.time)
        i = max(0, bisect.bisect_right(self._starts, time) - 1)
        start, twist = self._segments[i]
        return predict(start, twist, time - self._starts[i])

    def positions(self) -> np.ndarray:
        """Return the (N, 2) true positions along the motion so far (every SUBSTEP s at most)."""
        return np.concatenate(self._positions)


def stop_and_coast(base: Optional[HeldCommandBase], now: float) -> None:
    """Send the final stop at ``now`` and drive on for as long as the base may hold (truth)."""
    if base is not None:
        base.send(STOP, now)
        base.advance(now + base.hold + base.period)


def drive_rollout(rollout, base: HeldCommandBase, max_ticks: int):
    """
    Loop ``rollout`` (robot/rollout.py) on ``base`` as the node does on a real robot.

    Each tick at k period: the base drives until then, the rollout steps from the newest
    odometry with its age (now - stamp), its command is sent.  Return the last Tick (the
    final stop sent and coasted: ``stop_and_coast``).
    """
    tick, now = None, 0.0
    for index in range(max_ticks):
        now = index * base.period
        base.advance(now)
        pose, stamp = base.odometry(now)
        tick = rollout.step(pose, now - stamp)
        if tick.state.final:
            break
        base.send(tick.twist, now)
    stop_and_coast(base, now)
    return tick
