# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
The world model: the newest obstacle inputs made into the planning world and the real space.

The newest-data rule.  The obstacle circles are those of the ``obstacles.*`` parameters until
a markers message arrives (then the latest of the two wins), plus those of the newest scan;
each input replaces only what came from the same source, so the newest data about each
obstacle always wins.

The planning world.  The circles are made into a valid sphere world for the planner
(sphere_world.py: overlapping circles merged into an enclosing one, the workspace grown over
straddling ones, circles outside ignored), the robot, the goal and the differential plan's
head kept free.  A scan circle is grown by SCAN_MARGIN.  The planning world (never the
safety check) also holds the scan groups remembered for the current goal, so that a U seen
whole stays one obstacle where the lidar sees it in parts: a planning obstacle merged from two
or more circles of the newest scan and nothing else (never from markers, which are complete
sets, nor from a remembered circle), or a pocket of scan circles (scan_memory.py); the newest
scan keeps only those it is consistent with, those holding one of its points through which it
sees no way as wide as the robot.  The robot's pocket, if any, goes to the planner
(sphere_world.py rule 2d, hybrid.py rule 4b).

The real free space.  Every step is checked against the real shapes (free_space.py): the
circles as received, and what the lidar saw (its polylines; its circles are the planner's
conservative belief, not observed geometry).

The map rule.  With a map (obstacle_sources map, set_map) the workspace is the map: the real
free space is the map's occupied cells and its edge (grid_world.GridFreeSpace) combined with
the markers and the scan's polylines (free_space.CombinedFreeSpace), and with
navigation.function grid or auto the planning world is a GridWorld: the map with the marker
and scan circles occupied (those that would cover the robot, the goal or the plan's head
left out, as the sphere world keeps them free), and the build computes the goal's grid
navigation function with it (fields/grid_kernel.navigation_field), so that no tick ever
computes a field (the builds: planning_builds.py, with its same-grid rule, which keeps a
field whose grid did not change).  Without a map nothing of this applies.

The belief rule.  With the scan source and no map, and navigation.function grid (or auto,
uses_belief), the planning world is the GridWorld of a rolling window of what the scans saw
(scan_belief.py: the window, the scans written in, the markers on top, the field recomputed
only when the goal changed, the window moved, the path is blocked or the plan stalled); the
scan's circles are not in it (the belief holds what the lidar saw), the real free space is
as without it (the newest scan's shapes and the markers, at once).  The window is the
model's state, advanced by each build and taken back at install (even from a world that the
freshness rule drops: the belief is no goal's); the scans given since the last request go
with it, at most MAX_PENDING_SCANS of them (the newest decides).
"""

from __future__ import annotations

import copy
import math
from typing import Optional

import numpy as np

from ..config.enums import NavigationFunction
from ..config.planner_config import PlannerConfig
from ..fields.grid_kernel import cached_navigation_field
from ..perception.scan_memory import ScanMemory
from ..world.free_space import CombinedFreeSpace, FreeSpace
from ..world.grid_world import GridWorld
from ..world.occupancy import OccupancyGrid
from ..world.world import Pocket, World
from . import scan_belief
from .planning_builds import build_planning_world, BuildInputs, BuiltWorld

#: The planner keeps this much farther (m) from what the lidar saw than from a marker: a scan
#: circle is an estimate, and the planner's descent hugs its surface.
SCAN_MARGIN = 0.05
#: The parameters whose change replaces the markers by the obstacles.* circles (newest wins).
OBSTACLE_PARAMETERS = {'obstacles.x', 'obstacles.y', 'obstacles.radius'}
#: At most this many scans wait for the next build of the belief (the belief rule): builds
#: that fall behind drop the oldest, whose cells the newer scans decide anyway.
MAX_PENDING_SCANS = 10
#: navigation.function auto plans a lidar-only robot on the belief (the belief rule): with the
#: grid tie rule (planner/grid_rules.py) the grid reaches the goal in the fixed U traps as often
#: as the sphere world and more often in the held-out ones (benchmarks/pockets.py); paper
#: mode (markers, no scan) keeps the sphere world.
AUTO_LIDAR_GRID = True


class WorldModel:
    """The newest markers and scan; the planning world and real free space they make."""

    def __init__(self, config: PlannerConfig, param_world: World) -> None:
        """Start with the obstacles.* circles and no scan (build() makes the worlds)."""
        self.config, self.param_world = config, param_world
        self.markers: Optional[tuple] = None
        #: The newest scan's obstacles (scan_obstacles.ScanObstacles), or None.
        self.scan = None
        #: The scan groups remembered for this goal (scan_memory.py), planning only.
        self.memory = ScanMemory()
        self.sphere_world = self.world = self.free_space = None
        #: The robot's pocket in the planning world (the pocket rule), or None.
        self.pocket: Optional[Pocket] = None
        #: The newest good map (OccupancyGrid) and its real free space, or None (the map rule).
        self.map: Optional[OccupancyGrid] = None
        self.map_space = None
        #: Whether a map is an input (obstacle_sources map): until it comes, nothing bounds
        #: the workspace (the robot waits for the map: the stale rule).
        self.map_source = False
        #: The builds asked for and the newest installed (the freshness rule), the goal epoch.
        self.requested = self.installed = self.epoch = 0
        #: The belief rule: whether it may apply (scan source, no map source), the window's
        #: side (m), the window (None before the first build), the scans not yet in it,
        #: whether the plan stalled since the last request, the fields computed.
        self.belief_source = False
        self.window_size = scan_belief.WINDOW_SIZE
        self.belief: Optional[OccupancyGrid] = None
        self._belief_number = 0
        self._scans: list = []
        self.stalled = False
        self.field_builds = 0
        #: The newest scan (or None) and its beams, not yet applied to the memory, or None.
        self._forget: Optional[tuple] = None
        self.version = 0

    # ----------------------------------------------------------------- the circles
    def marker_circles(self) -> tuple:
        """Return (centres, radii) of the newest markers (or the obstacles.* circles)."""
        return self.markers or (self.param_world.obstacle_centers,
                                self.param_world.obstacle_radii)

    def circles(self) -> tuple:
        """Return (centres, radii) of every obstacle circle, all sources (scan included)."""
        centers, radii = self.marker_circles()
        if self.scan is not None:
            centers = np.vstack([centers, self.scan.centers])
            radii = np.concatenate([radii, self.scan.radii + SCAN_MARGIN])
        return centers, radii

    def scan_span(self) -> tuple:
        """Return (first input index, count) of the newest scan's circles in circles()."""
        if self.scan is None:
            return 0, 0
        return self.marker_circles()[1].size, self.scan.radii.size

    # ----------------------------------------------------------------- inputs
    def set_markers(self, centers, radii) -> bool:
        """Replace the markers by the newest message; return whether the circles changed."""
        markers = (np.asarray(centers, float).reshape(-1, 2),
                   np.asarray(radii, float).reshape(-1))
        same = self.markers is not None and all(
            np.array_equal(a, b) for a, b in zip(markers, self.markers))
        self.markers = markers
        return not same

    def reconfigure(self, config: PlannerConfig, param_world: World, changed: set) -> None:
        """Take a parameter change (an obstacles.* change replaces the markers)."""
        self.config, self.param_world = config, param_world
        if changed & OBSTACLE_PARAMETERS:
            self.markers = None  # the latest of markers and obstacles.* wins

    # ----------------------------------------------------------------- the worlds
    def set_scan(self, scan, beams: Optional[tuple] = None) -> None:
        """
        Replace the scan obstacles by the newest scan's (scan_obstacles.ScanObstacles or None).

        The memory forgets the groups the scan sees through (ScanMemory.forget_unseen) at the
        next build of the planning world: of scans that come before one, the newest decides.
        ``beams`` as in ScanMemory.forget_unseen.
        """
        self.scan = scan
        self._forget = (scan, beams)

    def set_map(self, grid: OccupancyGrid, grid_space) -> None:
        """Replace the map (and its GridFreeSpace, built with it) by the newest good one."""
        self.map, self.map_space = grid, grid_space

    def uses_grid(self) -> bool:
        """Return whether the planning world is a GridWorld (the map rule, the belief rule)."""
        return self.map is not None and self.config.uses_grid(has_map=True) \
            or self.uses_belief()

    def uses_belief(self) -> bool:
        """Return whether the planning world is the lidar belief's GridWorld (the belief rule)."""
        choice = NavigationFunction(self.config.navigation_function)
        return self.belief_source and (choice is NavigationFunction.GRID or (
            choice is NavigationFunction.AUTO and AUTO_LIDAR_GRID))

    def add_scan(self, beams) -> None:
        """Keep a scan's beams (scan_belief.ScanBeams) for the belief's next build."""
        if self.uses_belief():
            self._scans = (self._scans + [beams])[-MAX_PENDING_SCANS:]

    def workspace(self) -> tuple:
        """
        Return the workspace disk (centre, radius): the map's circumscribed disk with a map.

        With a map source but no map yet, a disk of infinite radius (the map rule).
        """
        center = tuple(map(float, self.config.workspace_center))
        if self.map is None:
            return center, math.inf if self.map_source else self.config.workspace_radius
        width, height = self.map.size
        center = (self.map.origin[0] + 0.5 * width, self.map.origin[1] + 0.5 * height)
        return center, 0.5 * float(np.hypot(width, height)) + self.config.robot_radius

    def clear_memory(self) -> None:
        """Forget the remembered scan groups (a new goal, or none): a new goal epoch."""
        self.memory.clear()
        self._forget = None
        self.epoch += 1

    def inputs(self, position, goal, head, remember: bool = True) -> BuildInputs:
        """
        Return a snapshot of what the next planning world is built from (build_planning_world).

        ``position`` (the robot's, or None), ``goal`` (or None) and ``head`` (the
        differential plan's, or None) are kept free.  ``remember``: the new world's scan
        groups go to the memory when there is a goal (not when a new goal has just cleared
        it: the memory of a goal starts with its first scan).  The snapshot holds copies, so
        that a build can run beside the control loop.
        """
        keep = [point for point in (position, goal) if point is not None]
        route = (position, goal) if len(keep) == 2 else None
        if head is not None:
            keep.append(head)  # the differential plan's head plans from there (rollout.py)
        self.requested += 1
        belief = None
        if self.uses_belief():  # the belief rule: the markers on the window, no scan circle
            centers, radii = self.marker_circles()
            belief = scan_belief.BeliefInputs(
                self.belief, self.window_size, tuple(self._scans),
                cached_navigation_field(self.world, goal), self.stalled,
                None if position is None else tuple(map(float, position)))
            self._scans, self.stalled = [], False
        else:
            centers, radii = self.circles()
        map_grid = self.map if self.map is not None and self.config.uses_grid(has_map=True) \
            else None
        return BuildInputs(self.config, centers, radii, tuple(keep), route,
                           copy.copy(self.memory), self._forget,
                           remember and goal is not None, self.scan_span(), self.epoch,
                           self.requested, map_grid,
                           None if goal is None else tuple(map(float, goal)),
                           self.world if map_grid is not None
                           and isinstance(self.world, GridWorld) else None, belief)

    def install(self, built: BuiltWorld) -> bool:
        """
        Take a built planning world; return whether it was taken (the freshness rule).

        A world built for an earlier goal epoch (its memory and kept-free goal are another
        goal's), or older than the one in use, is dropped.  A world whose inputs changed
        while it was built is taken: it is newer than the one in use, and the change has
        asked for another build (the real free space is always the newest, update_free_space).
        """
        if built.belief is not None and built.number > self._belief_number:
            self.belief, self._belief_number = built.belief, built.number  # no goal's
        self.field_builds += built.field_built
        if built.epoch != self.epoch or built.number <= self.installed:
            return False
        self.sphere_world, self.world, self.pocket = built.sphere_world, built.world, \
            built.pocket
        self.memory = built.memory
        if built.forgot is self._forget:
            self._forget = None  # that scan has decided; a newer one has not yet
        self.installed = built.number
        self.version += 1
        return True

    def update_free_space(self) -> None:
        """Make the real free space of the newest markers, scan and map (cheap: no merging)."""
        config = self.config
        marker_centers, marker_radii = self.marker_circles()
        center, radius = self.workspace()
        shapes = FreeSpace(center, radius, marker_centers, marker_radii, config.robot_radius,
                           self.scan.segments if self.scan is not None else None)
        self.free_space = shapes if self.map is None else \
            CombinedFreeSpace(self.map_space, shapes)

    def build(self, position, goal, head, remember: bool = True) -> None:
        """Make the real free space and the planning world of the newest data, now."""
        self.update_free_space()
        self.install(build_planning_world(self.inputs(position, goal, head, remember)))

    def changed_free_space(self, config: PlannerConfig, param_world: World,
                           changed: set) -> FreeSpace:
        """Return the real free space of the markers (or obstacles.*) after a change."""
        if self.markers is None or changed & OBSTACLE_PARAMETERS:
            centers, radii = param_world.obstacle_centers, param_world.obstacle_radii
        else:
            centers, radii = self.markers
        return FreeSpace(config.workspace_center, config.workspace_radius, centers, radii,
                         config.robot_radius)

    def where(self, point) -> str:
        """Say why ``point`` is not free: which obstacle covers it, or the workspace."""
        index = self.free_space.covering(point[0], point[1])
        if index is not None:
            centers, radii = self.marker_circles()
            return (f'inside obstacle {index} (x={centers[index, 0]:g}, '
                    f'y={centers[index, 1]:g}, radius={radii[index]:g})')
        if self.free_space.boundary_clearance(point[0], point[1]) <= 0.0:
            config = self.config
            if self.map is not None:
                return ('on an occupied cell of the map or outside it (robot_radius '
                        f'{config.robot_radius:g} and half a cell diagonal included)')
            return (f'outside the workspace (centre {list(config.workspace_center)}, radius '
                    f'{config.workspace_radius:g}, robot_radius {config.robot_radius:g})')
        return 'within robot_radius of a scan point'
