# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
The static safety check (rule 5 of rollout.py): a command is sent only if its motions are clear.

A real base holds a command until the next one arrives, which may come late (up to hold - 1
periods) or be lost (the base then holds this one, at most hold = safety.command_hold_periods
periods after it was sent), and the pose the command is planned from (odometry) is already
``age`` seconds old (the node passes it; a simulated robot's is 0).  So the check covers the
horizon T = hold x period + age from the pose, against the real free space
(world/free_space.py), for the motions that the base may really drive (plant.sweep: the
unicycle's arc, not the holonomic direction): this command over T; and, for each command sent
lately that the base may still drive while this one is on its way (the lead: at most
T / period of them), the lead over a lag L (the age, or the age plus a late arrival's
hold - 1 periods), then this command over T - L.

The margin rule.  Points along those motions, at most m apart (at most MAX_SWEEP_POINTS a
motion, then farther: m grows to half their spacing), must all have a clearance (robot radius
included) above the margin m = safety.margin x min(1, |v| / max_speed): the clearance is
1-Lipschitz, so the swept motions keep more than m / 2 > 0 between the points.  The margin
covers what the motions leave out (odometry noise, a lag driven by two leads in turn); it
shrinks with the speed (a slow robot's motions are nearly exact), so that a robot that was
shortened may still creep up to a plan that hugs an obstacle (the navigation function's
descent at a large k), instead of stopping short of it.  A pose whose clearance exceeds the
margin plus the fastest motion's length skips the points.

The shortening rule.  A command that fails is halved in translation (up to MAX_STEP_HALVINGS
times, as the planner's own step) and finally dropped; turning in place is always allowed.

The contact rule.  A robot that is already within the margin (in contact, or brought closer
by what the margin covers) may only move to a larger clearance, never closer on the way, by
this command's motion alone (the leads are already driven).

safety.margin 0 checks the end points alone: with 1 hold period, the paper's one-period
end-point check (the paper_*.yaml files), which the holonomic planner's own safe step already
makes in plan_path's world (the check is skipped there: ``guarded`` False).
"""

from __future__ import annotations

import collections
import math

import numpy as np

from .plant import BodyTwist, Pose2D, predict, sweep
from ..config.planner_config import PlannerConfig
from ..planner.hybrid import MAX_STEP_HALVINGS, SAFE_MARGIN

#: The check's points along the swept motion are at most safety.margin apart (so that the
#: margin also covers the clearance between two points), and at most this many (a bound on
#: the work of one check: 128 points cover 2.5 m at the default 0.02 m).
MAX_SWEEP_POINTS = 128
#: Commands kept for the check's lead motions: the leads are the last T / period commands
#: sent, at most this many (2 hold periods and 6 periods of odometry age; older leads of a
#: staler pose are left to the margin).
SENT_KEPT = 8


class StaticCheck:
    """The static safety check of one rollout: the rule, and the commands sent lately."""

    def __init__(self) -> None:
        """Start with no command sent (configure() sets the rule's parameters)."""
        #: The commands sent lately (newest last): a real base may still drive one of them.
        self._sent: collections.deque = collections.deque(maxlen=SENT_KEPT)
        self._age = 0.0

    def configure(self, config: PlannerConfig, free_space, guarded: bool) -> None:
        """
        Check against ``free_space`` with ``config``'s horizon and margin.

        ``guarded`` False: every command passes (plan_path's holonomic planner already made
        the paper's one-period end-point check in its own world).
        """
        self.config, self.free_space, self._guarded = config, free_space, guarded
        self._period = config.period
        self._hold = config.safety_command_hold_periods * config.period
        self._margin = config.safety_margin

    def record(self, twist: BodyTwist) -> None:
        """Note a command sent (the stop too): the base may drive it over the next horizon."""
        self._sent.append(twist)

    def horizon(self, age: float) -> float:
        """Return T (s): how long a command sent now may be driven (hold periods + age)."""
        return self._hold + max(0.0, float(age))

    def passes(self, pose: Pose2D, twist: BodyTwist, age: float) -> bool:
        """Return whether ``twist``'s motions from ``pose`` are clear as they are (the rules)."""
        self._age = max(0.0, float(age))
        return self._shortened(pose, twist, halvings=0) == twist

    def guard(self, pose: Pose2D, twist: BodyTwist, age: float) -> BodyTwist:
        """Return ``twist``, shortened until its motions from ``pose`` are clear (the rules)."""
        self._age = max(0.0, float(age))
        return self._shortened(pose, twist)

    def _shortened(self, pose: Pose2D, twist: BodyTwist,
                   halvings: int = MAX_STEP_HALVINGS) -> BodyTwist:
        """Halve the command (at most ``halvings`` times) until its motions are clear."""
        vx, vy, w = twist.linear_x, twist.linear_y, twist.angular_z
        if (vx == 0.0 and vy == 0.0) or not self._guarded:
            return twist
        horizon = self._hold + self._age
        leads = self._leads()
        fastest = max([math.hypot(vx, vy)]
                      + [math.hypot(u.linear_x, u.linear_y) for u in leads])
        here = self.free_space.clearance(pose.x, pose.y)
        if here > self._margin + SAFE_MARGIN * fastest * horizon:
            return twist
        for _ in range(halvings + 1):
            if self._swept_clear(pose, twist, leads, here):
                return twist
            vx, vy = 0.5 * vx, 0.5 * vy
            twist = BodyTwist(vx, vy, w)
        return BodyTwist(0.0, 0.0, w)

    def _leads(self) -> list:
        """Return the recent commands that a base may still drive during the lag."""
        count = int(math.ceil((self._hold + self._age) / self._period))
        leads = []
        for command in list(self._sent)[-count:]:
            moving = command.linear_x != 0.0 or command.linear_y != 0.0
            if moving and command not in leads:
                leads.append(command)
        return leads

    def _swept_clear(self, pose: Pose2D, twist: BodyTwist, leads: list,
                     here: float) -> bool:
        """
        Return whether ``twist``'s motions over the horizon from ``pose`` pass.

        The motions: the command from the pose over T; and for each lead command u (sent
        lately, which the base may still drive until this command arrives) and each lag L
        (the odometry's age a, or a plus a late arrival's (hold - 1) periods): u for L, then
        this command for T - L.
        """
        speed = math.hypot(twist.linear_x, twist.linear_y)
        horizon = self._hold + self._age
        margin = self._margin * min(1.0, speed / self.config.max_speed)
        paths = [(None, 0.0)]
        if here > margin:  # within the margin already: only this command's motion counts
            late = self._hold - self._period
            paths += [(lead, lag) for lead in leads if lead != twist
                      for lag in sorted({self._age, self._age + late}) if lag > 0.0]
        points = []
        for lead, lag in paths:
            start = pose
            if lead is not None:
                length = math.hypot(lead.linear_x, lead.linear_y) * lag
                points.append(self._sweep_points(pose, lead, lag, length, margin))
                start = predict(pose, lead, lag)
            points.append(self._sweep_points(start, twist, horizon - lag,
                                             speed * (horizon - lag), margin))
        spacing = max(spacing for _, spacing in points)
        points = np.concatenate([chunk for chunk, _ in points])
        batch = getattr(self.free_space, 'clearances', None)
        clearances = batch(points) if batch is not None else np.array(
            [self.free_space.clearance(x, y) for x, y in points])
        if here > margin:
            return bool(clearances.min() > max(margin, 0.5 * spacing) if margin > 0.0
                        else clearances.min() > 0.0)
        # within the margin already: only to a larger clearance, never closer on the way
        return bool(clearances.min() >= here and clearances[-1] > here)

    @staticmethod
    def _sweep_points(pose: Pose2D, twist: BodyTwist, duration: float, length: float,
                      margin: float) -> tuple:
        """Return (the points along the motion, at most ``margin`` apart, their spacing)."""
        if margin > 0.0:
            gaps = min(MAX_SWEEP_POINTS, max(1, math.ceil(length / margin)))
        else:
            gaps = 1  # the end point alone
        return sweep(pose, twist, duration, gaps + 1)[1:], length / gaps
