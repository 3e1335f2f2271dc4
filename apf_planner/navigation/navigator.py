# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
The node's core: the newest data about the goal, the robot and every obstacle, and one rollout.

No rclpy here: the node converts each message into one of these calls and passes the time of
its clock (s), so every rule below is tested without ROS.

The world.  The obstacle circles are those of the ``obstacles.*`` parameters until a markers
message arrives (then the latest of the two wins), plus those of the newest scan; they are made
into a valid sphere world for the planner (sphere_world.py: overlapping circles merged into an
enclosing one, the workspace grown over straddling ones, circles outside ignored), while every
step is checked against the real shapes (free_space.py).  Each input replaces only what came
from the same source: the newest data about each obstacle always wins.  The planning world
(never the safety check) also holds the scan groups remembered for the current goal, so that
a U seen whole stays one obstacle where the lidar sees it in parts: a planning obstacle
merged from two or more circles of the newest scan and nothing else (never from markers,
which are complete sets, nor from a remembered circle), or a pocket of scan circles
(scan_memory.py); the newest scan keeps only those it is consistent with, those holding one
of its points through which it sees no way as wide as the robot.  The
robot's pocket, if any, goes to the planner (sphere_world.py rule 2d, hybrid.py rule 4b).

Each ``tick(now)`` stops the robot (a zero command, a state and its reason), in this order:
no goal (idle, or invalid after a refused goal); odometry missing, older than odom_timeout or
unusable (no_odometry); the newest obstacle message unusable, obstacle data older than
obstacle_timeout, or no scan yet with the scan source (obstacles_stale); an obstacle on the
robot, over more than half its radius (robot_covered: a shallower contact is left to the
safety check of the rollout, which lets the robot move only to a larger clearance); an
obstacle on the goal (goal_covered); the plan ended (reached, stuck).
Otherwise it steps the rollout, and the simulated plant moves.  A stop ends by itself when its
cause does: the plan goes on to the same goal.
"""

from __future__ import annotations

from dataclasses import dataclass
import math
from typing import Mapping, Optional

import numpy as np

from ..config.enums import ObstacleSource, RobotSource, State
from ..world.free_space import FreeSpace
from ..config.parameters import PlannerConfig
from ..robot.plant import BodyTwist, Pose2D, SimulatedPlant, start_pose, STOP
from ..robot.rollout import Rollout
from ..perception.scan_obstacles import scan_to_obstacles
from ..perception.scan_memory import ScanMemory
from ..world.builder import build_sphere_world
from ..world.world import InvalidWorldError, World
from .numbers import number
from .pose_history import PoseHistory, STAMP_TOLERANCE, StampError

#: The planner keeps this much farther (m) from what the lidar saw than from a marker: a scan
#: circle is an estimate, and the planner's descent hugs its surface.
SCAN_MARGIN = 0.05
#: Parameters whose change restarts the plan from where the robot is (the method's own state).
REPLAN_PARAMETERS = {'method'}
#: Parameters that only the node's outputs use: they never touch the plan.
OUTPUT_PARAMETERS = {'path_max_poses', 'visualization_rate', 'max_obstacles',
                     'odom_timeout', 'obstacle_timeout', 'scan.offset',
                     'scan.cluster_tolerance'}


@dataclass(frozen=True)
class Output:
    """What one tick gives the node to publish."""

    twist: BodyTwist
    state: State
    reason: str
    event: Optional[str] = None
    ended: bool = False  # the plan ended on this tick (the node logs its summary)


class Navigator:
    """Plan and drive with the newest goal, pose and obstacles (the module's rules)."""

    def __init__(self, config: PlannerConfig, values: Mapping, param_world: World) -> None:
        """Start idle at ``start`` (simulated) or waiting for odometry."""
        self.config, self.values = config, dict(values)
        self.source = RobotSource(values['robot.source'])
        self.plant = SimulatedPlant(start_pose(config)) \
            if self.source is RobotSource.SIMULATED else None
        self.odometry: Optional[Pose2D] = None
        self._odometry_time: Optional[float] = None
        self._param_world = param_world
        self._markers: Optional[tuple] = None
        self._markers_time: Optional[float] = None
        self._scan = None
        self._scan_time: Optional[float] = None
        self._refused: Optional[str] = None
        #: The recent poses, to place a scan at the pose it was taken at (pose_history.py).
        self._history = PoseHistory()
        self.goal: Optional[np.ndarray] = None
        self._goal_refused: Optional[str] = None
        self.rollout: Optional[Rollout] = None
        #: The scan groups remembered for this goal (scan_memory.py), planning only.
        self.memory = ScanMemory()
        self.state, self.reason = State.IDLE, 'no goal'
        self._end_reason = ''  # why the plan ended (kept through later stops)
        self.world_version = 0
        self._rebuild()

    # ----------------------------------------------------------------- what is known
    @property
    def pose(self) -> Optional[Pose2D]:
        """Return where the robot is: simulated, or the newest odometry (None before any)."""
        return self.plant.pose if self.plant is not None else self.odometry

    @property
    def scan(self):
        """Return the newest scan's obstacles (scan_obstacles.py), or None."""
        return self._scan

    def _marker_circles(self) -> tuple:
        """Return (centres, radii) of the newest markers (or the obstacles.* circles)."""
        return self._markers or (self._param_world.obstacle_centers,
                                 self._param_world.obstacle_radii)

    def circles(self) -> tuple:
        """Return (centres, radii) of every obstacle circle, all sources (scan included)."""
        centers, radii = self._marker_circles()
        if self._scan is not None:
            centers = np.vstack([centers, self._scan.centers])
            radii = np.concatenate([radii, self._scan.radii + SCAN_MARGIN])
        return centers, radii

    def _head(self) -> Optional[tuple]:
        """Return the differential plan's head (rollout.py) if it is not the robot, or None."""
        rollout = self.rollout
        if rollout is None or rollout.target is None or self.pose is None:
            return None
        head = rollout.target
        return head if math.hypot(head[0] - self.pose.x, head[1] - self.pose.y) > 0.0 else None

    def _scan_span(self) -> tuple:
        """Return (first input index, count) of the newest scan's circles in circles()."""
        if self._scan is None:
            return 0, 0
        return self._marker_circles()[1].size, self._scan.radii.size

    def _rebuild(self, remember: bool = True) -> None:
        """
        Make the planning world and the real free space of the newest data.

        ``remember``: the new world's scan groups go to the memory (not when a new goal has
        just cleared it: the memory of a goal starts with its first scan).
        """
        config = self.config
        centers, radii = self.circles()
        keep = [point for point in (self.pose.position if self.pose else None, self.goal)
                if point is not None]
        route = (self.pose.position, self.goal) if len(keep) == 2 else None
        head = self._head()
        if head is not None:
            keep.append(head)  # the differential plan's head plans from there (rollout.py)
        if route is not None:
            centers, radii = self.memory.added_to(centers, radii, keep, config.robot_radius)
        built = build_sphere_world(config.workspace_center, config.workspace_radius, centers,
                                   radii, config.robot_radius, keep_free=keep,
                                   clear_keep_free=True, route=route)
        self.sphere_world = built
        self.world = built.world
        if remember and self.goal is not None:
            self.memory.remember(built, *self._scan_span())
        # The real shapes: the circles as received, and what the lidar saw (its polylines;
        # its circles are the planner's conservative belief, not observed geometry).
        marker_centers, marker_radii = self._marker_circles()
        self.free_space = FreeSpace(config.workspace_center, config.workspace_radius,
                                    marker_centers, marker_radii, config.robot_radius,
                                    self._scan.segments if self._scan is not None else None)
        self.world_version += 1
        if self.rollout is not None:
            self.rollout.reconfigure(config, self.world, self.free_space, built.pocket)

    # ----------------------------------------------------------------- inputs
    def set_goal(self, goal, name: str = 'goal') -> None:
        """Plan to ``goal`` from where the robot is; raise InvalidWorldError if refused."""
        try:
            goal = self._check_point(name, goal)
        except InvalidWorldError as error:
            if self.goal is None:
                self._goal_refused = str(error)
            raise
        self.goal, self._goal_refused, self.rollout = goal, None, None
        remembered = len(self.memory)
        self.memory.clear()
        if remembered or self.world.clearance(goal) <= 0.0:
            # the last goal's memory goes, or a merge of the obstacles swallowed the new goal
            self._rebuild(remember=False)

    def clear_goal(self) -> None:
        """Forget the goal: the robot stops, the state is idle."""
        self.goal, self._goal_refused, self.rollout = None, None, None
        if len(self.memory):
            self.memory.clear()
            self._rebuild()

    def set_markers(self, centers, radii, now: float) -> None:
        """Replace the marker obstacles (and the obstacles.* circles) by the newest message."""
        markers = (np.asarray(centers, float).reshape(-1, 2),
                   np.asarray(radii, float).reshape(-1))
        same = self._markers is not None and all(
            np.array_equal(a, b) for a, b in zip(markers, self._markers))
        self._markers, self._markers_time, self._refused = markers, now, None
        if not same:  # a re-sent, unchanged set costs nothing but its time stamp
            self._rebuild()

    def refuse_goal(self, reason: str) -> None:
        """Note a refused goal message: with no goal to keep, the state is invalid (``reason``)."""
        if self.goal is None:
            self.rollout, self._goal_refused = None, reason

    def refuse_obstacles(self, reason: str, now: float) -> None:
        """Stop until a usable obstacle message arrives (the newest was unusable)."""
        self._refused = reason

    def set_scan(self, scan, now: float, beams: Optional[tuple] = None) -> None:
        """
        Replace the scan obstacles by the newest scan (scan_obstacles.ScanObstacles).

        ``beams`` (sensor position, beam angles, ranges with inf for no return) lets the
        scan forget the remembered groups it sees through (ScanMemory.forget_unseen).
        """
        self._scan, self._scan_time = scan, now
        if len(self.memory):
            self.memory.forget_unseen(scan.points if scan is not None else None, beams,
                                      self.config.robot_radius)
        self._rebuild()

    def take_scan(self, ranges, angle_min: float, angle_increment: float, range_min: float,
                  range_max: float, stamp: float, now: float) -> Optional[str]:
        """
        Replace the scan obstacles by those of a LaserScan taken at time ``stamp``.

        The points are placed with the robot's pose at the scan (pose_at(stamp)) composed with
        ``scan.offset`` [x, y, yaw], the mounting in the base frame:
        s = q + R(yaw) o_xy, yaw_s = yaw + o_yaw.  With ``scan.time_source`` receive the
        scan's time is ``now`` (its receipt).  Return why the scan is refused (the stamp rule
        of pose_history.py: the obstacles are kept as they were, and go stale), or None.
        """
        try:
            pose = self.pose_at(stamp, now)
        except StampError as error:
            return f'scan: {error}: scan unused'
        ox, oy, oyaw = (float(v) for v in self.values['scan.offset'])
        cos_yaw, sin_yaw = math.cos(pose.yaw), math.sin(pose.yaw)
        sensor = (pose.x + cos_yaw * ox - sin_yaw * oy, pose.y + sin_yaw * ox + cos_yaw * oy,
                  pose.yaw + oyaw)
        config = self.config
        beams = None
        if len(self.memory):
            values = np.asarray(ranges, dtype=float)
            angles = sensor[2] + angle_min + angle_increment * np.arange(values.size)
            with np.errstate(invalid='ignore'):
                hit = (values >= range_min) & (values < range_max)
            beams = (np.array(sensor[:2]), angles, np.where(hit, values, np.inf))
        self.set_scan(scan_to_obstacles(
            ranges, angle_min, angle_increment, range_min, range_max, sensor,
            config.workspace_center, config.workspace_radius, config.robot_radius,
            self.values['scan.cluster_tolerance'], robot_position=self.pose.position), now,
            beams)
        return None

    def pose_at(self, stamp: float, now: float) -> Pose2D:
        """
        Return the robot's pose at time ``stamp`` (s), interpolated in the recent history.

        Raise StampError unless the history knows that time (the stamp rule of
        pose_history.py).  The simulated robot's history starts at the first clock reading.
        """
        if self.values['scan.time_source'] == 'receive':
            stamp = now
        if self.plant is not None and not len(self._history):
            self._history.add(now, self.plant.pose)
        return self._history.pose_at(stamp, now, self.pose)

    def set_odometry(self, pose: Pose2D, now: float,
                     stamp: Optional[float] = None) -> Optional[str]:
        """
        Take the robot's pose from odometry (robot.source odometry), stamped ``stamp``.

        The pose is the robot's now (odom_timeout counts from ``now``, its receipt).  Its
        time in the pose history is ``stamp`` (``now`` if None or with ``scan.time_source``
        receive), by the odometry stamp rule: a stamp more than STAMP_TOLERANCE after ``now``
        or more than odom_timeout before it is not the ROS clock's; the history then restarts
        (no scan is placed among poses of another clock).  Return why, when scans use the
        history (the scan source), else None.
        """
        self.odometry, self._odometry_time = pose, now
        if stamp is None or self.values['scan.time_source'] == 'receive':
            stamp = now
        timeout = self.values['odom_timeout']
        if now - timeout <= stamp <= now + STAMP_TOLERANCE:
            self._history.add(stamp, pose)
            return None
        self._history.clear()
        if ObstacleSource.SCAN not in set(self.values['obstacle_sources']):
            return None
        when = (f'{number(stamp - now)} s after' if stamp > now else
                f'{number(now - stamp)} s (more than odom_timeout = {timeout:g} s) before')
        return (f'odom: stamped {when} its receipt: not the ROS clock, pose not kept for '
                'placing scans (scan.time_source receive uses the receipt time)')

    def teleport(self, pose: Pose2D) -> None:
        """Move the simulated robot (initialpose); raise InvalidWorldError if refused."""
        if self.plant is None:
            raise InvalidWorldError('initialpose: the robot is not simulated (robot.source '
                                    'odometry): its pose comes from odom')
        self._check_point('initialpose', pose.position)
        self.plant.teleport(pose)
        if self.rollout is not None:
            if self.rollout.done:
                self.rollout = None
            else:
                self.rollout.restart()

    def check_change(self, config: PlannerConfig, values: Mapping, param_world: World,
                     changed: set) -> None:
        """Raise InvalidWorldError if a parameter change would put the robot or goal in it."""
        if changed & {'obstacles.x', 'obstacles.y', 'obstacles.radius', 'robot_radius',
                      'workspace.center', 'workspace.radius'}:
            centers = param_world.obstacle_centers if self._markers is None or changed & {
                'obstacles.x', 'obstacles.y', 'obstacles.radius'} else self._markers[0]
            radii = param_world.obstacle_radii if centers is param_world.obstacle_centers \
                else self._markers[1]
            free = FreeSpace(config.workspace_center, config.workspace_radius, centers, radii,
                             config.robot_radius)
            for name, point in (('robot position', self.pose and self.pose.position),
                                ('current goal', self.goal)):
                if point is not None and not free.is_free(point[0], point[1]):
                    raise InvalidWorldError(f'{name} ({point[0]:g}, {point[1]:g}) would be '
                                            'inside an obstacle or outside the workspace')

    def reconfigure(self, config: PlannerConfig, values: Mapping, param_world: World,
                    changed: set) -> None:
        """Apply an accepted parameter change; restart the plan only if it needs it."""
        self.config, self.values, self._param_world = config, dict(values), param_world
        if changed & {'obstacles.x', 'obstacles.y', 'obstacles.radius'}:
            self._markers = None  # the latest of markers and obstacles.* wins
        if changed - OUTPUT_PARAMETERS:
            self._rebuild()  # first: a goal of the same change is checked in the new world
        if 'goal' in changed:
            if config.goal:
                self.set_goal(config.goal)
            else:
                self.clear_goal()
        elif changed & REPLAN_PARAMETERS:
            self.rollout = None
        if self.rollout is not None:
            self.rollout.set_max_points(values['path_max_poses'])

    def _check_point(self, name: str, point) -> np.ndarray:
        """Return a finite point inside the real workspace and off every real obstacle."""
        point = np.asarray(point, dtype=float).reshape(-1)
        if point.shape != (2,) or not np.all(np.isfinite(point)):
            raise InvalidWorldError(f'{name} must be two finite numbers, got {point.tolist()}')
        clearance = self.free_space.clearance(point[0], point[1])
        if clearance <= 0.0:
            raise InvalidWorldError(f'{name} ({point[0]:g}, {point[1]:g}) is '
                                    f'{self._where(point)}')
        return point

    def _where(self, point) -> str:
        """Say why ``point`` is not free: which obstacle covers it, or the workspace."""
        index = self.free_space.covering(point[0], point[1])
        if index is not None:
            centers, radii = self._marker_circles()
            return (f'inside obstacle {index} (x={centers[index, 0]:g}, '
                    f'y={centers[index, 1]:g}, radius={radii[index]:g})')
        if self.free_space.boundary_clearance(point[0], point[1]) <= 0.0:
            config = self.config
            return (f'outside the workspace (centre {list(config.workspace_center)}, radius '
                    f'{config.workspace_radius:g}, robot_radius {config.robot_radius:g})')
        return 'within robot_radius of a scan point'

    # ----------------------------------------------------------------- the control loop
    def tick(self, now: float) -> Output:
        """One control period: the stop rules of the module, else one rollout step."""
        output = self._step(now)
        if self.plant is not None:  # the simulated robot's pose at every tick, for scans
            self._history.add(now, self.plant.pose)
        return output

    def _step(self, now: float) -> Output:
        """Return the stop of the module's rules, else step the rollout once."""
        stop = self._stop_reason(now)
        if stop is not None:
            return self._hold(*stop)
        pose = self.pose
        new_plan = self.rollout is None
        if new_plan:
            self.rollout = Rollout(self.config, self.world, self.goal, pose, self.free_space,
                                   self.values['path_max_poses'], start_name='robot position',
                                   pocket=self.sphere_world.pocket)
        rollout = self.rollout
        if rollout.done:
            return self._hold(rollout.state, self._end_reason)
        tick = rollout.step(pose)
        ended = tick.state.final
        if self.plant is not None and not ended:
            self.plant.apply(tick.twist, self.config.period)
        same = tick.state is self.state and not new_plan  # else the reason names the new goal
        reason = tick.event or (self.reason if same else
                                f'{tick.state.value} towards ({self.goal[0]:.3f}, '
                                f'{self.goal[1]:.3f})')
        if ended:
            self._end_reason = reason
        self.state, self.reason = tick.state, reason
        return Output(tick.twist, tick.state, reason, tick.event, ended)

    def hold(self) -> None:
        """Stop the robot from outside (deactivated): the next command starts from rest."""
        if self.rollout is not None:
            self.rollout.hold()
        if self.plant is not None:
            self.plant.twist = STOP

    def _hold(self, state: State, reason: str) -> Output:
        """Stop the robot with a state and its reason."""
        if self.rollout is not None:
            self.rollout.hold()
        if self.plant is not None:
            self.plant.twist = STOP
        self.state, self.reason = state, reason
        return Output(STOP, state, reason)

    def _stop_reason(self, now: float) -> Optional[tuple]:
        """Return (state, reason) when the robot must not move this tick (module's order)."""
        if self.goal is None:
            if self._goal_refused:
                return State.INVALID, self._goal_refused
            return State.IDLE, 'no goal'
        values = self.values
        if self.plant is None:
            if self.odometry is None:
                return State.NO_ODOMETRY, 'waiting for the first odometry message'
            if now - self._odometry_time > values['odom_timeout']:
                return State.NO_ODOMETRY, (f'no odometry for more than odom_timeout = '
                                           f"{values['odom_timeout']:g} s")
        if self._refused:
            return State.OBSTACLES_STALE, self._refused
        stale = self._stale_source(now)
        if stale:
            return State.OBSTACLES_STALE, stale
        pose = self.pose
        contact = -0.5 * self.config.robot_radius  # covered: over half the body overlapped
        for name, point, state, limit in (('robot', pose.position, State.ROBOT_COVERED, contact),
                                          ('goal', self.goal, State.GOAL_COVERED, 0.0)):
            clearance = self.free_space.clearance(point[0], point[1])
            if clearance < limit or (clearance <= 0.0 and limit == 0.0):
                return state, (f'the {name} ({point[0]:.3f}, {point[1]:.3f}) is '
                               f'{self._where(point)}')
            # The planner starts from this point (the holonomic robot, the goal): it must be
            # free in the planner's world too.  A differential robot's plan starts at its head.
            planned_from = name == 'goal' or self.rollout is None or self.rollout.target is None
            if planned_from and self.world.clearance(np.asarray(point)) <= 0.0:
                self._rebuild()  # the world was built for where the robot or goal was then
            if planned_from and self.world.clearance(np.asarray(point)) <= 0.0:
                return state, (f'the {name} ({point[0]:.3f}, {point[1]:.3f}) is inside the '
                               'enclosing circle of overlapping obstacles')
        return None

    def _stale_source(self, now: float) -> Optional[str]:
        """Return why the obstacle data is too old to drive on, or None."""
        timeout = self.values['obstacle_timeout']
        sources = set(self.values['obstacle_sources'])
        if ObstacleSource.SCAN in sources:
            if self._scan_time is None:
                return 'waiting for the first scan'
            if timeout > 0.0 and now - self._scan_time > timeout:
                return f'no scan for more than obstacle_timeout = {timeout:g} s'
        if (ObstacleSource.MARKERS in sources and timeout > 0.0
                and self._markers_time is not None and now - self._markers_time > timeout):
            return f'no obstacles message for more than obstacle_timeout = {timeout:g} s'
        return None
