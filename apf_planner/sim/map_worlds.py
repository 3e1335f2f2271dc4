# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
Generated buildings as OccupancyGrids: seeded, parameterised worlds for the planner's benchmark.

Each generator draws a building from its seed (the same arguments give the same grid) and
returns a GeneratedWorld: the grid plus a start region and a goal region (axis-aligned boxes
``(xmin, ymin, xmax, ymax)`` in metres, inside the free space) that the layout is about.  The
worlds are held-out-style: drawn from the ranges below, not fitted to any published map.

* ``rooms_and_doorways``: a grid of rooms, walls 0.1-0.2 m thick, doorways 0.8-1.2 m wide at
  random places; a random spanning tree of doorways connects every room, some extra doorways
  make loops.  Start: the first room; goal: the last (opposite corner).
* ``long_corridor``: a long corridor with side rooms (one doorway each) and alcoves (dead-end
  recesses, the APF's local-minimum traps).  Start: one end; goal: the other end.
* ``rack_between``: a warehouse hall of parallel racks and aisles (like Nav2's depot); the
  middle rack runs to a wall and leaves a passage only at the other end, so the start aisle
  (just below it) and the goal aisle (just above it) are joined only around the rack's end.
* ``u_traps``: an open hall with U-shaped obstacles whose mouths face the start side.

What a map leaves out (seeded obstacles put into a copy of any grid, the ``known-extra``
case of benchmarks.maps) is sim/unmapped.py.

Rules common to all: the grid's origin is (0, 0); every edge is rounded to the nearest cell
boundary (a 0.15 m wall is 3 cells at 0.05 m, give or take one); free space is FREE, the
walls around it OCCUPIED, everything beyond the walls UNKNOWN (as a mapped building looks).
Every way the generators leave between obstacles (doorway, passage, aisle, corridor) is at
least 0.8 m wide, so a disc of radius up to 0.35 m gets from the start region to the goal
region (the tests check it; the generators do not).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import List, Tuple

import numpy as np
from scipy import ndimage

from ..world.occupancy import FREE, OCCUPIED, OccupancyGrid, UNKNOWN

Box = Tuple[float, float, float, float]

RESOLUTION = 0.05        # m per cell: the TurtleBot3 maps' resolution
OUTER_WALL = 0.2         # m: the outer walls, the thickest of the 0.1-0.2 m walls
WALL_THICKNESS = (0.1, 0.2)  # m: interior walls, as in offices and homes
DOOR_WIDTH = (0.8, 1.2)  # m: interior doorways (0.8 m is the narrowest common door)
DOOR_MARGIN = 0.1        # m: a doorway keeps this much wall to each corner of its room


@dataclass(frozen=True)
class GeneratedWorld:
    """A generated building: its grid and the regions starts and goals are drawn from."""

    name: str
    grid: OccupancyGrid
    start_region: Box
    goal_region: Box
    seed: int


class _Canvas:
    """A building drawn in metres on a grid: free boxes, walls around them, obstacles."""

    def __init__(self, width: float, height: float, resolution: float):
        self.resolution = float(resolution)
        shape = (int(round(height / resolution)), int(round(width / resolution)))
        self.data = np.full(shape, UNKNOWN, dtype=np.int8)

    def _slices(self, box: Box):
        x0, y0, x1, y1 = (int(round(v / self.resolution)) for v in box)
        return slice(max(y0, 0), max(y1, y0 + 1)), slice(max(x0, 0), max(x1, x0 + 1))

    def free(self, box: Box):
        """Make the cells of the box free, at least one."""
        self.data[self._slices(box)] = FREE

    def block(self, box: Box):
        """Make the cells of the box occupied, at least one."""
        self.data[self._slices(box)] = OCCUPIED

    def wall_in(self, thickness: float):
        """Make every unknown cell within ``thickness`` (a square around it) of free occupied."""
        k = max(int(round(thickness / self.resolution)), 1)
        near = ndimage.binary_dilation(self.data == FREE, structure=np.ones((2 * k + 1,) * 2))
        self.data[near & (self.data == UNKNOWN)] = OCCUPIED

    def grid(self) -> OccupancyGrid:
        """Return the OccupancyGrid (origin (0, 0))."""
        return OccupancyGrid(data=self.data.copy(), resolution=self.resolution,
                             origin=(0.0, 0.0))


def _spans(rng, count: int, size: Tuple[float, float], gap: Tuple[float, float],
           start: float) -> List[Tuple[float, float]]:
    """Return ``count`` consecutive (low, high) spans of random size with random gaps."""
    spans, low = [], start
    for _ in range(count):
        high = low + rng.uniform(*size)
        spans.append((low, high))
        low = high + rng.uniform(*gap)
    return spans


def _door(rng, low: float, high: float, width: Tuple[float, float]) -> Tuple[float, float]:
    """Return a doorway (low, high) of random width at a random place within [low, high]."""
    w = rng.uniform(*width)
    centre = rng.uniform(low + DOOR_MARGIN + w / 2.0, high - DOOR_MARGIN - w / 2.0)
    return centre - w / 2.0, centre + w / 2.0


def rooms_and_doorways(seed: int, rows: int = 3, cols: int = 3,
                       room_size: Tuple[float, float] = (2.5, 4.0),
                       wall_thickness: Tuple[float, float] = WALL_THICKNESS,
                       door_width: Tuple[float, float] = DOOR_WIDTH,
                       extra_door_probability: float = 0.3,
                       resolution: float = RESOLUTION) -> GeneratedWorld:
    """Return a ``rows`` x ``cols`` grid of rooms joined by doorways (module docstring)."""
    rng = np.random.default_rng(seed)
    xs = _spans(rng, cols, room_size, wall_thickness, OUTER_WALL)
    ys = _spans(rng, rows, room_size, wall_thickness, OUTER_WALL)
    canvas = _Canvas(xs[-1][1] + OUTER_WALL, ys[-1][1] + OUTER_WALL, resolution)
    for (x0, x1) in xs:
        for (y0, y1) in ys:
            canvas.free((x0, y0, x1, y1))
    canvas.wall_in(OUTER_WALL)
    # Walls between neighbours: (room a, room b, door-carving function); a random spanning
    # tree of them gets doorways (every room reachable), the rest each with a probability.
    walls = [((r, c), (r, c + 1)) for r in range(rows) for c in range(cols - 1)]
    walls += [((r, c), (r + 1, c)) for r in range(rows - 1) for c in range(cols)]
    order = rng.permutation(len(walls))
    parent = {(r, c): (r, c) for r in range(rows) for c in range(cols)}

    def root(room):
        while parent[room] != room:
            room = parent[room]
        return room

    for index in order:
        (r, c), (r2, c2) = walls[index]
        joins = root((r, c)) != root((r2, c2))
        if not joins and rng.uniform() >= extra_door_probability:
            continue
        parent[root((r, c))] = root((r2, c2))
        if r2 == r:   # a vertical wall between columns c and c + 1: the doorway runs along y
            low, high = _door(rng, *ys[r], door_width)
            canvas.free((xs[c][1], low, xs[c + 1][0], high))
        else:         # a horizontal wall between rows r and r + 1: the doorway runs along x
            low, high = _door(rng, *xs[c], door_width)
            canvas.free((low, ys[r][1], high, ys[r + 1][0]))
    return GeneratedWorld('rooms_and_doorways', canvas.grid(),
                          (xs[0][0], ys[0][0], xs[0][1], ys[0][1]),
                          (xs[-1][0], ys[-1][0], xs[-1][1], ys[-1][1]), seed)


def long_corridor(seed: int, length: float = 20.0,
                  corridor_width: Tuple[float, float] = (1.2, 1.8),
                  room_width: Tuple[float, float] = (2.0, 3.5),
                  room_depth: Tuple[float, float] = (2.0, 3.0),
                  alcove_probability: float = 0.35,
                  alcove_width: Tuple[float, float] = (0.8, 1.5),
                  alcove_depth: Tuple[float, float] = (0.3, 0.9),
                  wall_thickness: Tuple[float, float] = WALL_THICKNESS,
                  door_width: Tuple[float, float] = DOOR_WIDTH,
                  resolution: float = RESOLUTION) -> GeneratedWorld:
    """Return a corridor along x with side rooms and alcoves on both sides."""
    rng = np.random.default_rng(seed)
    side = room_depth[1] + wall_thickness[1]   # the band each side of the corridor
    width = rng.uniform(*corridor_width)
    x0, x1 = OUTER_WALL, OUTER_WALL + length
    y0 = OUTER_WALL + side
    y1 = y0 + width
    canvas = _Canvas(x1 + OUTER_WALL, y1 + side + OUTER_WALL, resolution)
    canvas.free((x0, y0, x1, y1))
    for outward, edge in ((-1.0, y0), (1.0, y1)):
        x = x0 + rng.uniform(0.0, 1.0)
        while True:
            if rng.uniform() < alcove_probability:
                w, d = rng.uniform(*alcove_width), rng.uniform(*alcove_depth)
                if x + w > x1:
                    break
                low, high = sorted((edge, edge + outward * d))
                canvas.free((x, low, x + w, high))   # a recess open to the corridor
                x += w + rng.uniform(0.3, 1.0)
                continue
            w, d = rng.uniform(*room_width), rng.uniform(*room_depth)
            if x + w > x1:
                break
            t = rng.uniform(*wall_thickness)
            near, far = edge + outward * t, edge + outward * (t + d)
            canvas.free((x, min(near, far), x + w, max(near, far)))
            low, high = _door(rng, x, x + w, door_width)
            canvas.free((low, min(edge, near), high, max(edge, near)))
            x += w + rng.uniform(*wall_thickness)
    canvas.wall_in(OUTER_WALL)
    end = min(2.0, length / 4.0)
    return GeneratedWorld('long_corridor', canvas.grid(), (x0, y0, x0 + end, y1),
                          (x1 - end, y0, x1, y1), seed)


def rack_between(seed: int, width: float = 24.0, depth: float = 16.0,
                 rack_depth: Tuple[float, float] = (0.8, 1.2),
                 aisle_width: Tuple[float, float] = (1.8, 2.6),
                 passage_width: Tuple[float, float] = (1.5, 2.5),
                 cross_aisles: int = 2, column_spacing: float = 6.0,
                 resolution: float = RESOLUTION) -> GeneratedWorld:
    """Return a warehouse hall of racks; the middle rack is passable only at one end."""
    rng = np.random.default_rng(seed)
    x0, y0, x1, y1 = OUTER_WALL, OUTER_WALL, OUTER_WALL + width, OUTER_WALL + depth
    canvas = _Canvas(x1 + OUTER_WALL, y1 + OUTER_WALL, resolution)
    canvas.free((x0, y0, x1, y1))
    canvas.wall_in(OUTER_WALL)
    middle = rng.uniform(0.45, 0.55) * depth + y0
    half = rng.uniform(*rack_depth) / 2.0
    passage = rng.uniform(*passage_width)
    left_open = rng.uniform() < 0.5       # the middle rack's passage: at its left or right end
    canvas.block((x0 + passage if left_open else x0, middle - half,
                  x1 if left_open else x1 - passage, middle + half))
    below = (middle - half - rng.uniform(*aisle_width), middle - half)
    above = (middle + half, middle + half + rng.uniform(*aisle_width))
    for direction, (low, high) in ((-1.0, below), (1.0, above)):
        edge = low if direction < 0 else high   # the start / goal aisle's outer edge
        while True:
            d = rng.uniform(*rack_depth)
            aisle = rng.uniform(*aisle_width)
            near, far = edge, edge + direction * d
            if min(near, far) - aisle < y0 or max(near, far) + aisle > y1:
                break               # keep an aisle at least ``aisle_width`` along the wall
            _rack_row(canvas, rng, x0, x1, min(near, far), max(near, far), aisle_width,
                      cross_aisles)
            edge = far + direction * aisle
    for x in np.arange(x0 + column_spacing, x1 - 1.0, column_spacing):
        size = rng.uniform(0.3, 0.5)           # wall columns: 0.3-0.5 m squares on the walls
        canvas.block((x - size / 2.0, y0, x + size / 2.0, y0 + size))
        canvas.block((x - size / 2.0, y1 - size, x + size / 2.0, y1))
    third = (x1 - x0) / 3.0
    return GeneratedWorld('rack_between', canvas.grid(),
                          (x0 + third, below[0], x1 - third, below[1]),
                          (x0 + third, above[0], x1 - third, above[1]), seed)


def _rack_row(canvas: _Canvas, rng, x0: float, x1: float, low: float, high: float,
              aisle_width: Tuple[float, float], cross_aisles: int):
    """Block a rack row from ``low`` to ``high`` in y, with end aisles and cross aisles."""
    left = x0 + rng.uniform(*aisle_width)
    right = x1 - rng.uniform(*aisle_width)
    cuts = np.sort(rng.uniform(left + 2.0, right - 2.0, cross_aisles))
    gaps = [(c - g / 2.0, c + g / 2.0) for c, g in zip(cuts, rng.uniform(*aisle_width,
                                                                         cross_aisles))]
    edges = [left] + [v for gap in gaps for v in gap] + [right]
    for start, stop in zip(edges[0::2], edges[1::2]):
        if stop - start > 0.5:     # a rack shorter than half a metre is left out
            canvas.block((start, low, stop, high))


def u_traps(seed: int, count: int = 3, width: float = 16.0, depth: float = 10.0,
            mouth_width: Tuple[float, float] = (1.2, 2.4),
            arm_length: Tuple[float, float] = (1.0, 2.0),
            wall_thickness: Tuple[float, float] = WALL_THICKNESS,
            separation: float = 1.0, band: float = 2.0, max_tries: int = 10000,
            resolution: float = RESOLUTION) -> GeneratedWorld:
    """
    Return an open hall with ``count`` U-shaped obstacles, mouths toward the start (-x).

    The start and goal regions are the hall's ``band`` metres at its left and right ends; the
    U's lie between them, at least ``separation`` apart and from the walls (bounding boxes),
    so the free space around them stays connected.
    """
    rng = np.random.default_rng(seed)
    x0, y0, x1, y1 = OUTER_WALL, OUTER_WALL, OUTER_WALL + width, OUTER_WALL + depth
    canvas = _Canvas(x1 + OUTER_WALL, y1 + OUTER_WALL, resolution)
    canvas.free((x0, y0, x1, y1))
    canvas.wall_in(OUTER_WALL)
    placed: List[Box] = []
    for _ in range(max_tries):
        if len(placed) == count:
            break
        mouth, arm = rng.uniform(*mouth_width), rng.uniform(*arm_length)
        t = rng.uniform(*wall_thickness)
        w, h = arm + t, mouth + 2.0 * t                    # the U's bounding box
        bx = rng.uniform(x0 + band + separation, x1 - band - separation - w)
        by = rng.uniform(y0 + separation, y1 - separation - h)
        box = (bx, by, bx + w, by + h)
        if any(box[0] < b[2] + separation and b[0] < box[2] + separation
               and box[1] < b[3] + separation and b[1] < box[3] + separation for b in placed):
            continue
        placed.append(box)
        canvas.block((bx + arm, by, bx + w, by + h))       # the back, toward the goal
        canvas.block((bx, by, bx + arm, by + t))           # the lower arm
        canvas.block((bx, by + h - t, bx + arm, by + h))   # the upper arm
    if len(placed) < count:
        raise RuntimeError(f'could not place {count} U traps in {width} x {depth} m '
                           f'(seed {seed})')
    return GeneratedWorld('u_traps', canvas.grid(), (x0, y0, x0 + band, y1),
                          (x1 - band, y0, x1, y1), seed)
