# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
The node's core: the newest data about the goal, the robot and every obstacle, and one rollout.

No rclpy here: the node converts each message into one of these calls and passes the time of
its clock (s), so every rule is tested without ROS.  The jobs are split:

* world_model.py: the obstacle inputs made into the planning world and the real free space
  (the newest-data rule, the scan memory; the map rule; the belief rule: scan_belief.py);
* robot_pose.py: where the robot is (simulated or odometry) and was (pose_history.py: the
  stamp rule, to place a scan where it was taken; the odometry stamp rule);
* stop_rules.py: when the robot must not move (the goal, odometry, stale, covered and
  enclosed rules, in that order), pure functions of the state;
* tracks.py: the markers tracked across messages (``tracking.enabled``): the moving ones
  leave the static world and go to the rollout with their velocities (its predictive safety
  check and dynamic repulsion), each tick predicted to its time; a goal that only a moving
  obstacle covers is accepted and waited for (goal_covered), not refused;
* this module: the inputs, and the tick: the stop rules, else one step of the rollout, and
  the simulated plant moves.

A stop holds the robot (a zero command, a state and its reason); it ends by itself when its
cause does: the plan goes on to the same goal.  The enclosed rule's world was built for where
the robot or the goal was then: the tick (not the rule) rebuilds it once and asks again.

One idea, the order in which one tick's jobs run and the inputs that feed them; each rule
lives in the module named above, this one only calls them (over 500 lines, most of them the
docstrings of the inputs: a split would cut one tick's order in two).
"""

from __future__ import annotations

from dataclasses import dataclass, replace
import math
from typing import Mapping, Optional

import numpy as np

from . import stop_rules
from ..config.numbers import point as point_text
from .pose_history import StampError
from .robot_pose import RobotPose
from .scan_placement import convert_scan, scan_beams, ScanJob, sensor_pose
from .tracks import MarkerTracks, MovingSources, ScanTracks
from .world_model import OBSTACLE_PARAMETERS, WorldModel
from ..config.enums import ObstacleSource, RobotSource, State
from ..config.planner_config import PlannerConfig
from ..perception.tracking import TrackerConfig
from ..robot.plant import BodyTwist, Pose2D, SimulatedPlant, start_pose, STOP
from ..fields.grid_kernel import has_navigation_field
from ..robot.rollout import Rollout
from ..world.world import InvalidWorldError, World

#: Parameters whose change restarts the plan from where the robot is (the method's own state).
REPLAN_PARAMETERS = {'method'}
#: Parameters that only the node's outputs use: they never touch the plan.
OUTPUT_PARAMETERS = {'path_max_poses', 'visualization_rate', 'max_obstacles',
                     'odom_timeout', 'obstacle_timeout', 'scan.offset',
                     'scan.cluster_tolerance'}
#: Parameters whose change moves an obstacle, the robot's size or the workspace: the robot
#: and the goal are checked against the real free space after it.
SPACE_PARAMETERS = {'obstacles.x', 'obstacles.y', 'obstacles.radius', 'robot_radius',
                    'workspace.center', 'workspace.radius'}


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
        #: Where the robot is and was (robot_pose.py).
        self.robot = RobotPose(RobotSource(values['robot.source']), start_pose(config))
        self.model = WorldModel(config, param_world)
        sources = set(values['obstacle_sources'])
        self.model.map_source = ObstacleSource.MAP in sources
        #: The belief rule (world_model.py, scan_belief.py): a lidar-only robot's grid.
        self.model.belief_source = ObstacleSource.SCAN in sources and not self.model.map_source
        self.model.window_size = values['grid.window_size']
        #: The markers tracked across messages (tracks.py), None with tracking off.
        self.tracks = MarkerTracks(TrackerConfig(
            measurement_sigma=values['tracking.position_noise'])) \
            if values.get('tracking.enabled') else None
        #: The scan's compact objects tracked (tracks.py), None with tracking.scan off.
        self.scan_tracks = ScanTracks() if values.get('tracking.scan') \
            and ObstacleSource.SCAN in set(values['obstacle_sources']) else None
        #: Both tracked sources as one moving set (tracks.py).
        self._moving = MovingSources(self.tracks, self.scan_tracks)
        self._markers_time: Optional[float] = None
        self._map_time: Optional[float] = None
        self._map_refused: Optional[str] = None  # no good map yet: why the last one was not
        self._map_notice: Optional[str] = None   # a map refused after a good one: why
        self._scan_time: Optional[float] = None
        self._refused: Optional[str] = None
        self.goal: Optional[np.ndarray] = None
        self._goal_refused: Optional[str] = None
        self.rollout: Optional[Rollout] = None
        self.state, self.reason = State.IDLE, 'no goal'
        self._end_reason = ''  # why the plan ended (kept through later stops)
        #: The background rule (_rebuild): set by a caller that builds planning worlds beside
        #: the control loop; a pending request's ``remember`` (None: no request).
        self.background = False
        self._wanted: Optional[bool] = None
        self._rebuild()

    # ----------------------------------------------------------------- what is known
    @property
    def pose(self) -> Optional[Pose2D]:
        """Return where the robot is: simulated, or the newest odometry (None before any)."""
        return self.robot.pose

    @property
    def source(self) -> RobotSource:
        """Return where the robot's pose comes from (``robot.source``)."""
        return self.robot.source

    @property
    def plant(self) -> Optional[SimulatedPlant]:
        """Return the simulated robot (robot.source simulated), or None."""
        return self.robot.plant

    @property
    def scan(self):
        """Return the newest scan's obstacles (scan_obstacles.py), or None."""
        return self.model.scan

    @property
    def memory(self):
        """Return the scan groups remembered for this goal (scan_memory.py)."""
        return self.model.memory

    @property
    def world(self) -> World:
        """Return the world the planner plans in (world_model.py)."""
        return self.model.world

    @property
    def sphere_world(self):
        """Return the built sphere world of the planning world (its pocket included)."""
        return self.model.sphere_world

    @property
    def free_space(self):
        """Return the real free space (world_model.py)."""
        return self.model.free_space

    @property
    def world_version(self) -> int:
        """Return how many times the worlds were built (a new number: a new world)."""
        return self.model.version

    def circles(self) -> tuple:
        """Return (centres, radii) of every obstacle circle, all sources (scan included)."""
        return self.model.circles()

    def _head(self) -> Optional[tuple]:
        """Return the differential plan's head (rollout.py) if it is not the robot, or None."""
        rollout = self.rollout
        if rollout is None or rollout.target is None or self.pose is None:
            return None
        head = rollout.target
        return head if math.hypot(head[0] - self.pose.x, head[1] - self.pose.y) > 0.0 else None

    def _rebuild(self, remember: bool = True, at_once: bool = False) -> None:
        """
        Rebuild the worlds of the newest data (world_model.py); the rollout takes them.

        The background rule: with ``background`` set (the node) and a scan in the world, only
        the real free space is made now (the safety check's, cheap); the planning world is
        asked for (build_request) and built beside the control loop, which plans on the
        last one until install_build takes the new one.  Without a scan (markers and
        parameters only) every build is made now, so the node's path is the CLI's.  With a
        map or the lidar belief (world_model.py) every build runs beside the loop (a grid's
        field takes up to seconds): until a world with the new goal's field is installed
        the robot holds (the planning rule).
        ``at_once``: build now whatever the rule (the enclosed rule's rebuild, rare: a world
        built for where the robot was must not stop it where it is).
        """
        model = self.model
        if self.background and not at_once and (model.scan is not None or model.map is not None
                                                or model.uses_belief()):
            model.update_free_space()
            self._wanted = remember if self._wanted is None else (self._wanted and remember)
            self._take_worlds()
            return
        model.build(self.pose.position if self.pose else None, self.goal, self._head(),
                    remember)
        self._take_worlds()

    def _take_worlds(self) -> None:
        """Give the rollout the newest planning world and real free space."""
        model = self.model
        if self.rollout is not None:
            self.rollout.reconfigure(self.config, model.world, model.free_space, model.pocket)

    def build_request(self):
        """
        Return the snapshot of a planning world asked for by the background rule, or None.

        The caller builds it (planning_builds.build_planning_world, in any thread) and gives the
        result to install_build.
        """
        if self._wanted is None:
            return None
        remember, self._wanted = self._wanted, None
        return self.model.inputs(self.pose.position if self.pose else None, self.goal,
                                 self._head(), remember)

    def install_build(self, built) -> bool:
        """Take a planning world built from build_request's snapshot (the freshness rule)."""
        if not self.model.install(built):
            return False
        self._take_worlds()
        return True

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
        self.model.clear_memory()
        if remembered or self.model.uses_grid() or self.world.clearance(goal) <= 0.0:
            # the last goal's memory goes, or a merge of the obstacles swallowed the new goal
            self._rebuild(remember=False)

    def clear_goal(self) -> None:
        """Forget the goal: the robot stops, the state is idle."""
        self.goal, self._goal_refused, self.rollout = None, None, None
        if len(self.memory):
            self.model.clear_memory()
            self._rebuild()

    def refuse_goal(self, reason: str) -> None:
        """Note a refused goal message: with no goal to keep, the state is invalid (``reason``)."""
        if self.goal is None:
            self.rollout, self._goal_refused = None, reason

    def set_markers(self, centers, radii, now: float, keys=None, stamp: float = 0.0) -> None:
        """
        Replace the marker obstacles (and the obstacles.* circles) by the newest message.

        ``keys`` (ns, id) and ``stamp`` (s, the newest header stamp; 0 = unset) feed the
        tracker (tracks.py): its moving markers leave the static world.
        """
        self._markers_time, self._refused = now, None
        tracks = self.tracks
        if tracks is not None:
            if keys is None:
                tracks.forget()
            elif tracks.update(centers, radii, keys, stamp, now).any():
                static = ~tracks.moving_mask
                centers, radii = tracks.centers[static], tracks.radii[static]
        if self.model.set_markers(centers, radii):  # a re-sent, unchanged set costs nothing
            self._rebuild()

    def set_map(self, grid, grid_space, now: float) -> None:
        """
        Replace the map by the newest good one (the map rule of world_model.py).

        ``grid_space`` is its GridFreeSpace (built with it, beside the loop): every step is
        checked against it at once (a map that covers the robot stops it: the covered rule);
        the plan goes on to the same goal on the new map's world when it is built.
        """
        self._map_time, self._map_notice, self._map_refused = now, None, None
        self.model.set_map(grid, grid_space)
        self._rebuild()

    def refuse_map(self, reason: str) -> None:
        """Note an unusable map: the last good one stays in force, the state reason says so."""
        if self.model.map is None:
            self._map_refused = reason
        else:
            self._map_notice = f'{reason}; the last good map is used'

    def moving(self, now: float):
        """Return the moving obstacles at ``now`` (markers and scan tracks: tracks.py), or None."""
        return self._moving.moving(now)

    def drawn_tracks(self) -> Optional[tuple]:
        """Return (ids, centres, velocities) of every moving track, for RViz, or None."""
        return self._moving.drawn()

    def _track(self, now: float):
        """Apply the tracks' expiry rule (moving markers back to static); return moving(now)."""
        tracks = self.tracks
        if tracks is not None and tracks.any_moving and tracks.expire(now):
            if self.model.set_markers(tracks.centers, tracks.radii):
                self._rebuild()
        return self.moving(now)

    def refuse_obstacles(self, reason: str, now: float) -> None:
        """Stop until a usable obstacle message arrives (the newest was unusable)."""
        self._refused = reason

    def set_scan(self, scan, now: float, beams: Optional[tuple] = None,
                 time: Optional[float] = None, lidar=None) -> None:
        """
        Replace the scan obstacles by the newest scan (scan_obstacles.ScanObstacles).

        ``beams`` (sensor position, beam angles, ranges with inf for no return) lets the
        scan forget the remembered groups it sees through (ScanMemory.forget_unseen).
        ``time`` (s; default ``now``) is the scan's, by the stamp rule: its compact objects
        are tracked at it (tracks.ScanTracks).  ``lidar`` (scan_belief.ScanBeams, or None)
        is written into the lidar belief by the next build (the belief rule).
        """
        self._scan_time = now
        if self.scan_tracks is not None and beams is not None:
            self.scan_tracks.update(scan, beams[0], now if time is None else time)
        self.model.set_scan(scan, beams)
        if lidar is not None:
            if self.scan_tracks is not None:  # the mover rule (tracks.py)
                lidar = self.scan_tracks.without_movers(lidar, now if time is None else time)
            self.model.add_scan(lidar)
        self._rebuild()

    def take_scan(self, ranges, angle_min: float, angle_increment: float, range_min: float,
                  range_max: float, stamp: float, now: float) -> Optional[str]:
        """
        Replace the scan obstacles by those of a LaserScan taken at time ``stamp``, now.

        scan_job places it (the stamp rule), scan_placement.convert_scan converts it.
        Return why the scan is refused (the obstacles are kept as they were, and go stale),
        or None.
        """
        job = self.scan_job(stamp, now)
        if isinstance(job, str):
            return job
        obstacles, beams = convert_scan(job, ranges, angle_min, angle_increment, range_min,
                                        range_max)
        self.set_scan(obstacles, now, beams, job.time,
                      scan_beams(job, ranges, angle_min, angle_increment, range_min, range_max))
        return None

    def scan_job(self, stamp: float, now: float):
        """
        Return the ScanJob of a scan taken at ``stamp`` (scan_placement.py), or why not.

        The sensor is placed with the robot's pose at the scan (pose_at(stamp)) and
        ``scan.offset``; with ``scan.time_source`` receive the scan's time is ``now``.  A
        stamp the history does not know is refused (the stamp rule of pose_history.py).
        """
        try:
            pose = self.pose_at(stamp, now)
        except StampError as error:
            return f'scan: {error}: scan unused'
        center, radius = self.model.workspace()
        time = now if self.values['scan.time_source'] == 'receive' else stamp
        return ScanJob(sensor_pose(pose, self.values['scan.offset']),
                       tuple(map(float, self.pose.position)), center, radius,
                       self.config.robot_radius, self.values['scan.cluster_tolerance'],
                       float(time))

    def pose_at(self, stamp: float, now: float) -> Pose2D:
        """
        Return the robot's pose at time ``stamp`` (s) by the stamp rule (robot_pose.py).

        With ``scan.time_source`` receive the time is ``now``.
        """
        if self.values['scan.time_source'] == 'receive':
            stamp = now
        return self.robot.pose_at(stamp, now)

    def set_odometry(self, pose: Pose2D, now: float,
                     stamp: Optional[float] = None) -> Optional[str]:
        """
        Take the robot's pose from odometry (robot.source odometry), stamped ``stamp``.

        The odometry stamp rule of robot_pose.py (with ``scan.time_source`` receive the
        stamp is the receipt).  Return why the pose is kept out of the pose history when
        scans use it (the scan source), else None.
        """
        receive = stamp is None or self.values['scan.time_source'] == 'receive'
        problem = self.robot.set_odometry(pose, now, None if receive else stamp,
                                          self.values['odom_timeout'])
        if ObstacleSource.SCAN not in set(self.values['obstacle_sources']):
            return None
        return problem

    def teleport(self, pose: Pose2D) -> None:
        """Move the simulated robot (initialpose); raise InvalidWorldError if refused."""
        if self.plant is not None:
            self._check_point('initialpose', pose.position)
        self.robot.teleport(pose)
        if self.rollout is not None:
            if self.rollout.done:
                self.rollout = None
            else:
                self.rollout.restart()

    # ----------------------------------------------------------------- parameters
    def check_change(self, config: PlannerConfig, values: Mapping, param_world: World,
                     changed: set) -> None:
        """Raise InvalidWorldError if a parameter change would put the robot or goal in it."""
        if not changed & SPACE_PARAMETERS:
            return
        free = self.model.changed_free_space(config, param_world, changed)
        for name, point in (('robot position', self.pose and self.pose.position),
                            ('current goal', self.goal)):
            if point is not None and not free.is_free(point[0], point[1]):
                raise InvalidWorldError(f'{name} ({point[0]:g}, {point[1]:g}) would be '
                                        'inside an obstacle or outside the workspace')

    def reconfigure(self, config: PlannerConfig, values: Mapping, param_world: World,
                    changed: set) -> None:
        """Apply an accepted parameter change; restart the plan only if it needs it."""
        self.config, self.values = config, dict(values)
        self.model.reconfigure(config, param_world, changed)
        if self.tracks is not None and changed & OBSTACLE_PARAMETERS:
            self.tracks.forget()  # the obstacles.* circles replaced the markers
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
                                    f'{self.model.where(point)}')
        return point

    # ----------------------------------------------------------------- the control loop
    def tick(self, now: float) -> Output:
        """One control period: the stop rules, else one rollout step."""
        output = self._step(now)
        self.robot.record(now)  # the simulated robot's pose at every tick, for scans
        if self._map_notice is not None:
            output = replace(output, reason=f'{output.reason} ({self._map_notice})')
        return output

    def _step(self, now: float) -> Output:
        """Return the stop of the first stop rule that holds, else step the rollout once."""
        moving = self._track(now)
        stop = self._stop(now)
        if stop is not None:
            return self._hold(*stop)
        waiting = self._moving_goal_stop(moving, now)
        pose = self.pose
        new_plan = self.rollout is None
        if new_plan:
            self.rollout = Rollout(self.config, self.world, self.goal, pose, self.free_space,
                                   self.values['path_max_poses'], start_name='robot position',
                                   pocket=self.model.pocket)
        rollout = self.rollout
        if rollout.done:
            return self._hold(rollout.state, self._end_reason)
        if moving is not rollout.moving:  # a new prediction (tracks.py), or none now
            rollout.set_moving(moving)
        if waiting is not None:
            return self._wait(*waiting)
        tick = rollout.step(pose, self.robot.age(now))
        if tick.event and 'stalled' in tick.event:
            self.model.stalled = True  # the belief rule: the next build recomputes the field
        ended = tick.state.final
        if not ended:
            self.robot.drive(tick.twist, self.config.period)
        same = tick.state is self.state and not new_plan  # else the reason names the new goal
        reason = tick.event or (self.reason if same else
                                f'{tick.state.value} towards {point_text(self.goal)}')
        if ended:
            self._end_reason = reason
        self.state, self.reason = tick.state, reason
        return Output(tick.twist, tick.state, reason, tick.event, ended)

    def hold(self) -> None:
        """Stop the robot (deactivated, or a stop rule): the next command starts from rest."""
        if self.rollout is not None:
            self.rollout.hold()
        self.robot.hold()

    def _hold(self, state: State, reason: str) -> Output:
        """Hold the robot with a state and its reason."""
        self.hold()
        self.state, self.reason = state, reason
        return Output(STOP, state, reason)

    def _wait(self, state: State, reason: str) -> Output:
        """
        Wait for a moving obstacle to leave the goal (the wait rule of rollout.py).

        The robot holds, unless an obstacle is about to run into it: then it moves out of
        its way (Rollout.wait), still in ``state``.
        """
        twist = self.rollout.wait(self.pose)
        if twist.linear_x == 0.0 and twist.linear_y == 0.0:
            self.robot.hold()
        self.robot.drive(twist, self.config.period)
        self.state, self.reason = state, reason
        return Output(twist, state, reason)

    def _moving_goal_stop(self, moving, now: float) -> Optional[tuple]:
        """Return goal_covered while a moving obstacle covers the goal (stop_rules), or None."""
        if moving is None:
            return None
        return stop_rules.moving_covered_rule(self.goal, moving, self.config.robot_radius,
                                              lambda: self._moving.keys(now))

    def _stop(self, now: float) -> Optional[tuple]:
        """
        Return (state, reason) of the first stop rule that holds (stop_rules.py), or None.

        Part of the tick, not a query: when the enclosed rule holds for the robot or the
        goal, the worlds are rebuilt once (for where they are now) and the rule asked again.
        """
        values = self.values
        stop = (stop_rules.goal_rule(self.goal, self._goal_refused)
                or stop_rules.odometry_rule(self.plant is not None, self.robot.odometry_time, now,
                                            values['odom_timeout'])
                or stop_rules.stale_rule(self._refused or self._map_refused,
                                         values['obstacle_sources'],
                                         self._scan_time, self._markers_time, now,
                                         values['obstacle_timeout'], self._map_time))
        if stop is not None:
            return stop
        points = (('robot', self.pose.position, State.ROBOT_COVERED),
                  ('goal', self.goal, State.GOAL_COVERED))
        for name, point, state in points:
            stop = stop_rules.covered_rule(name, point, state, self.free_space,
                                           self.config.robot_radius, self.model.where)
            if stop is not None:
                return stop
        if self.rollout is None and self.model.uses_grid() \
                and not has_navigation_field(self.world, self.goal):
            # the planning rule: the map's field of a new goal or map is computed beside the
            # loop (the background rule); the robot holds until it is installed
            of = 'the lidar belief' if self.model.uses_belief() else 'the map'
            return State.PLANNING, (f'computing the navigation function of {of} for the '
                                    f'goal {point_text(self.goal)}, beside the control loop')
        for name, point, state in points:
            # The planner starts from this point (the holonomic robot, the goal): it must be
            # free in the planner's world too.  A differential robot's plan starts at its head.
            if name == 'goal' or self.rollout is None or self.rollout.target is None:
                if stop_rules.enclosed_rule(name, point, state, self.world) is not None:
                    self._rebuild(at_once=True)  # rare: a world built for where it was
                    stop = stop_rules.enclosed_rule(name, point, state, self.world)
                    if stop is not None:
                        return stop
        return None
