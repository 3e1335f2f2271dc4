# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
One goal driven on a grid map through the node's rollout: the map known, or lidar only.

``run_on_grid`` loops the rollout (robot/rollout.py) on the simulated plant, as plan_path does,
in a GridWorld (world/grid_world.py).  Rules:

* **map known**: the belief is the map; the world is built once.
* **lidar only**: the belief starts all UNKNOWN over the map's extent (unknown is free: the
  robot plans optimistically and explores); a simulated LDS-01 scan (sim/grid_lidar.py: 360
  beams, 0.12-3.5 m, ray-cast on the true map, plus ``extra_disks``) is written into it
  (world/grid_belief.integrate_scan) every ``scan_period`` (0.1 s, 10 Hz) of simulated
  time, the first before the robot moves.  When the belief's obstacles change the world is
  rebuilt (the clearance field and the safety check's shapes: the APF and every step see the
  newest scan) and the rollout goes on in it (``Rollout.reconfigure``: no restart).  The
  navigation function is rebuilt by ``replan``:
  ``'scan'``: on every change; ``'blocked'``: only when its path from the robot (the
  steepest descent over the cells: fields/field_path.py, the blocked rule) crosses a cell
  that is no longer free, else it is kept (``GridWorld.updated(keep_fields=True)``); and
  always when the plan stalled (an escape held still for a window) since the last build:
  then at the next scan the world and its field are rebuilt even if the belief did not
  change (the node's belief rule: navigator.py marks the model stalled, its next build
  recomputes the field).  The blocked rule follows the field's path over the cells, the
  robot its interpolated descent: an obstacle beside the one may stand on the other (a
  pillar not on the map, benchmarks/results/maps_known_extra.md), and only the stall tells.
* **map known + obstacles not on the map**: ``known_map`` (the published map; ``truth`` is
  the world as it is, with more on it, e.g. sim/unmapped.unmapped_obstacles) or
  ``extra_disks`` with ``lidar=False``: the belief starts as the map (``known_map``, else
  ``truth``) and the scans of the truth are written in (the newest scan wins), the rest as
  lidar only.
* **a real base** (``held``: its seed): the robot is sim/real_base.HeldCommandBase (commands
  held, late or lost; odometry at 50 Hz and late): the rollout steps from the newest
  odometry with its age, the scans are taken from that pose (the true pose at its stamp).
* the truth: every pose's clearance against the true map and the extra disks
  (sim/grid_clearance.true_clearance, exact squares) is measured after the run: the
  rollout's poses, or with a real base its whole motion (every 2 ms).
"""

from __future__ import annotations

from dataclasses import dataclass, field
import math
import time
from typing import Optional

import numpy as np

from .grid_clearance import true_clearance
from .grid_lidar import LDS01_BEAMS, LDS01_RANGE_MAX, LDS01_RANGE_MIN, simulate_grid_scan
from ..config.planner_config import PlannerConfig
from ..fields.field_path import field_blocked
from ..fields.grid_kernel import navigation_field
from .real_base import HeldCommandBase, stop_and_coast
from ..robot.plant import Pose2D, SimulatedPlant
from ..robot.rollout import Rollout
from ..world.grid_belief import integrate_scan, occupied_mask
from ..world.grid_world import GridWorld
from ..world.occupancy import OccupancyGrid, UNKNOWN

#: The LDS-01's scan period (s): 10 Hz.
SCAN_PERIOD = 0.1
#: A run ends after this many times the ticks that the grid shortest path takes at max_speed
#: and SLACK_TICKS more (a bound of the benchmark, not of the planner).
TIME_FACTOR = 4.0
SLACK_TICKS = 2000


@dataclass
class GridRun:
    """The outcome of one run: status, path, truth, the work the field took."""

    status: str
    points: np.ndarray
    length: float
    ticks: int
    events: list = field(default_factory=list)
    min_clearance: float = math.inf
    world_builds: int = 1
    field_builds: int = 1
    build_seconds: list = field(default_factory=list)

    @property
    def reached(self) -> bool:
        """Return whether the robot reached the goal."""
        return self.status == 'reached'


def path_blocked(world: GridWorld, new: GridWorld, goal, position) -> bool:
    """Return whether the old field's path from ``position`` crosses a cell not free in ``new``."""
    return field_blocked(navigation_field(world, goal), new, position)


def unknown_like(grid: OccupancyGrid) -> OccupancyGrid:
    """Return an all-UNKNOWN grid of ``grid``'s shape, resolution and origin."""
    return OccupancyGrid(np.full(grid.shape, UNKNOWN, dtype=np.int8), grid.resolution,
                         grid.origin)


def scan_into(belief: OccupancyGrid, truth: OccupancyGrid, pose: Pose2D,
              extra_disks=None) -> OccupancyGrid:
    """Return the belief with one simulated LDS-01 scan from ``pose`` written in."""
    ranges = simulate_grid_scan(truth, (pose.x, pose.y, pose.yaw), extra_disks=extra_disks)
    angles = 2.0 * np.pi * np.arange(LDS01_BEAMS) / LDS01_BEAMS
    return integrate_scan(belief, (pose.x, pose.y, pose.yaw), angles, ranges,
                          LDS01_RANGE_MIN, LDS01_RANGE_MAX)


def run_on_grid(config: PlannerConfig, truth: OccupancyGrid, start, goal,
                lidar: bool = False, replan: str = 'blocked', extra_disks=None,
                max_ticks: Optional[int] = None, start_yaw: float = 0.0,
                belief: Optional[OccupancyGrid] = None,
                held: Optional[int] = None,
                known_map: Optional[OccupancyGrid] = None) -> GridRun:
    """
    Drive from ``start`` to ``goal`` on ``truth`` (the module's rules); return the run.

    ``belief``: the lidar's first belief (default: all UNKNOWN like ``truth``), e.g. at
    another resolution.  ``held``: the seed of a real base (None: the ideal plant).
    ``known_map``: the map the planner is given when it is not ``truth`` (not with ``lidar``).
    """
    if replan not in ('blocked', 'scan'):
        raise ValueError(f"replan must be 'blocked' or 'scan', got {replan!r}")
    if lidar and known_map is not None:
        raise ValueError('lidar only has no known map')
    pose = Pose2D(float(start[0]), float(start[1]), start_yaw)
    sensing = lidar or extra_disks is not None or known_map is not None
    goal = np.asarray(goal, dtype=float)
    model = _BeliefWorld(config, truth, goal, pose, first_belief(truth, lidar, belief, known_map),
                         sensing, replan, extra_disks)
    rollout = Rollout(config, model.world, goal, pose)
    robot = _Robot(pose, config.period, held)
    if max_ticks is None:
        max_ticks = tick_budget(config, start, goal)
    status, events = _drive(config, rollout, robot, model, max_ticks)
    points = robot.positions(rollout)
    return GridRun(status, points, rollout.length, rollout.ticks, events,
                   run_clearance(truth, config.robot_radius, points, extra_disks),
                   model.world_builds, model.field_builds, model.builds)


def first_belief(truth: OccupancyGrid, lidar: bool, belief: Optional[OccupancyGrid],
                 known_map: Optional[OccupancyGrid]) -> OccupancyGrid:
    """Return the first belief: with lidar all UNKNOWN (or ``belief``), else the map."""
    if lidar:
        return unknown_like(truth) if belief is None else belief
    return truth if known_map is None else known_map


def tick_budget(config: PlannerConfig, start, goal) -> int:
    """Return the ticks a run may take: TIME_FACTOR times the straight line's, SLACK_TICKS more."""
    line = math.hypot(goal[0] - start[0], goal[1] - start[1])
    return int(TIME_FACTOR * 3.0 * line / config.drive_step) + SLACK_TICKS


class _BeliefWorld:
    """The planner's belief and its GridWorld: the scans written in, the world rebuilt (rules)."""

    def __init__(self, config: PlannerConfig, truth: OccupancyGrid, goal: np.ndarray,
                 pose: Pose2D, belief: OccupancyGrid, sensing: bool, replan: str,
                 extra_disks) -> None:
        """Take the first scan from ``pose`` (when sensing) and build the world and its field."""
        self.config, self.truth, self.goal = config, truth, goal
        self.sensing, self.replan, self.extra_disks = sensing, replan, extra_disks
        self.belief = scan_into(belief, truth, pose, extra_disks) if sensing else belief
        clock = time.perf_counter()
        self.world = config.grid_world(self.belief)
        navigation_field(self.world, goal)
        self.builds = [time.perf_counter() - clock]
        self.world_builds = self.field_builds = 1
        self.stalled = False       # the plan stalled since the last build (the stall rule)
        self.scan_ticks = max(1, int(round(SCAN_PERIOD * config.control_rate)))

    def scan(self, tick_index: int, pose: Pose2D) -> bool:
        """
        At a scan tick write a scan from ``pose`` in; return whether the world was rebuilt.

        The world is rebuilt when the belief's obstacles changed or the plan stalled; its
        field by ``replan`` (the module's rules).
        """
        if not (self.sensing and tick_index and tick_index % self.scan_ticks == 0):
            return False
        self.belief = scan_into(self.belief, self.truth, pose, self.extra_disks)
        world = self.world
        changed = not np.array_equal(world.mask, occupied_mask(
            self.belief, world.occupied_thresh_percent, world.unknown_is_free))
        if not (changed or self.stalled):
            return False
        clock = time.perf_counter()
        new = world.updated(self.belief, keep_fields=True)
        if self.replan == 'scan' or self.stalled or path_blocked(world, new, self.goal,
                                                                 pose.position):
            new = world.updated(self.belief)
            navigation_field(new, self.goal)
            self.field_builds += 1
        self.builds.append(time.perf_counter() - clock)
        self.world, self.stalled = new, False
        self.world_builds += 1
        return True

    def saw(self, event: str) -> None:
        """Note a stall in a tick's event (the stall rule: the next scan rebuilds the field)."""
        self.stalled = self.stalled or (self.sensing and 'stalled' in event)


class _Robot:
    """The robot driven: the ideal plant, or a real base (``held``) whose odometry it takes."""

    def __init__(self, pose: Pose2D, period: float, held: Optional[int]) -> None:
        """Start at ``pose``; ``held``: the real base's seed (None: the ideal plant)."""
        self.period = period
        self.plant = SimulatedPlant(pose)
        self.base = None if held is None else HeldCommandBase(pose, period, seed=held)
        self.age = 0.0
        self.now = 0.0

    def sense(self, tick_index: int) -> None:
        """Advance a real base to the tick; take its newest odometry and its age (the plant)."""
        if self.base is not None:
            self.now = tick_index * self.period
            self.base.advance(self.now)
            odometry, stamp = self.base.odometry(self.now)
            self.plant.pose, self.age = odometry, self.now - stamp  # what the planner knows

    def send(self, twist) -> None:
        """Drive the twist: the ideal plant moves one period, a real base gets the command."""
        if self.base is None:
            self.plant.apply(twist, self.period)
        else:
            self.base.send(twist, self.now)

    def positions(self, rollout: Rollout) -> np.ndarray:
        """Return the positions measured: the rollout's, or a real base's whole motion."""
        points = np.array(rollout.points)
        if self.base is not None:
            stop_and_coast(self.base, self.now)
            points = self.base.positions()
        return points


def _drive(config: PlannerConfig, rollout: Rollout, robot: _Robot, model: _BeliefWorld,
           max_ticks: int) -> tuple:
    """Tick the rollout until its state is final or ``max_ticks``; return (status, events)."""
    events = []
    for tick_index in range(max_ticks):
        robot.sense(tick_index)
        if model.scan(tick_index, robot.plant.pose):
            rollout.reconfigure(config, model.world)
        tick = rollout.step(robot.plant.pose, robot.age)
        if tick.event:
            events.append(tick.event)
            model.saw(tick.event)
        if tick.state.final:
            return tick.state.value, events
        robot.send(tick.twist)
    return 'timeout', events


def run_clearance(truth: OccupancyGrid, robot_radius: float, points: np.ndarray,
                  extra_disks=None) -> float:
    """Return the least true clearance of the body at ``points``: the map and the extra disks."""
    clearance = true_clearance(truth, robot_radius, points)
    if extra_disks is not None:
        centres, radii = extra_disks
        centres = np.asarray(centres, dtype=float).reshape(-1, 2)
        gaps = np.hypot(points[:, None, 0] - centres[None, :, 0],
                        points[:, None, 1] - centres[None, :, 1]) - np.asarray(radii)[None]
        clearance = np.minimum(clearance, gaps.min(axis=1) - robot_radius)
    return float(clearance.min())
