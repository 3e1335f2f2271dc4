# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
The planner node's input intake: obstacle messages, scans and odometry to the Navigator.

``Inputs`` is owned by one PlannerNode (planner_node.py), whose navigator, parameters, clock
and logger it uses; the node subscribes its callbacks and calls ``take_pending`` each tick.

The newest-message rule: of the obstacle messages and scans that come within one control
period, only the newest is decoded, by the next tick, so the control rate holds under any
flood; both come serialized, and one too large is refused from its length, undecoded (the
marker count against max_obstacles; the scan size rule of conversions.py).

The background rule (navigation/navigator.py): the tick only places a scan (its stamp and
frame read from the CDR header, the pose at the stamp); decoding and converting it, and
building the planning world with it, run in the background worker (background.py), and a
later tick takes the results.  Until then the robot plans on the last world; its real free
space (the safety check's) is the newest scan's as soon as the scan is converted.

The process rule (background.py): a map's decoding (its GridFreeSpace: a distance
transform) and a grid planning world's build (its GridWorld and the goal's field:
planning_builds.grid_planning_world), or a lidar belief's, run in the heavy lane's worker
process, so that scipy never holds the control loop's interpreter; what is cheap stays in
the thread: a sphere world's build, and a grid build's planning grid (the map with the
circles), which the same-grid rule (planning_builds.py) compares with the world in use before
any field is computed.  A failed job (or a worker process that died) is reported; the last
map and world stay.

The scan lane (background.py's lane rule).  A scan's decoding and conversion (numpy C code:
about 7 ms for 10^4 noisy beams, which held the interpreter from the tick in the thread) run
in a worker process of their own, SCAN_LANE: the serialized scan and its ScanJob go there,
the obstacles and beams come back.  It never waits behind a map's or a belief's build
(seconds), so the real free space is the newest scan's as soon as it is converted; of the
scans that come meanwhile the newest waits (the newest-message rule).  The lane's worker is
niced less than the heavy one (SCAN_WORKER_NICENESS: the control loop first, the scans
before the builds) and started at configure when ``scan`` is an obstacle source.  A
conversion that fails, or a scan worker that dies (replaced at once), is reported and the
scan unused: the obstacles go stale after obstacle_timeout, as when the lidar stops.
"""

from __future__ import annotations

import functools
from typing import Optional

from nav_msgs.msg import OccupancyGrid as OccupancyGridMessage, Odometry
from rclpy.serialization import deserialize_message
from sensor_msgs.msg import LaserScan
from visualization_msgs.msg import MarkerArray

from . import cdr_reader as cdr
from . import conversions
from .background import Background, Isolated, Lane
from .conversions import MessageError
from .marker_obstacles import obstacles_from_serialized
from ..navigation.scan_placement import convert_scan, scan_beams, ScanJob
from ..navigation.planning_builds import (build_planning_world, BuildInputs, grid_built,
                                          grid_planning_world, planning_grid,
                                          reused_grid_world)

#: The background worker's kinds of job, the first served first (background.py).
SCAN_JOB, MAP_JOB, WORLD_JOB = 'scan', 'map', 'world'
#: The modules of the worker process's jobs, imported when it starts (with a map source).
WORKER_MODULES = (__name__, 'apf_planner.navigation.planning_builds')
#: The scans' worker process (the scan lane), and the modules it imports when it starts.
SCAN_LANE = 'scan'
SCAN_MODULES = (__name__,)
#: The scan lane's niceness (added to the node's): below the heavy lane's (WORKER_NICENESS),
#: so that the newest scan is converted before a build goes on, above 0 (the control loop).
SCAN_WORKER_NICENESS = 1

#: Warnings about input that repeats at the input's rate are throttled to one per this (s).
THROTTLE = 2.0


class Inputs:
    """Keep the newest obstacle message and scan for the next tick; take odometry at once."""

    def __init__(self, node) -> None:
        """Take input for ``node`` (a PlannerNode: its navigator, parameters, clock, logger)."""
        self._node = node
        self._obstacle_count = None
        #: The newest obstacle message and scan not yet handed to the Navigator (with their
        #: receipt times): each tick takes them (take_pending).
        self.pending_obstacles: Optional[tuple] = None
        self.pending_scan: Optional[tuple] = None
        self.pending_map: Optional[tuple] = None
        #: The background worker (the background rule), from start_background.
        self.background: Optional[Background] = None

    def start_background(self) -> None:
        """Start the background worker (the node's configure); the Navigator uses it."""
        self.stop_background()
        sources = set(self._node._values['obstacle_sources'])
        self.background = Background(
            (SCAN_JOB, MAP_JOB, WORLD_JOB),
            preload=WORKER_MODULES if 'map' in sources else None,
            lanes={SCAN_LANE: Lane(SCAN_WORKER_NICENESS,
                                   SCAN_MODULES if 'scan' in sources else None)})
        self._node._navigator.background = True

    def stop_background(self) -> None:
        """Stop the background worker; never waits (a job under way is dropped)."""
        if self.background is not None:
            self.background.stop()
            self.background = None

    def get_logger(self):
        """Return the node's logger."""
        return self._node.get_logger()

    def clear(self) -> None:
        """Forget the pending obstacle message and scan."""
        self.pending_obstacles = self.pending_scan = self.pending_map = None

    def on_obstacles(self, serialized: bytes) -> None:
        """Keep the newest obstacle message (and when it came) for the next tick."""
        self.pending_obstacles = (serialized, self._node._now())

    def on_map(self, serialized: bytes) -> None:
        """Keep the newest map, serialized (and when it came), for the next tick."""
        self.pending_map = (serialized, self._node._now())

    def on_scan(self, serialized: bytes) -> None:
        """Keep the newest scan, serialized (and when it came), for the next tick."""
        self.pending_scan = (serialized, self._node._now())

    def take_pending(self) -> None:
        """
        Hand the Navigator the newest obstacle message and scan that came since the last tick.

        A message superseded within one control period is never decoded: at 500 obstacle
        messages per second the world is rebuilt at most once per tick and source, so the
        newest data always wins and the control rate holds.  (Goals, initial poses and
        parameter changes that come in between are checked against the world of the last
        tick.)
        """
        if self.pending_obstacles is not None:
            (serialized, received), self.pending_obstacles = self.pending_obstacles, None
            self._take_obstacles(serialized, received)
        if self.pending_scan is not None:
            (serialized, received), self.pending_scan = self.pending_scan, None
            self._take_scan(serialized, received)
        if self.pending_map is not None:
            (serialized, received), self.pending_map = self.pending_map, None
            self._take_map(serialized, received)
        if self.background is not None:
            self._take_background()

    def _take_background(self) -> None:
        """
        Take the background worker's results, and hand it the next planning world to build.

        A converted scan goes to the Navigator (its real free space at once, the planning
        world asked for); a built world is installed (the freshness rule of world_model.py).
        """
        background, navigator = self.background, self._node._navigator
        result = background.take(SCAN_JOB)
        if result is not None:
            self._use_scan(*((result, None, None) if isinstance(result, Exception) else result))
        result = background.take(MAP_JOB)
        if result is not None:
            self._use_map(*((result, None) if isinstance(result, Exception) else result))
        built = background.take(WORLD_JOB)
        if isinstance(built, Exception):
            self.get_logger().error(f'planning world: building failed ({built!r}): the last '
                                    'world kept', throttle_duration_sec=THROTTLE)
        elif built is not None:
            navigator.install_build(built)
        if not background.busy(WORLD_JOB):
            request = navigator.build_request()
            if request is not None:
                background.submit(WORLD_JOB, functools.partial(world_job, request))

    def _take_map(self, serialized: bytes, now: float) -> None:
        """
        Hand the newest map to the background worker (decoded, checked, its free space made).

        A map too large for map.max_cells is refused from its length, undecoded.
        """
        values = self._node._values
        why = conversions.map_size_problem(len(serialized), values['map.max_cells'])
        if why is not None:
            return self._use_map(why, now)
        config, max_cells = self._node._config, values['map.max_cells']
        if self.background is None:
            return self._use_map(decoded_map(serialized, config, max_cells), now)
        self.background.submit(MAP_JOB, Isolated(decoded_map, serialized, config, max_cells,
                                                 then=lambda outcome: (outcome, now)))

    def _use_map(self, outcome, received: float) -> None:
        """Give the Navigator a decoded map, or say why not (the last good map stays)."""
        navigator = self._node._navigator
        if isinstance(outcome, Exception):
            outcome = f'map: decoding failed ({outcome!r})'
        if isinstance(outcome, str):
            self.get_logger().warning(f'{outcome}: map unused', throttle_duration_sec=THROTTLE)
            return navigator.refuse_map(f'{outcome}: map unused')
        grid, grid_space = outcome
        navigator.set_map(grid, grid_space, received)
        height, width = grid.shape
        self.get_logger().info(f'map: {width} x {height} cells of {grid.resolution:g} m '
                               f'from ({grid.origin[0]:g}, {grid.origin[1]:g})')

    def _use_scan(self, outcome, received: float, time: float) -> None:
        """Give the Navigator a scan converted at ``time`` (s), or say why not (it goes stale)."""
        if isinstance(outcome, str):
            return self.get_logger().warning(outcome, throttle_duration_sec=THROTTLE)
        if isinstance(outcome, Exception):
            return self.get_logger().error(f'scan: conversion failed ({outcome!r}): scan '
                                           'unused', throttle_duration_sec=THROTTLE)
        obstacles, beams, lidar = outcome
        self._node._navigator.set_scan(obstacles, received, beams, time, lidar)

    def _take_obstacles(self, serialized: bytes, now: float) -> None:
        """
        Take an obstacle set, marker by marker.

        The count is checked before anything is decoded, and only the fields an obstacle
        needs are read from the CDR (cdr.marker_columns): 10^4 markers cost the control
        loop a few tens of milliseconds, not the half second of deserialize_message.
        """
        limit = self._node._values['max_obstacles']
        try:
            count = cdr.marker_count(serialized)
            if count > limit:
                raise MessageError(f'obstacles: {count} markers, more than max_obstacles = '
                                   f'{limit}: message refused, robot stopped until a usable '
                                   'one arrives')
            result = obstacles_from_serialized(
                serialized, self._node._config.frame_id,
                lambda data: deserialize_message(data, MarkerArray))
        except MessageError as error:
            self.get_logger().warning(str(error), throttle_duration_sec=THROTTLE)
            return self._node._navigator.refuse_obstacles(str(error), now)
        for problem in result.problems[:3]:
            self.get_logger().warning(f'obstacles: {problem}: dropped, the other markers used',
                                      throttle_duration_sec=THROTTLE)
        if result.duplicates:
            self.get_logger().warning(f'obstacles: {result.duplicates} repeated (ns, id): the '
                                      'last of each is used (as RViz)', once=True)
        self._node._navigator.set_markers(result.centers, result.radii, now, result.keys,
                                          result.stamp)
        count = (len(result.radii), self._node._navigator.world.num_obstacles)
        log = self.get_logger().info if count != self._obstacle_count else \
            self.get_logger().debug
        self._obstacle_count = count
        log(f'obstacles: {count[0]} received ({count[1]} in the planning world)')

    def _take_scan(self, serialized: bytes, now: float) -> None:
        """
        Place the newest scan and hand its conversion to the background worker.

        A scan too large (the scan size rule) is dropped with a warning, never decoded: the
        obstacles go stale after obstacle_timeout, as when the lidar stops.  The frame and
        the stamp are read from the CDR header: a scan of another frame, or one the stamp
        rule refuses, costs nothing more.
        """
        why = conversions.scan_size_problem(len(serialized))
        if why is None:
            try:
                stamp, frame_id = cdr.header_of(serialized, 'scan')
                why = conversions.frame_problem(frame_id, self._node._values['scan.frame_id'])
            except cdr.UnsupportedEncoding as error:
                why = f'scan: message cannot be decoded ({error}): scan unused'
            except MessageError as error:
                why = f'{error}: scan unused'
        navigator = self._node._navigator
        if why is None and navigator.pose is None:
            why = 'scan: no robot pose yet: scan unused'
        if why is None:
            job = navigator.scan_job(stamp, now)
            why = job if isinstance(job, str) else None
        if why is not None:
            return self.get_logger().warning(why, throttle_duration_sec=THROTTLE)
        if self.background is None:
            return self._use_scan(decoded_scan(serialized, job), now, job.time)
        self.background.submit(SCAN_JOB, Isolated(decoded_scan, serialized, job, lane=SCAN_LANE,
                                                  then=lambda outcome: (outcome, now, job.time)))

    def on_odometry(self, message: Odometry) -> None:
        """Take the robot's pose from odom (robot.source odometry)."""
        try:
            pose = conversions.pose_from_odometry(message, self._node._config.frame_id)
        except MessageError as error:
            return self.get_logger().warning(f'{error}: odometry unused (set frame_id to the '
                                             'odometry frame to plan in it)',
                                             throttle_duration_sec=THROTTLE)
        stamp = message.header.stamp.sec + 1e-9 * message.header.stamp.nanosec
        why = self._node._navigator.set_odometry(pose, self._node._now(), stamp)
        if why is not None:
            self.get_logger().warning(why, throttle_duration_sec=THROTTLE)


def decoded_scan(serialized: bytes, job: ScanJob):
    """
    Decode a placed scan and convert it (any thread): (obstacles, beams, lidar), or why not.

    The beams and their geometry are checked on the decoded message (conversions.py);
    the conversion is navigation/scan_placement.convert_scan; ``lidar`` its beams for the
    lidar belief (scan_placement.scan_beams).
    """
    try:
        message = deserialize_message(serialized, LaserScan)
    except Exception as error:  # noqa: B902 - rmw's errors on a corrupt message
        return f'scan: message cannot be decoded ({error}): scan unused'
    why = conversions.beams_problem(message) or conversions.geometry_problem(message)
    if why is not None:
        return why
    geometry = (message.angle_min, message.angle_increment, message.range_min,
                message.range_max)
    return convert_scan(job, message.ranges, *geometry) + (
        scan_beams(job, message.ranges, *geometry),)


def decoded_map(serialized: bytes, config, max_cells: int):
    """
    Decode and check a map (any thread): (OccupancyGrid, its real free space), or why not.

    The free space is the map's GridWorld's (world/grid_world.py: its occupied cells by
    grid.occupied_thresh and grid.unknown_is_free, and its edge).
    """
    try:
        message = deserialize_message(serialized, OccupancyGridMessage)
    except Exception as error:  # noqa: B902 - rmw's errors on a corrupt message
        return f'map: message cannot be decoded ({error})'
    try:
        grid = conversions.grid_from_map(message, config.frame_id, max_cells)
    except MessageError as error:
        return str(error)
    return grid, config.grid_world(grid).free_space


def world_job(request: BuildInputs):
    """
    Build a snapshot's planning world (the background thread's job; the process rule).

    A sphere world is built here; a grid world's planning grid is made here and, unless the
    world in use has it (the same-grid rule), its world and field are built in the worker
    process (an Isolated), the BuiltWorld made of them back here.  A lidar belief's world
    (the belief rule: the scans written in, its field when needed) is built in the worker.
    """
    if request.belief is not None:
        return Isolated(build_planning_world, request)
    if request.grid is None:
        return build_planning_world(request)
    grid = planning_grid(request)
    world = reused_grid_world(request, grid)
    if world is not None:
        return grid_built(request, world)
    return Isolated(grid_planning_world, request.config, grid, request.goal,
                    then=functools.partial(grid_built, request))
