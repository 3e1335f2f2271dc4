# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
The plan's head: the planner's steps kept as points ahead of the robot, which the robot passes.

The planner plans in steps of ``step_length`` metres, a geometric resolution; the robot drives
``max_speed / control_rate`` metres a period.  The two are independent, so the planner's
decisions (its trap and stall windows count its own steps) are the same at any speed and rate:
the same world scaled in time gives the same plan.  The rules:

- the head rule: the planner steps from the head (the last planned point), never from the
  robot, while the plan still ahead of the robot is shorter than the lookahead (m); with
  ``whole_steps`` (the holonomic drive) only while one more whole step still fits in the
  lookahead, or when no point is left, so that a robot that drives one step a period
  lands on every planned point (the paper's point robot, step for step).  At most
  MAX_STEPS_PER_TICK steps a period, so the cost of a tick is bounded whatever the speed;
- the passing rule: a planned point is passed when the robot is within ``catch`` (m) of it
  or of a later point, or beyond it towards the next point;
- the anchor rule: at the start, after a teleport, and whenever the drive could not follow
  the plan (the caller decides), the points are forgotten and the head starts at the robot.
"""

from __future__ import annotations

import collections
import math
from typing import Optional, Tuple

from ..config.enums import State

#: The most planner steps one control period may take (bounded cost per tick): at the
#: default step of 0.05 m enough for 3.2 m a period (64 m/s at 20 Hz).
MAX_STEPS_PER_TICK = 64

#: The plan ahead counts as long enough within this much (m) of the lookahead: the lengths
#: of full steps carry rounding errors, and one full step must satisfy a lookahead of one.
LENGTH_TOLERANCE = 1e-9


class PlanHead:
    """The points the planner has planned and the robot has not passed yet."""

    def __init__(self, planner) -> None:
        """Follow ``planner`` (a HybridPlanner); the head starts at the robot (anchor)."""
        self.planner = planner
        self.points: collections.deque = collections.deque()
        self.head: Optional[Tuple[float, float]] = None
        self.status: State = planner.status

    def anchor(self, position: Optional[tuple] = None) -> None:
        """Forget the planned points; the next step starts at ``position`` (None: the robot)."""
        self.points.clear()
        self.head = None if position is None else (float(position[0]), float(position[1]))

    def pass_points(self, position: tuple, catch: float) -> int:
        """
        Drop the points the robot at ``position`` has passed (the passing rule).

        Every point up to the last one within ``catch`` is passed (a plan that turns back on
        itself, a zig-zag, is passed where the robot is), then every point the robot is
        beyond towards the next.
        """
        points = self.points
        px, py = position
        within = [i for i, (x, y) in enumerate(points) if math.hypot(px - x, py - y) <= catch]
        passed = within[-1] + 1 if within else 0
        for _ in range(passed):
            points.popleft()
        while len(points) >= 2:
            (x0, y0), (x1, y1) = points[0], points[1]
            if (px - x0) * (x1 - x0) + (py - y0) * (y1 - y0) <= 0.0:
                break
            points.popleft()
            passed += 1
        return passed

    def ahead(self, position: tuple) -> float:
        """Return the length (m) of the plan from ``position`` through the points."""
        length, (px, py) = 0.0, position
        for x, y in self.points:
            length += math.hypot(x - px, y - py)
            px, py = x, y
        return length

    def extend(self, position: tuple, lookahead: float, whole_steps: bool = False,
               end_at_goal: bool = False) -> Optional[str]:
        """
        Step the planner from the head until the plan ahead reaches ``lookahead`` (head rule).

        Returns the planner's events joined, but not its "goal reached": the plan reaching
        the goal is not the robot reaching it (the rollout says that).  ``status`` is the
        planner's.  A plan that reached the goal ends at its last step, or with
        ``end_at_goal`` at the goal itself; a stuck one stops growing.
        """
        if self.head is None:
            self.head = (float(position[0]), float(position[1]))
        events = []
        ahead = self.ahead(position)
        step = self.planner.config.step_length
        for _ in range(MAX_STEPS_PER_TICK):
            if self.planner.status.final:
                break
            if whole_steps:
                if self.points and ahead + step > lookahead + LENGTH_TOLERANCE:
                    break
            elif ahead >= lookahead - LENGTH_TOLERANCE:
                break
            result = self.planner.step(self.head)
            self.status = result.status
            if result.status is State.REACHED:
                if end_at_goal:
                    self._append(position, self.planner.goal)
                break
            if result.event:
                events.append(result.event)
            if result.status is State.STUCK:
                break
            ahead += self._append(position, (self.head[0] + float(result.step[0]),
                                             self.head[1] + float(result.step[1])))
        return '; '.join(events) or None

    def _append(self, position: tuple, point) -> float:
        """Queue ``point`` as the new head; return the length it adds to the plan ahead."""
        point = (float(point[0]), float(point[1]))
        last = self.points[-1] if self.points else position
        if point != self.head or not self.points:
            self.points.append(point)
        self.head = point
        return math.hypot(point[0] - last[0], point[1] - last[1])


def point_along(start: tuple, points, distance: float) -> Tuple[tuple, float]:
    """
    Return (the point ``distance`` m along the polyline start -> points, its distance along).

    A point within LENGTH_TOLERANCE of a vertex is that vertex (a full step lands on its
    point exactly); past the polyline's end: its last point and the polyline's length.
    """
    px, py = start
    travelled = 0.0
    target = None
    for x, y in points:
        segment = math.hypot(x - px, y - py)
        if target is None and travelled + segment >= distance - LENGTH_TOLERANCE:
            if travelled + segment <= distance + LENGTH_TOLERANCE or segment == 0.0:
                target = (x, y)
            else:
                f = (distance - travelled) / segment
                target = (px + f * (x - px), py + f * (y - py))
        travelled += segment
        px, py = x, y
    if target is None:
        return (px, py), travelled
    return target, min(distance, travelled)
