# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
The rollout: one goal, one loop for every caller (plan_path loops on it, the node ticks it).

Each ``step(pose)``:
1. records the pose into the path (length, and a bound on the points kept, if asked);
2. the goal rule: the robot (not its plan) within goal_tolerance of the goal has reached it;
3. the plan: the planner (planner/hybrid.py) plans in steps of ``step_length`` metres from the
   plan's head (robot/head.py), which keeps the plan ahead of the robot a lookahead long:
   for a holonomic robot that drives at least a step a period the whole steps that fit in
   one period of travel at max_speed, for a slower one a period of travel and a step (so
   that it drives on through the planned points at full speed), for a differential
   LOOKAHEAD_STEPS steps or periods of travel (and LOOKAHEAD_MIN m).
   So the planner, its trap detector and its switches see the same plan at any speed and
   control rate (the same world scaled in time gives the same decisions), unaffected by
   turning in place;
4. the drive (robot/drive.py) follows the plan: holonomic, straight to the point one
   period of travel along the plan (a full step lands on its point: at the paper's speed
   and rate the robot moves exactly one planner step a period, the paper's point robot);
   differential, the unicycle pursues the farthest of the plan's points whose command the
   safety check (5) leaves whole, else the next one, at the speed of the plan still ahead;
   when the check drops all the translation towards the next one (a robot in the check's
   margin whose way to its point dips closer), the leaving rule (``_leave``): it pursues the
   nearest heading to the point along which a straight motion passes the check (it turns in
   place until it may drive off along it), and rejoins the plan once clear.
   A point is passed when the robot is within CATCH_STEPS steps (at least CATCH_MIN m; a
   holonomic robot: HOLONOMIC_CATCH_PERIODS periods of travel), plus max_speed x the pose's
   ``age`` (a robot whose odometry is late is up to that much further on: without it, a
   holonomic robot on 50 Hz odometry trails its plan's points and its escapes stall), of it
   or of a later point, or beyond it towards the next; a robot that passes no
   planned point for LAG_SECONDS, and for the time patience_steps steps take at max_speed,
   is stuck (times and distances, so that the tracking does not depend on the rate);
5. the safety check (static; robot/static_safety.py): the command, and the recent ones a
   real base may still drive, are checked along their swept motion over the horizon
   T = safety.command_hold_periods x period + the pose's age against the real free
   space, with the margin safety.margin x min(1, |v| / max_speed); a command that
   fails is halved in translation (up to MAX_STEP_HALVINGS times) and finally dropped,
   turning in place always allowed.  A
   holonomic command that the check shortened re-anchors the plan at the robot (the
   anchor rule): the planner goes on from where the robot really is, and its trap
   detector sees it held.
6. with moving obstacles (``set_moving``; world/moving.py), the predictive safety check
   (robot/moving_safety.py) after the static one, on every command, standing still too: the
   command, driven as long as a real base may drive it (the static check's horizon T: hold
   periods and the pose's age, the contingency rule's dt), must leave the robot able to stop
   or keep clear of the obstacles' predicted motion over SAFETY_HORIZON.  A holonomic
   command that is not comfortable (safe also over COMFORT_HORIZON with a margin growing
   with the contact's time: the comfort rule) is replaced by the evasion rule's velocity
   (the comfortable one that also passes the static check (5) unshortened, over the same
   horizon, and that reaches the goal soonest: the arrival rule, else the best
   safe one, the command itself when it is safe, else the one whose contact comes latest);
   a differential one is halved (as 5) and finally
   stopped, turning in place allowed.  A replaced command re-anchors the plan (the anchor
   rule).  The planner is given the same obstacles (its moving-obstacle rule).  Without
   moving obstacles none of this runs.

So the body never touches an obstacle or leaves the workspace over the horizon of a command,
whatever the planner's mode and the kinematics (a base that holds it that long, odometry that
old: test/test_real_base.py), and the node's path equals plan_path's by construction.

The world is a sphere World or a GridWorld (world/grid_world.py: a map or a lidar belief);
the free space a FreeSpace or a GridFreeSpace (the same ``clearance(x, y)``), by default the
world's own (grid_world.real_free_space).
"""

from __future__ import annotations

from dataclasses import dataclass
import math
from typing import Optional

import numpy as np

from ..config.numbers import number, point as point_text
from .drive import make_drive
from .head import PlanHead, point_along
from . import moving_safety
from .plant import BodyTwist, Pose2D, predict, STOP, wrap_angle
from .static_safety import StaticCheck
from ..config.enums import Kinematics, State
from ..config.planner_config import PlannerConfig
from ..planner.hybrid import HybridPlanner, MAX_STEP_HALVINGS
from ..world.free_space import FreeSpace
from ..world.grid_world import real_free_space
from ..world.moving import MovingObstacles
from ..world.world import Pocket, World

#: Differential drive: the plan's head keeps this many planner steps (or periods of travel)
#: ready ahead of the robot, and at least LOOKAHEAD_MIN (m).
LOOKAHEAD_STEPS = 2.0
LOOKAHEAD_MIN = 0.1
#: Differential drive: a planned point is passed within this many steps (or periods of
#: travel), and at least within CATCH_MIN (m).
CATCH_STEPS = 1.0
CATCH_MIN = 0.05
#: Holonomic drive: a planned point is passed within this many periods of travel: a simulated
#: robot lands on it exactly (up to rounding), a real one that lags by less than half a
#: period goes on at full speed instead of creeping up to it.
HOLONOMIC_CATCH_PERIODS = 0.5
#: Stuck when no planned point was passed for this long (s) and for the time
#: local_minimum.patience_steps steps take at max_speed.
LAG_SECONDS = 20.0
#: Differential drive: planned points tried as the pursuit target, farthest first.
PURSUIT_CANDIDATES = 8
#: Differential drive, the leaving rule: headings tried each side of the next planned point's
#: direction, evenly up to half a turn (pi / 12 = 15 degrees apart).
LEAVE_HEADINGS = 12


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
    """Plan and drive one goal from a pose: planner + head + drive + safety check + path."""

    def __init__(self, config: PlannerConfig, world: World, goal, pose: Pose2D,
                 free_space: Optional[FreeSpace] = None,
                 max_path_points: Optional[int] = None, start_name: str = 'start',
                 pocket: Optional[Pocket] = None) -> None:
        """
        Check that the goal and the pose are free in ``world``; raise InvalidWorldError.

        ``pocket``: the robot's pocket in ``world`` (the pocket rule, world/builder.py).
        """
        goal = world.check_free('goal', goal)
        world.check_free(start_name, pose.position)
        self.goal = goal
        self.planner = HybridPlanner(config, world, goal, pocket)
        self.head = PlanHead(self.planner)
        self.points: list = []
        self.length = 0.0
        self._max_points = max_path_points
        self._twist = STOP
        self.static_check = StaticCheck()  # rule 5, and the commands sent lately
        self._lag = 0
        self.ticks = 0
        self.steps = 0  # commands sent (ticks that did not end the plan)
        self.state = self.planner.status
        self.moving: Optional[MovingObstacles] = None
        self._configure(config, world, free_space)

    def set_moving(self, moving: Optional[MovingObstacles]) -> None:
        """Plan and check the next steps among ``moving`` (observed now); None: no motion."""
        self.moving = moving if moving is not None and len(moving) else None
        self.planner.set_moving(self.moving)

    @property
    def done(self) -> bool:
        """Return True once the plan has ended (reached or stuck)."""
        return self.state.final

    @property
    def target(self) -> Optional[tuple]:
        """Return the differential plan's head (the planner plans from there), else None."""
        return self.head.head if self._differential else None

    def reconfigure(self, config: PlannerConfig, world: World,
                    free_space: Optional[FreeSpace] = None,
                    pocket: Optional[Pocket] = None) -> None:
        """
        Go on with the same goal in a new world or with new parameters (no restart).

        A head that is not free in the new world is dropped: the plan goes on from the robot.
        """
        self.planner.reconfigure(config, world, pocket)
        self._configure(config, world, free_space)
        head = self.head.head
        if head is not None and not world.clearance(head) > 0.0:
            self.head.anchor()

    def _configure(self, config: PlannerConfig, world: World,
                   free_space: Optional[FreeSpace]) -> None:
        """Set the drive, the safety check and the head's distances (m) and lag (ticks)."""
        self.config = config
        self.drive = make_drive(config)  # stateless: the previous command is kept here
        self._differential = config.robot_kinematics == Kinematics.DIFFERENTIAL
        self.free_space = free_space or real_free_space(world)
        # The holonomic planner's own safe step already checks its world over one period: with
        # the paper's one-period end-point check and no other real shapes (plan_path) the
        # second check is skipped; the unicycle's arcs and longer horizons are always checked.
        self.static_check.configure(
            config, self.free_space, free_space is not None or self._differential
            or config.safety_command_hold_periods > 1.0 or config.safety_margin > 0.0)
        self._period = config.period
        self._age = 0.0
        unit = max(config.step_length, config.drive_step)
        if self._differential:
            self._catch = max(CATCH_STEPS * unit, CATCH_MIN)
            self._lookahead = max(LOOKAHEAD_STEPS * unit, LOOKAHEAD_MIN)
        else:
            self._catch = HOLONOMIC_CATCH_PERIODS * config.drive_step
            # the robot lands on whole steps when it drives one or more a period; a slower one
            # has a step more queued, so that it drives on through the points at full speed
            self._whole_steps = config.drive_step >= config.step_length
            self._lookahead = config.drive_step + (0.0 if self._whole_steps
                                                   else config.step_length)
        patience = config.local_minimum_patience_steps * config.step_length / config.max_speed
        self._lag_limit = int(math.ceil(max(LAG_SECONDS, patience) * config.control_rate))

    def set_max_points(self, max_points: Optional[int]) -> None:
        """Bound the points kept of the path from now on."""
        self._max_points = max_points

    def hold(self) -> None:
        """Start the next command from rest (the robot was stopped from outside)."""
        self._twist = STOP
        self.static_check.record(STOP)

    def wait(self, pose: Pose2D) -> BodyTwist:
        """
        Return the command of a robot that the navigator holds at ``pose`` (the wait rule).

        The robot stands still, unless the predictive check (6) finds standing still unsafe
        (an obstacle about to run into it: a robot that stands in a crowd is still hit);
        then it takes the evasion rule's velocity, and the plan goes on from where it is
        (the anchor rule).  Without moving obstacles: the stop.
        """
        twist = STOP if self.moving is None else self._guard_moving(pose, STOP)
        if twist.linear_x != 0.0 or twist.linear_y != 0.0:
            self.head.anchor()
        self._twist = twist
        self.static_check.record(twist)
        return twist

    def restart(self) -> None:
        """Forget the progress history (the robot was teleported); the path starts anew."""
        self.planner.restart()
        self.state = self.planner.status
        self.points, self.length = [], 0.0
        self._twist = STOP
        self._lag = 0
        self.head.anchor()

    def step(self, pose: Pose2D, age: float = 0.0) -> Tick:
        """
        Return the command for one control period from ``pose`` (the module's rules).

        ``age`` (s): how old ``pose`` is (odometry: the time since its stamp); the points
        passed (rule 4) and the safety check (rule 5) cover it.
        """
        self._age = max(0.0, float(age))
        self._record(pose)
        self.ticks += 1
        config = self.config
        distance = math.hypot(pose.x - self.goal[0], pose.y - self.goal[1])
        if distance <= config.goal_tolerance:
            return self._finish(State.REACHED, f'goal reached ({number(distance)} m away)')
        head = self.head
        if head.pass_points(pose.position, self._catch + config.max_speed * self._age):
            self._lag = 0
        event = head.extend(pose.position, self._lookahead,
                            whole_steps=not self._differential and self._whole_steps,
                            end_at_goal=self._differential)
        if head.status is State.STUCK:
            return self._finish(State.STUCK, event)
        if not head.status.final:
            self.state = head.status  # the robot follows a plan that is moving or escaping
        if not head.points:  # the plan ended here: the robot is as close as the plan goes
            head.points.append(head.head if head.head is not None else pose.position)
        self._lag += 1
        if self._lag > self._lag_limit:
            x, y = head.points[0]
            return self._finish(State.STUCK, f'the robot did not reach the plan\'s next point '
                                             f'{point_text((x, y))} for {self._lag} steps')
        if self._differential:
            return self._pursue(pose, event)
        target, along = point_along(pose.position, head.points, config.drive_step)
        twist = self.drive.follow(pose, target, along, self._twist)
        guarded = self._guard(pose, twist)
        if guarded != twist:
            head.anchor()  # the anchor rule: plan on from where the robot really is
        return self._command(guarded, event)

    def _pursue(self, pose: Pose2D, event: Optional[str]) -> Tick:
        """
        Track the farthest planned point whose command the safety check leaves whole.

        Pure pursuit of the plan's head, at the speed of the plan still ahead; where that
        would cut a corner into an obstacle, the nearer points, down to the next one.
        """
        points = [pose.position, *self.head.points]
        ahead = [0.0]
        for (x0, y0), (x1, y1) in zip(points, points[1:]):
            ahead.append(ahead[-1] + math.hypot(x1 - x0, y1 - y0))
        stride = max(1, (len(points) - 1) // PURSUIT_CANDIDATES)
        for index in [*range(len(points) - 1, 1, -stride), 1]:
            twist = self.drive.follow(pose, points[index], ahead[index], self._twist)
            guarded = self._guard(pose, twist)
            if guarded == twist or index == 1:
                break
        if (twist.linear_x != 0.0 and guarded.linear_x == 0.0
                and self.static_check.guard(pose, twist, self._age).linear_x == 0.0):
            guarded = self._leave(pose, points[1], ahead[1], guarded)
        return self._command(guarded, event)

    def _leave(self, pose: Pose2D, point, ahead: float, held: BodyTwist) -> BodyTwist:
        """
        Return the command of the leaving rule (rule 4), else ``held`` (the turn kept).

        The rule: when the safety check drops all the translation of the command towards the
        next planned point (a robot that crept into the check's margin, the straight motion
        to the point dipping closer on the way: the contact rule lets it only move to a
        larger clearance), the unicycle pursues instead a point ``ahead`` m along the heading
        nearest the point's direction (the direction itself first, then LEAVE_HEADINGS
        each side, up to half a turn; of two as near, the one the robot turns less to) whose
        straight motion from the robot the static check passes whole.  Its command goes
        through the checks as every other: until the arc towards that heading passes the
        check keeps only its turn (a disc's turn in place changes no clearance), then the
        robot drives off along it and, clear again, rejoins the plan.  Without the rule it
        waits, facing its point, until the lag rule stops it (the holonomic robot slides
        away: its drive may move in any direction and the anchor rule replans).
        """
        bearing = math.atan2(point[1] - pose.y, point[0] - pose.x)
        turn = math.pi / LEAVE_HEADINGS
        for k in sorted(range(1 - LEAVE_HEADINGS, LEAVE_HEADINGS + 1),
                        key=lambda k: (abs(k), abs(wrap_angle(bearing + k * turn - pose.yaw)))):
            heading = bearing + k * turn
            aligned = Pose2D(pose.x, pose.y, heading)
            target = (pose.x + ahead * math.cos(heading), pose.y + ahead * math.sin(heading))
            straight = self.drive.follow(aligned, target, ahead, self._twist)
            passes = self.static_check.passes(aligned, straight, self._age)
            if straight.linear_x > 0.0 and passes:
                return self._guard(pose, self.drive.follow(pose, target, ahead, self._twist))
        return held

    def _command(self, twist: BodyTwist, event: Optional[str]) -> Tick:
        """Send ``twist`` (already checked by the safety check)."""
        self._twist = twist
        self.static_check.record(twist)
        self.steps += 1
        return Tick(twist, self.state, event)

    def _finish(self, state: State, event: Optional[str]) -> Tick:
        """End the plan: stop at once."""
        self.state = state
        self._twist = STOP
        self.static_check.record(STOP)
        return Tick(STOP, state, event)

    def _guard(self, pose: Pose2D, twist: BodyTwist) -> BodyTwist:
        """Apply the safety checks: the static one (5), then the predictive one (6) if set."""
        twist = self.static_check.guard(pose, twist, self._age)
        if self.moving is None:
            return twist
        return self._guard_moving(pose, twist)

    def _guard_moving(self, pose: Pose2D, twist: BodyTwist) -> BodyTwist:
        """
        Return the command if the predictive check (6) finds it safe, else evade or stop.

        The command is judged as a real base may drive it: for the static check's horizon T
        (hold periods and the pose's age) before a stop can take over (the contingency
        rule's dt); an evasion velocity must pass the static check (5) unshortened.
        """
        cos_yaw, sin_yaw = math.cos(pose.yaw), math.sin(pose.yaw)
        config, moving = self.config, self.moving
        duration = self.static_check.horizon(self._age)
        if self._differential:
            for _ in range(MAX_STEP_HALVINGS + 1):
                end = predict(pose, twist, self._period)
                velocity = ((end.x - pose.x) / self._period, (end.y - pose.y) / self._period)
                if np.isinf(moving_safety.contact_times(
                        pose.position, velocity, duration, moving,
                        config.robot_radius)[0]):
                    return twist
                twist = BodyTwist(0.5 * twist.linear_x, 0.0, twist.angular_z)
            return BodyTwist(0.0, 0.0, twist.angular_z)
        vx, vy = twist.linear_x, twist.linear_y
        command = (cos_yaw * vx - sin_yaw * vy, sin_yaw * vx + cos_yaw * vy)

        def body(velocity) -> BodyTwist:
            wx, wy = float(velocity[0]), float(velocity[1])
            return BodyTwist(cos_yaw * wx + sin_yaw * wy, -sin_yaw * wx + cos_yaw * wy,
                             twist.angular_z)

        def free(velocity) -> bool:
            return self.static_check.passes(pose, body(velocity), self._age)

        velocity, _ = moving_safety.evade(pose.position, command, duration, moving,
                                          config.robot_radius, config.max_speed, free,
                                          goal=self.goal)
        if velocity[0] == command[0] and velocity[1] == command[1]:
            return twist
        return body(velocity)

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
