# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
The rollout: one goal, one loop for every caller (plan_path loops on it, the node ticks it).

Each ``step(pose)``:
1. records the pose into the path (length, and a bound on the points kept, if asked);
2. holonomic: asks the planner (hybrid.py) for the descent velocity at the pose and sends it
   as the body-frame cmd_vel (drive.py): the paper's point robot, step for step.
   Differential: the planner moves a holonomic *head* instead (one planner step per tick,
   starting at the robot), which keeps at least LOOKAHEAD_STEPS moving steps (and
   LOOKAHEAD_MIN m) of plan ahead of the robot; a point is passed when the robot is within
   CATCH_STEPS moving steps (at least CATCH_MIN m) of it or beyond it
   towards the next.  The unicycle (DifferentialDrive) pursues the farthest of those points
   whose command the safety check (3) leaves whole, else the next one, at the speed of the
   plan still ahead.  So the planner, its trap detector and its switches see the holonomic
   plan, unaffected by turning in place, and the robot drives close to that plan's polyline.
   The goal is reached when the robot is within goal_tolerance; a robot that passes no
   planned point for local_minimum.patience_steps steps and LAG_SECONDS is stuck (distances
   and times, so that the tracking does not depend on the control rate);
3. checks the motion that this command really drives (plant.predict: the unicycle's arc, not
   the holonomic direction) against the real free space (free_space.py): the end pose must be
   free (clearance > 0, robot radius included), or the command's translation is halved (up
   to MAX_STEP_HALVINGS times, as the planner's own step) and finally dropped; turning in
   place is always allowed.  A robot that is already in contact may only move to a larger
   clearance.

So a step never ends inside an obstacle or outside the workspace, whatever the planner's mode
and the kinematics, and the node's path equals plan_path's by construction.
"""

from __future__ import annotations

import collections
from dataclasses import dataclass
import math
from typing import Optional

import numpy as np

from .drive import DifferentialDrive, make_drive
from ..config.enums import State
from ..world.free_space import FreeSpace
from ..planner.hybrid import HybridPlanner, MAX_STEP_HALVINGS, SAFE_MARGIN
from ..config.planner_config import PlannerConfig
from .plant import BodyTwist, Pose2D, predict, STOP
from ..world.world import Pocket, World

#: Differential drive: the plan's head keeps this many moving steps ready ahead of the robot,
#: and at least LOOKAHEAD_MIN (m): the tracking must not depend on the control rate.
LOOKAHEAD_STEPS = 2.0
LOOKAHEAD_MIN = 0.1
#: Differential drive: a planned point is reached within this many moving steps, and at least
#: within CATCH_MIN (m).
CATCH_STEPS = 1.0
CATCH_MIN = 0.05
#: Differential drive: stuck when no planned point was passed for this long (s) and for
#: local_minimum.patience_steps steps.
LAG_SECONDS = 20.0
#: Differential drive: planned points tried as the pursuit target, farthest first.
PURSUIT_CANDIDATES = 8


@dataclass(frozen=True)
class Tick:
    """One control period: the command, the planner's state and what happened, if anything."""

    twist: BodyTwist
    state: State
    event: Optional[str] = None


def path_length(points) -> float:
    """Return the length (m) of a polyline given as an (N, 2) array."""
    points = np.asarray(points, dtype=float).reshape(-1, 2)
    if len(points) < 2:
        return 0.0
    steps = np.diff(points, axis=0)
    return float(np.sum(np.hypot(steps[:, 0], steps[:, 1])))


class Rollout:
    """Plan and drive one goal from a pose: planner + drive + safety check + path."""

    def __init__(self, config: PlannerConfig, world: World, goal, pose: Pose2D,
                 free_space: Optional[FreeSpace] = None,
                 max_path_points: Optional[int] = None, start_name: str = 'start',
                 pocket: Optional[Pocket] = None) -> None:
        """
        Check that the goal and the pose are free in ``world``; raise InvalidWorldError.

        ``pocket``: the robot's pocket in ``world`` (sphere_world.py rule 2d), if any.
        """
        goal = world.check_free('goal', goal)
        world.check_free(start_name, pose.position)
        self.config = config
        self.goal = goal
        self.planner = HybridPlanner(config, world, goal, pocket)
        self.drive = make_drive(config)
        self.free_space = free_space or FreeSpace.of_world(world)
        # The holonomic planner's own safe step already checks its world: without other real
        # shapes (plan_path) the second check is skipped; the unicycle's arcs are always checked.
        self._guarded = free_space is not None or isinstance(self.drive, DifferentialDrive)
        self.points: list = []
        self.length = 0.0
        self._max_points = max_path_points
        self._period = config.period
        self._twist = STOP
        self.target: Optional[tuple] = None
        if isinstance(self.drive, DifferentialDrive):
            self.target = pose.position
        self._set_distances(config)
        self._queue: collections.deque = collections.deque()
        self._lag = 0
        self.ticks = 0
        self.steps = 0  # commands sent (ticks that did not end the plan)
        self.state = self.planner.status

    @property
    def done(self) -> bool:
        """Return True once the plan has ended (reached or stuck)."""
        return self.state.final

    def reconfigure(self, config: PlannerConfig, world: World,
                    free_space: Optional[FreeSpace] = None,
                    pocket: Optional[Pocket] = None) -> None:
        """Go on with the same goal in a new world or with new parameters (no restart)."""
        self.config = config
        self.planner.reconfigure(config, world, pocket)
        self.drive = make_drive(config)  # stateless: the previous command is kept here
        self.free_space = free_space or FreeSpace.of_world(world)
        self._guarded = free_space is not None or isinstance(self.drive, DifferentialDrive)
        self._period = config.period
        self._set_distances(config)

    def _set_distances(self, config: PlannerConfig) -> None:
        """Set the differential drive's catch, lookahead (m) and lag limit (steps)."""
        self._catch = max(CATCH_STEPS * config.step_length, CATCH_MIN)
        self._lookahead = max(LOOKAHEAD_STEPS * config.step_length, LOOKAHEAD_MIN)
        self._lag_limit = max(config.local_minimum_patience_steps,
                              int(math.ceil(LAG_SECONDS * config.control_rate)))

    def set_max_points(self, max_points: Optional[int]) -> None:
        """Bound the points kept of the path from now on."""
        self._max_points = max_points

    def hold(self) -> None:
        """Start the next command from rest (the robot was stopped from outside)."""
        self._twist = STOP

    def restart(self) -> None:
        """Forget the progress history (the robot was teleported); the path starts anew."""
        self.planner.restart()
        self.state = self.planner.status
        self.points, self.length = [], 0.0
        self._twist = STOP
        self._lag = 0
        if self.target is not None:
            self.target = None  # set to the robot's position by the next step
            self._queue.clear()

    def step(self, pose: Pose2D) -> Tick:
        """Return the command for one control period from ``pose`` (the module's rule)."""
        self._record(pose)
        self.ticks += 1
        if isinstance(self.drive, DifferentialDrive):
            return self._track(pose)
        result = self.planner.step(pose.position)
        self.state = result.status
        if self.state.final:
            return self._finish(self.state, result.event)
        vx, vy = float(result.velocity[0]), float(result.velocity[1])
        return self._command(pose, self.drive.command(pose, vx, vy, self._twist), result.event)

    def _track(self, pose: Pose2D) -> Tick:
        """Differential drive: keep the plan's head ahead, track its next point (rule 2)."""
        config = self.config
        distance = math.hypot(pose.x - self.goal[0], pose.y - self.goal[1])
        if distance <= config.goal_tolerance:
            return self._finish(State.REACHED, f'goal reached ({distance:.3f} m away)')
        if self.ticks > config.max_steps:
            return self._finish(State.STUCK, f'step budget max_steps={config.max_steps} '
                                             'used up')
        queue = self._queue
        if self.target is None:
            self.target = pose.position  # the plan's head
        while queue and self._passed(pose, queue):
            queue.popleft()
            self._lag = 0
        event = None
        ahead = (math.hypot(queue[-1][0] - pose.x, queue[-1][1] - pose.y) if queue else 0.0)
        if ahead < self._lookahead and not self.planner.status.final:
            result = self.planner.step(self.target)
            event = result.event
            if result.status is State.STUCK:
                return self._finish(State.STUCK, event)
            if result.status is State.REACHED:
                head = (float(self.goal[0]), float(self.goal[1]))
            else:
                self.state = result.status
                head = (self.target[0] + float(result.velocity[0]) * self._period,
                        self.target[1] + float(result.velocity[1]) * self._period)
            if head != self.target or not queue:
                queue.append(head)
            self.target = head
        if not queue:
            queue.append((float(self.goal[0]), float(self.goal[1])))
        self._lag += 1
        if self._lag > self._lag_limit:
            return self._finish(State.STUCK, f'the robot did not reach the plan\'s next point '
                                             f'({queue[0][0]:.3f}, {queue[0][1]:.3f}) for '
                                             f'{self._lag} steps')
        return self._pursue(pose, queue, event)

    def _pursue(self, pose: Pose2D, queue, event: Optional[str]) -> Tick:
        """
        Track the farthest planned point whose command the safety check leaves whole.

        Pure pursuit of the plan's head, at the speed of the plan still ahead; where that
        would cut a corner into an obstacle, the nearer points, down to the next one.
        """
        points = [pose.position, *queue]
        ahead = [0.0]
        for (x0, y0), (x1, y1) in zip(points, points[1:]):
            ahead.append(ahead[-1] + math.hypot(x1 - x0, y1 - y0))
        stride = max(1, (len(points) - 1) // PURSUIT_CANDIDATES)
        for index in [*range(len(points) - 1, 1, -stride), 1]:
            twist = self.drive.track(pose, points[index], ahead[index], self._twist)
            guarded = self._guard(pose, twist)
            if guarded == twist or index == 1:
                self._twist = guarded
                self.steps += 1
                return Tick(guarded, self.state, event)

    def _passed(self, pose: Pose2D, queue) -> bool:
        """Return True when the robot is near the next planned point or beyond it."""
        (x0, y0) = queue[0]
        if math.hypot(pose.x - x0, pose.y - y0) < self._catch:
            return True
        if len(queue) < 2:
            return False
        x1, y1 = queue[1]
        return (pose.x - x0) * (x1 - x0) + (pose.y - y0) * (y1 - y0) > 0.0

    def _command(self, pose: Pose2D, twist: BodyTwist, event: Optional[str]) -> Tick:
        """Send ``twist`` once the safety check has shortened it if needed."""
        twist = self._guard(pose, twist)
        self._twist = twist
        self.steps += 1
        return Tick(twist, self.state, event)

    def _finish(self, state: State, event: Optional[str]) -> Tick:
        """End the plan: stop at once."""
        self.state = state
        self._twist = STOP
        return Tick(STOP, state, event)

    def _guard(self, pose: Pose2D, twist: BodyTwist) -> BodyTwist:
        """Shorten the command until the motion it drives ends in free space (rule 4)."""
        vx, vy, w = twist.linear_x, twist.linear_y, twist.angular_z
        if (vx == 0.0 and vy == 0.0) or not self._guarded:
            return twist
        here = self.free_space.clearance(pose.x, pose.y)
        if here > SAFE_MARGIN * math.hypot(vx, vy) * self._period:
            return twist
        for _ in range(MAX_STEP_HALVINGS + 1):
            end = predict(pose, twist, self._period)
            there = self.free_space.clearance(end.x, end.y)
            if there > 0.0 or (here <= 0.0 and there > here):
                return twist
            vx, vy = 0.5 * vx, 0.5 * vy
            twist = BodyTwist(vx, vy, w)
        return BodyTwist(0.0, 0.0, w)

    def _record(self, pose: Pose2D) -> None:
        """Append the pose to the path when it moved; thin the older half past the bound."""
        point = pose.position
        if self.points:
            last = self.points[-1]
            if last == point:
                return
            self.length += math.hypot(point[0] - last[0], point[1] - last[1])
        self.points.append(point)
        if self._max_points is not None and len(self.points) > self._max_points:
            self.points = self.points[:-1:2] + [self.points[-1]]
