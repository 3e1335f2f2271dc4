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
    if lidar:
        belief = unknown_like(truth) if belief is None else belief
    else:
        belief = truth if known_map is None else known_map
    if sensing:
        belief = scan_into(belief, truth, pose, extra_disks)
    clock = time.perf_counter()
    world = config.grid_world(belief)
    goal = np.asarray(goal, dtype=float)
    navigation_field(world, goal)
    builds = [time.perf_counter() - clock]
    rollout = Rollout(config, world, goal, pose)
    plant = SimulatedPlant(pose)
    base = None if held is None else HeldCommandBase(pose, config.period, seed=held)
    age = 0.0
    scan_ticks = max(1, int(round(SCAN_PERIOD * config.control_rate)))
    if max_ticks is None:
        line = math.hypot(goal[0] - start[0], goal[1] - start[1])
        max_ticks = int(TIME_FACTOR * 3.0 * line / config.drive_step) + SLACK_TICKS
    events, world_builds, field_builds = [], 1, 1
    stalled = False            # the plan stalled since the last build (the stall rule)
    status = 'timeout'
    now = 0.0
    for tick_index in range(max_ticks):
        if base is not None:
            now = tick_index * config.period
            base.advance(now)
            odometry, stamp = base.odometry(now)
            plant.pose, age = odometry, now - stamp  # the plant: what the planner knows
        if sensing and tick_index and tick_index % scan_ticks == 0:
            belief = scan_into(belief, truth, plant.pose, extra_disks)
            changed = not np.array_equal(world.mask, occupied_mask(
                belief, world.occupied_thresh_percent, world.unknown_is_free))
            if changed or stalled:
                clock = time.perf_counter()
                new = world.updated(belief, keep_fields=True)
                if replan == 'scan' or stalled or path_blocked(world, new, goal,
                                                               plant.pose.position):
                    new = world.updated(belief)
                    navigation_field(new, goal)
                    field_builds += 1
                builds.append(time.perf_counter() - clock)
                world, world_builds, stalled = new, world_builds + 1, False
                rollout.reconfigure(config, world)
        tick = rollout.step(plant.pose, age)
        if tick.event:
            events.append(tick.event)
            stalled = stalled or (sensing and 'stalled' in tick.event)
        if tick.state.final:
            status = tick.state.value
            break
        if base is None:
            plant.apply(tick.twist, config.period)
        else:
            base.send(tick.twist, now)
    points = np.array(rollout.points)
    if base is not None:
        stop_and_coast(base, now)
        points = base.positions()
    disks = [] if extra_disks is None else [extra_disks]
    clearance = true_clearance(truth, config.robot_radius, points)
    for centres, radii in disks:
        centres = np.asarray(centres, dtype=float).reshape(-1, 2)
        gaps = np.hypot(points[:, None, 0] - centres[None, :, 0],
                        points[:, None, 1] - centres[None, :, 1]) - np.asarray(radii)[None]
        clearance = np.minimum(clearance, gaps.min(axis=1) - config.robot_radius)
    return GridRun(status, points, rollout.length, rollout.ticks, events,
                   float(clearance.min()), world_builds, field_builds, builds)
