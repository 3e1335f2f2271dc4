# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
Make any set of circles a valid sphere world without losing occupied space.

A live robot graph reports circles (centres c_i, radii r_i) that may overlap one another,
straddle the workspace boundary or lie outside it.  ``build_sphere_world`` turns them into
a valid ``World`` (disjoint disks strictly inside a disk workspace) by these rules, with
c0, R the workspace disk and rho = robot_radius:

0. Defensive: an input with a non-finite centre or a radius that is not a positive finite
   number is dropped (listed in ``SphereWorld.dropped``).
1. Ignore: an input entirely outside the workspace disk, |c_i - c0| - r_i >= R, is ignored
   (listed in ``SphereWorld.ignored``); the robot never goes there.
2. Merge: inputs whose grown disks (r + rho) overlap or touch,
   |c_i - c_j| <= r_i + r_j + 2 rho + eps  (eps = 1e-9 max(1, R)),
   are joined (union-find over ``spatial.overlapping_pairs``), and each connected component
   of two or more is replaced by its smallest enclosing circle, which contains every member
   disk: R_k >= |C_k - c_i| + r_i.  The new circles may overlap others, so the merge repeats
   until no two grown disks touch; every round removes at least one circle, so there are at
   most N rounds (2 for dense sets, about 12 when merges cascade across a sparse set).
   Circles that take part in no merge are kept bit for bit, and the planning obstacles keep
   the order of their smallest input index.
2b. Shrink instead: a merge would be worse than the overlap when its enclosing circle holds
   a ``keep_free`` point (the robot, the goal) deeper than COVER_DEPTH (the walls of the
   room the robot is in, seen as chains of circles, would become one circle swallowing the
   robot), or, when asked, invents much occupied space (area above ``max_inflation`` times
   the members').  Then the members stay apart, each shrunk so that no two grown disks
   touch, r_i' = min(r_i, min_j r_i / (r_i + r_j) (|c_i - c_j| - 2 rho - eps)), and take
   part in no further merge (a circle shrunk below MIN_SHRUNK_RADIUS leaves).  With rule 2c
   these are the rules that give up occupied space, in the planner's belief only: every
   step is still checked against the real shapes, so the robot keeps off them.
2c. Clear (with ``clear_keep_free``, as the node does for the robot and the goal): a
   planning disk that would hold a ``keep_free`` point, grown by rho, shrinks about its
   centre to leave it (the planner must start from free space); the real shapes still stop
   a robot that is really covered.
2d. Pocket (with ``route = (robot, goal)``; the robot must be a ``keep_free`` point): the
   robot q is *in a pocket* when rule 2b gave up a merge because its enclosing circle (C, R)
   held q deeper than COVER_DEPTH (a U of obstacles with the robot inside), that circle does
   not hold the goal (|goal - C| > R + rho: seen from outside, the group is one obstacle
   between them), and the group surrounds q: of POCKET_DIRECTIONS directions
   u_k = (cos 2 pi k / K, sin 2 pi k / K), more than half are *closed*, i.e. the ray
   q + t u_k meets the grown disk (r_i + rho) of an input circle of the group before the
   circle |p - C| = R + 2 rho (a wall beside the robot closes less than half).  The exit is
   e = q + t u on that circle, u the middle direction of the widest fan of open directions
   whose end point is free in the planning world and inside the real workspace; without
   one there is no pocket.  Of several such merges (one per merge round) the smallest
   circle is the pocket.  The planning world is still the one of rule 2b (the members
   shrunk apart, with gaps that the real shapes close); the hybrid planner leaves the
   pocket by its exit before it descends to the goal (hybrid.py, rule 4b).
2e. Walls (with ``route``): a merge is given up as in rule 2b when its group is *flat* and
   has the robot and the goal on the same side.  Flat: with m the mean of the members'
   centres and a the principal axis of their spread, every member lies in the strip
   |(c_i - m) x a| + r_i <= w, and w <= FLAT_RATIO l, 2 l the members' extent along a.  Same
   side: (robot - m) x a and (goal - m) x a have the same sign and both exceed w.  The
   enclosing circle of a wall of length 2 l reaches about l in front of it, over free space
   the robot needs (the room it is in), and the robot never has to cross that wall; a wall
   between the robot and the goal is still merged, so that the navigation function goes
   around it instead of into the gaps between its circles.
3. Grow the workspace: if some grown obstacle is not strictly inside the shrunk workspace,
   |C_k - c0| + R_k + rho >= R - rho, the *planning* workspace radius grows about the same
   centre to
   R' = max_k(|C_k - c0| + R_k + 2 rho) + max(grow_margin, 1e-6 max_k(...))
   (grow_margin = GROW_MARGIN = 1 mm by default), so a straddling obstacle stays a whole
   obstacle.  The robot is still held inside the real workspace (radius R) by the planner's
   own safety check.
4. Result: ``SphereWorld.world`` is a valid ``World`` (it validates itself): every input
   that is not ignored, dropped or shrunk (2b, 2c, 2e) lies inside one planning disk, the
   planning disks are pairwise disjoint once grown by rho, and all are strictly inside the
   planning workspace.

The smallest enclosing circle of a component is exact (to rounding): the farthest-violator
iteration of LP-type problems, vectorised over all components.  Each component keeps a
basis of at most three support circles; the member that sticks out farthest joins it and
the new basis is the best of the subsets that contain it (the circle itself, the circle of
two tangent circles, or the Apollonius circle of three).  The radius only grows, so the
iteration ends; its final radius is recomputed as max_i(|C - c_i| + r_i) over all members,
so the circle always encloses them, even after the iteration cap.

Cost: O(N log N + K) per round for K overlapping pairs, no Python loop per circle; after the
first round only the pairs with a circle made in the round before are searched.  About 20 ms
for 10^4 mostly disjoint circles, 65 ms for 10^4 that cascade into one (12 rounds), 0.5 s for
10^5 (``python -m benchmarks.sphere_world_bench``).
"""

from __future__ import annotations

import collections.abc
from dataclasses import dataclass, field
from typing import Dict, Iterator, List, Optional, Sequence, Tuple

import numpy as np

from . import disks as spatial
from .world import Pocket, World

#: Smallest growth (m) of the planning workspace beyond the farthest grown obstacle (rule 3).
GROW_MARGIN = 1e-3

#: Relative growth of the planning workspace beyond the farthest grown obstacle (rule 3).
GROW_RELATIVE = 1e-6

#: Rule 2b: a merge whose enclosing circle has more than this times the members' area of
#: disks shrinks the members apart instead (off by default: a closed U of obstacles must
#: become one obstacle for the navigation function to lead around it).
MAX_MERGE_INFLATION = np.inf

#: Rule 2b: a circle shrunk below this radius (m) leaves the planning world.
MIN_SHRUNK_RADIUS = 1e-3

#: Rule 2b: a merge gives way to a keep_free point only if it would hold the point deeper than
#: this (m); a shallower one is merged and cleared off the point by rule 2c (hysteresis: a
#: robot that reached the surface of a merged obstacle does not dissolve it).
COVER_DEPTH = 0.5

#: Rule 2c: the gap (m) left between a keep_free point and a planning disk shrunk off it.
CLEAR_MARGIN = 1e-6

#: Rule 2d: directions (evenly spaced) along which the robot looks for the way out of a pocket.
POCKET_DIRECTIONS = 72

#: Rule 2e: a group is flat (a wall) when its half-width is at most this times its half-length.
FLAT_RATIO = 0.4

#: Touch tolerance of rule 2, relative to max(1, R).
MERGE_EPS = 1e-9

#: Farthest-violator iterations per enclosing circle (the result encloses even at the cap).
MAX_ENCLOSE_ITERATIONS = 200

#: Enclosing radii grow by this much (relative) so that rounding never lets a member out.
_ENCLOSE_PAD = 1e-12

# Candidate supports of the farthest-violator step: slot 3 is the violator, slots 0-2 the
# current basis (repeated indices stand for fewer supports).
_SINGLE = np.array([[3, 3, 3]])
_PAIRS = np.array([[0, 3, 3], [1, 3, 3], [2, 3, 3]])
_TRIPLES = np.array([[0, 1, 3], [0, 2, 3], [1, 2, 3]])


class SourceIndex(collections.abc.Sequence):
    """
    For each planning obstacle k, the input indices it covers (sorted), as a sequence.

    Stored compressed: ``order`` lists the covered input indices grouped by obstacle and
    ``bounds[k]:bounds[k + 1]`` is obstacle k's group.
    """

    def __init__(self, owner: np.ndarray, count: int) -> None:
        """Group the inputs by ``owner`` (planning obstacle per input, -1 for none)."""
        kept = np.flatnonzero(owner >= 0)
        self.order = kept[np.argsort(owner[kept], kind='stable')]
        self.bounds = np.concatenate(
            [[0], np.cumsum(np.bincount(owner[kept], minlength=count))]).astype(np.intp)

    def __len__(self) -> int:
        """Return the number of planning obstacles."""
        return int(self.bounds.size - 1)

    def __getitem__(self, k):
        """Return the input indices covered by planning obstacle k."""
        if isinstance(k, slice):
            return [self[i] for i in range(*k.indices(len(self)))]
        k = range(len(self))[k]
        return self.order[self.bounds[k]:self.bounds[k + 1]]

    def __iter__(self) -> Iterator[np.ndarray]:
        """Yield the input indices of each planning obstacle in turn."""
        return iter(np.split(self.order, self.bounds[1:-1]))

    def sizes(self) -> np.ndarray:
        """Return how many inputs each planning obstacle covers."""
        return np.diff(self.bounds)


@dataclass(frozen=True)
class SphereWorld:
    """
    A valid planning world built from arbitrary circles, and how it was built.

    Attributes
    ----------
    world:
        The valid planning ``World`` (radius ``world.radius`` is R', see rule 3).
    source_index:
        ``source_index[k]``: the input indices inside planning obstacle k.
    owner:
        (N,) planning obstacle of each input; -1 for ignored and dropped inputs.
    ignored:
        Indices of the inputs entirely outside the workspace (rule 1).
    dropped:
        Indices of the inputs with a non-finite centre or a non-positive radius (rule 0).
    merged:
        How many inputs were merged into others (rule 2).
    shrunk:
        How many inputs were shrunk away (rule 2b: radius below MIN_SHRUNK_RADIUS).
    rounds:
        Merge rounds that changed something (rule 2).
    grown_workspace:
        True when the planning workspace is larger than the real one (rule 3).
    workspace_radius:
        The real workspace radius R.
    covered:
        For each ``keep_free`` point index that is not free, the planning obstacle covering it.
    pocket:
        The robot's pocket and its exit (rule 2d), or None.

    """

    world: World
    source_index: SourceIndex
    owner: np.ndarray
    ignored: np.ndarray
    dropped: np.ndarray
    merged: int
    rounds: int
    shrunk: int
    grown_workspace: bool
    workspace_radius: float
    covered: Dict[int, int] = field(default_factory=dict)
    pocket: Optional[Pocket] = None

    def obstacle_at(self, point: Sequence[float]) -> Optional[int]:
        """Return the planning obstacle whose grown disk holds the point, or None."""
        if self.world.num_obstacles == 0:
            return None
        rho = self.world.surface_distances(np.asarray(point, dtype=float).reshape(2))
        k = int(np.argmin(rho))
        return k if rho[k] <= 0.0 else None

    def covering(self, point: Sequence[float]) -> List[int]:
        """Return the input indices merged into the obstacle that holds the point, or []."""
        k = self.obstacle_at(point)
        return [] if k is None else self.source_index[k].tolist()


def build_sphere_world(center: Sequence[float], radius: float, centers: np.ndarray,
                       radii: np.ndarray, robot_radius: float = 0.0,
                       keep_free: Sequence[Sequence[float]] = (),
                       grow_margin: float = GROW_MARGIN,
                       max_inflation: float = MAX_MERGE_INFLATION,
                       clear_keep_free: bool = False,
                       route: Optional[Tuple[Sequence[float], Sequence[float]]] = None
                       ) -> SphereWorld:
    """
    Build a valid planning world from arbitrary circles by the module's rules 0-4.

    ``center``/``radius`` is the real workspace disk, ``centers`` (N, 2) and ``radii`` (N,)
    the circles, ``keep_free`` (K, 2) points such as the robot and the goal whose covering
    planning obstacle, if any, is reported in ``covered``; ``route = (robot, goal)``
    asks for the robot's pocket (rule 2d).  Raises InvalidWorldError for a bad workspace or
    robot radius and ValueError for mismatched shapes.
    """
    real = World(center, radius, np.zeros((0, 2)), np.zeros(0), robot_radius)
    c0, big_r, rho = real.center, real.radius, real.robot_radius
    centers = np.asarray(centers, dtype=float).reshape(-1, 2)
    radii = np.asarray(radii, dtype=float).reshape(-1)
    if centers.shape[0] != radii.shape[0]:
        raise ValueError(f'{centers.shape[0]} circle centres but {radii.shape[0]} radii')
    n = radii.shape[0]
    with np.errstate(invalid='ignore'):
        valid = np.all(np.isfinite(centers), axis=1) & np.isfinite(radii) & (radii > 0.0)
        outside = np.zeros(n, dtype=bool)
        outside[valid] = np.hypot(*(centers[valid] - c0).T) - radii[valid] >= big_r
    kept = np.flatnonzero(valid & ~outside)

    keep_points = np.asarray(keep_free, dtype=float).reshape(-1, 2)
    route_points = None if route is None else np.asarray(route, dtype=float).reshape(2, 2)
    circle_c, circle_r, owner_kept, rounds, shrunk, given_up = _merge(
        centers[kept], radii[kept], 2.0 * rho + MERGE_EPS * max(1.0, big_r), keep_points,
        max_inflation, route_points)

    if clear_keep_free and keep_points.shape[0] and circle_r.size:
        # Rule 2c: no planning disk holds a keep_free point (the planner's own belief).
        reach = np.hypot(circle_c[:, None, 0] - keep_points[None, :, 0],
                         circle_c[:, None, 1] - keep_points[None, :, 1]) - rho - CLEAR_MARGIN
        circle_r = np.minimum(circle_r, reach.min(axis=1))
        gone = circle_r < MIN_SHRUNK_RADIUS
        if gone.any():
            shrunk += int(np.count_nonzero(np.isin(owner_kept, np.flatnonzero(gone))))
            remap = np.full(circle_r.size, -1, dtype=np.intp)
            remap[~gone] = np.arange(np.count_nonzero(~gone))
            owner_kept = np.where(owner_kept >= 0, remap[np.maximum(owner_kept, 0)], -1)
            circle_c, circle_r = circle_c[~gone], circle_r[~gone]

    need = np.hypot(*(circle_c - c0).T) + (circle_r + rho)
    planning_r = big_r
    if need.size and np.any(need >= big_r - rho):
        far = float(need.max()) + rho
        planning_r = max(big_r, far + max(float(grow_margin), GROW_RELATIVE * far))
    world = World(c0, planning_r, circle_c, circle_r, rho)

    owner = np.full(n, -1, dtype=np.intp)
    owner[kept] = owner_kept
    pocket = None
    if route is not None and given_up:
        pocket = _pocket(world, big_r, route_points[0], route_points[1], given_up,
                         centers[kept], radii[kept], kept)
    return SphereWorld(
        world=world, source_index=SourceIndex(owner, world.num_obstacles), owner=owner,
        ignored=np.flatnonzero(outside), dropped=np.flatnonzero(~valid),
        merged=int(kept.size - world.num_obstacles - shrunk), rounds=rounds, shrunk=shrunk,
        grown_workspace=planning_r > big_r, workspace_radius=big_r,
        covered=_covered(world, keep_free), pocket=pocket)


def _merge(centers: np.ndarray, radii: np.ndarray, margin: float,
           keep_free: np.ndarray, max_inflation: float, route: Optional[np.ndarray] = None
           ) -> Tuple[np.ndarray, np.ndarray, np.ndarray, int, int, list]:
    """
    Rules 2, 2b and 2e: merge touching circles into enclosing circles, or shrink them apart.

    Returns the circles, the circle index of every input (-1: shrunk away), the number of
    rounds, the number of inputs shrunk and the merges given up with the robot (``route[0]``)
    deeper than COVER_DEPTH inside (rule 2d: (centre, radius, input indices) each).  After
    the first round only pairs with a circle made in the round before can touch: the others
    were apart then and have not changed.
    """
    owner = np.arange(radii.size, dtype=np.intp)
    frozen = np.zeros(radii.size, dtype=bool)
    rounds = shrunk = 0
    given_up: list = []
    # Circles made in the last round; the others are known to be pairwise apart.
    fresh: Optional[np.ndarray] = None
    while radii.size > 1:
        label = spatial.overlap_components(centers, radii, margin, active=fresh)
        roots, group = np.unique(label, return_inverse=True)
        if roots.size == radii.size:
            break
        rounds += 1
        merged_c, merged_r = _enclose_groups(centers, radii, group, roots.size)
        sizes = np.bincount(group, minlength=roots.size)
        area = np.bincount(group, weights=radii * radii, minlength=roots.size)
        bad = (sizes > 1) & ((merged_r * merged_r > max_inflation * area)
                             | (np.bincount(group, weights=frozen, minlength=roots.size) > 0)
                             | _covers(merged_c, merged_r + 0.5 * margin - COVER_DEPTH,
                                       keep_free))
        if route is not None:
            bad |= (sizes > 1) & _wall_beside(centers, radii, group, roots.size, route)
        if not bad.any():
            frozen = np.bincount(group, weights=frozen, minlength=roots.size) > 0
            centers, radii = merged_c, merged_r
            owner = np.where(owner >= 0, group[np.maximum(owner, 0)], -1)
            fresh = sizes > 1
            continue
        if route is not None:
            holds = bad & _covers(merged_c, merged_r + 0.5 * margin - COVER_DEPTH,
                                  route[:1])
            member_group = np.where(owner >= 0, group[np.maximum(owner, 0)], -1)
            for g in np.flatnonzero(holds):   # at most one group holds the robot
                given_up.append((merged_c[g], float(merged_r[g]),
                                 np.flatnonzero(member_group == g)))
        # Rule 2b: the members of a bad group stay apart, each shrunk for every neighbour.
        members = bad[group]
        good = np.flatnonzero(~bad)
        index = np.full(roots.size, -1, dtype=np.intp)
        index[good] = np.arange(good.size)
        new_index = np.where(members, good.size + np.cumsum(members) - 1, index[group])
        small = _shrink(centers[members], radii[members], margin)
        centers = np.concatenate([merged_c[good], centers[members]])
        radii = np.concatenate([merged_r[good], small])
        was_frozen = np.bincount(group, weights=frozen, minlength=roots.size) > 0
        frozen = np.concatenate([was_frozen[good], np.ones(small.size, dtype=bool)])
        fresh = np.concatenate([sizes[good] > 1, np.zeros(small.size, dtype=bool)])
        owner = np.where(owner >= 0, new_index[np.maximum(owner, 0)], -1)
        gone = radii < MIN_SHRUNK_RADIUS
        if gone.any():
            shrunk += int(np.count_nonzero(np.isin(owner, np.flatnonzero(gone))))
            keep = np.flatnonzero(~gone)
            remap = np.full(radii.size, -1, dtype=np.intp)
            remap[keep] = np.arange(keep.size)
            owner = np.where(owner >= 0, remap[np.maximum(owner, 0)], -1)
            centers, radii = centers[keep], radii[keep]
            frozen, fresh = frozen[keep], fresh[keep]
    return centers, radii, owner, rounds, shrunk, given_up


def _pocket(world: World, real_r: float, robot: np.ndarray, goal: np.ndarray,
            given_up: list, centers: np.ndarray, radii: np.ndarray,
            index: np.ndarray) -> Optional[Pocket]:
    """
    Rule 2d: the smallest given-up merge that is a pocket of the robot, and its exit.

    ``given_up`` lists (C, R, members) with members indexing ``centers``/``radii`` (the
    circles as merged, rule 1 applied), ``index`` maps them to the caller's input indices;
    the exit must be free in ``world`` and inside the real workspace (radius ``real_r``).
    """
    rho = world.robot_radius
    angle = (2.0 * np.pi / POCKET_DIRECTIONS) * np.arange(POCKET_DIRECTIONS)
    ux, uy = np.cos(angle), np.sin(angle)
    for c, r, members in sorted(given_up, key=lambda entry: entry[1]):
        if np.hypot(*(goal - c)) <= r + rho:
            continue                       # the goal is in it too: no obstacle between them
        # the way out: along u_k the circle |p - C| = R + 2 rho is reached at t_exit
        fx, fy = robot[0] - c[0], robot[1] - c[1]
        b = ux * fx + uy * fy
        t_exit = -b + np.sqrt(np.maximum(b * b - (fx * fx + fy * fy - (r + 2.0 * rho) ** 2),
                                         0.0))
        # ... and the first grown member disk at t_hit (0 when the robot is in one and the
        # direction goes in, inf when missed)
        mx, my = robot[0] - centers[members, 0], robot[1] - centers[members, 1]
        bm = ux[:, None] * mx + uy[:, None] * my
        cm = mx * mx + my * my - (radii[members] + rho) ** 2
        disc = bm * bm - cm
        t_in = -bm - np.sqrt(np.maximum(disc, 0.0))
        t_hit = np.where(cm < 0.0, np.where(bm < 0.0, 0.0, np.inf),
                         np.where((disc >= 0.0) & (t_in >= 0.0), t_in, np.inf)).min(axis=1)
        ex, ey = robot[0] + t_exit * ux, robot[1] + t_exit * uy
        points = np.column_stack([ex, ey])
        free = real_r - rho - np.hypot(ex - world.center[0], ey - world.center[1]) > 0.0
        if world.num_obstacles:
            free &= world.surface_distances(points).min(axis=1) > 0.0
        closed = t_hit <= t_exit
        if 2 * np.count_nonzero(closed) <= POCKET_DIRECTIONS:
            continue                       # open on more than half: beside it, not inside
        open_ = ~closed & free
        if not open_.any():
            continue
        k = _widest_fan_middle(open_)
        return Pocket(center=np.asarray(c, dtype=float).copy(), radius=r,
                      exit=np.array([ex[k], ey[k]]), members=index[members])
    return None


def _widest_fan_middle(open_: np.ndarray) -> int:
    """Return the middle index of the longest circular run of True (some entry False)."""
    n = open_.size
    shift = int(np.argmin(open_))          # start the scan on a closed direction
    rolled = np.roll(open_, -shift).astype(np.int8)
    edges = np.diff(np.concatenate([[0], rolled, [0]]))
    starts, ends = np.flatnonzero(edges == 1), np.flatnonzero(edges == -1)
    longest = int(np.argmax(ends - starts))
    return int((shift + (starts[longest] + ends[longest] - 1) // 2) % n)


def _wall_beside(centers: np.ndarray, radii: np.ndarray, group: np.ndarray, count: int,
                 route: np.ndarray) -> np.ndarray:
    """Rule 2e: per group, whether it is flat with both route points on one side of it."""
    n = np.bincount(group, minlength=count).astype(float)
    mx = np.bincount(group, centers[:, 0], count) / n
    my = np.bincount(group, centers[:, 1], count) / n
    dx, dy = centers[:, 0] - mx[group], centers[:, 1] - my[group]
    theta = 0.5 * np.arctan2(2.0 * np.bincount(group, dx * dy, count),
                             np.bincount(group, dx * dx - dy * dy, count))
    ax, ay = np.cos(theta), np.sin(theta)
    along = dx * ax[group] + dy * ay[group]
    across = np.abs(dy * ax[group] - dx * ay[group]) + radii
    low, high, width = np.full(count, np.inf), np.full(count, -np.inf), np.zeros(count)
    np.minimum.at(low, group, along - radii)
    np.maximum.at(high, group, along + radii)
    np.maximum.at(width, group, across)
    side = (route[:, 1, None] - my) * ax - (route[:, 0, None] - mx) * ay   # (2, count)
    return ((width <= FLAT_RATIO * 0.5 * (high - low)) & (side[0] * side[1] > 0.0)
            & (np.abs(side).min(axis=0) > width))


def _covers(centers: np.ndarray, reach: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Return, per circle, whether it reaches any of ``points`` (one row per circle)."""
    if points.shape[0] == 0:
        return np.zeros(reach.size, dtype=bool)
    d = np.hypot(centers[:, None, 0] - points[None, :, 0],
                 centers[:, None, 1] - points[None, :, 1])
    return np.any(d <= reach[:, None], axis=1)


def _shrink(centers: np.ndarray, radii: np.ndarray, margin: float) -> np.ndarray:
    """
    Rule 2b: radii for which no two grown disks of ``centers`` touch.

    Each touching pair shares the room between them in proportion to the radii:
    r_i' = min(r_i, min_j r_i / (r_i + r_j) (|c_i - c_j| - margin) (1 - 1e-9)).
    """
    i, j = spatial.overlapping_pairs(centers, radii, margin)
    out = radii.copy()
    if i.size:
        room = (np.hypot(*(centers[i] - centers[j]).T) - margin) * (1.0 - 1e-9)
        total = radii[i] + radii[j]
        np.minimum.at(out, i, radii[i] / total * room)
        np.minimum.at(out, j, radii[j] / total * room)
    return np.maximum(out, 0.0)


def enclosing_circle(centers: np.ndarray, radii: np.ndarray) -> Tuple[np.ndarray, float]:
    """
    Return (C, R), the smallest circle enclosing every disk: R >= |C - c_i| + r_i for all i.

    Exact up to rounding (see the module docstring); R is padded by a relative 1e-12.
    """
    centers = np.asarray(centers, dtype=float).reshape(-1, 2)
    radii = np.asarray(radii, dtype=float).reshape(-1)
    if radii.size == 0:
        raise ValueError('no circles to enclose')
    c, r = _enclose_groups(centers, radii, np.zeros(radii.size, dtype=np.intp), 1,
                           pad_singletons=True)
    return c[0], float(r[0])


def _group_max(values: np.ndarray, starts: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
    """Per contiguous group (starting at ``starts``): the maximum and its first position."""
    top = np.maximum.reduceat(values, starts)
    sizes = np.diff(np.append(starts, values.size))
    hit = values == np.repeat(top, sizes)
    pos = np.where(hit, np.arange(values.size), values.size)
    return top, np.minimum.reduceat(pos, starts)


def _enclose_groups(centers: np.ndarray, radii: np.ndarray, group: np.ndarray, count: int,
                    pad_singletons: bool = False) -> Tuple[np.ndarray, np.ndarray]:
    """
    Smallest enclosing circle of every group of circles (``group[i]`` in [0, count)).

    Groups of one circle are copied unchanged (unless ``pad_singletons``); the others run
    the farthest-violator iteration together, each step vectorised over the groups.
    """
    sizes = np.bincount(group, minlength=count)
    order = np.argsort(group, kind='stable')
    x, y, r = centers[order, 0], centers[order, 1], radii[order]
    starts = np.concatenate([[0], np.cumsum(sizes)[:-1]]).astype(np.intp)
    out_c = np.empty((count, 2))
    out_r = np.empty(count)
    single = sizes == 1
    out_c[single] = np.column_stack([x[starts[single]], y[starts[single]]])
    out_r[single] = r[starts[single]]
    multi = np.flatnonzero(sizes > 1) if not pad_singletons else np.flatnonzero(sizes > 0)
    if multi.size == 0:
        return out_c, out_r

    # Basis: start from each group's largest circle (three slots, repeated).
    _, biggest = _group_max(r, starts)
    basis = np.repeat(biggest[multi, None], 3, axis=1)
    cx, cy, cr = x[basis[:, 0]], y[basis[:, 0]], r[basis[:, 0]].copy()
    active = np.arange(multi.size)
    for _ in range(MAX_ENCLOSE_ITERATIONS):
        g = multi[active]
        row, member = spatial.expand_ranges(starts[g], starts[g] + sizes[g])
        out = np.hypot(x[member] - cx[active][row], y[member] - cy[active][row]) + r[member]
        block = np.concatenate([[0], np.cumsum(sizes[g])[:-1]]).astype(np.intp)
        top, at = _group_max(out, block)
        tol = _ENCLOSE_PAD * 0.01 * (1.0 + cr[active] + np.abs(cx[active]) + np.abs(cy[active]))
        violated = top - cr[active] > tol
        active, violator = active[violated], member[at[violated]]
        if active.size == 0:
            break
        slots = np.column_stack([basis[active], violator])
        best_c, best_r, best_basis = _best_support(x, y, r, slots)
        cx[active], cy[active], cr[active] = best_c[:, 0], best_c[:, 1], best_r
        basis[active] = best_basis

    # The radius that encloses every member, whatever the iteration reached.
    row, member = spatial.expand_ranges(starts[multi], starts[multi] + sizes[multi])
    out = np.hypot(x[member] - cx[row], y[member] - cy[row]) + r[member]
    top, _ = _group_max(out, np.concatenate([[0], np.cumsum(sizes[multi])[:-1]]).astype(np.intp))
    out_c[multi] = np.column_stack([cx, cy])
    out_r[multi] = top + _ENCLOSE_PAD * (1.0 + top + np.abs(cx) + np.abs(cy))
    return out_c, out_r


def _best_support(x: np.ndarray, y: np.ndarray, r: np.ndarray, slots: np.ndarray
                  ) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    """
    Return the smallest circle enclosing the four circles ``slots`` (G, 4), violator in slot 3.

    Candidate centres come from the supports that hold the violator: itself, itself with
    one basis circle (two tangent circles) and itself with two (the two Apollonius roots).
    Each candidate's radius is max_k(|C - c_k| + r_k) over the four circles, so every
    candidate encloses them and the smallest is the exact enclosing circle.
    Returns (centres (G, 2), radii (G,), new basis (G, 3)).
    """
    sx, sy, sr = x[slots], y[slots], r[slots]
    cand = [np.stack([sx[:, 3], sy[:, 3]], axis=-1)[:, None, :]]
    supports = [_SINGLE.repeat(slots.shape[0], axis=0)[:, None, :]]
    a, b = _PAIRS[:, 0], _PAIRS[:, 1]
    cand.append(_pair_center(sx[:, a], sy[:, a], sr[:, a], sx[:, b], sy[:, b], sr[:, b]))
    supports.append(np.broadcast_to(_PAIRS, (slots.shape[0],) + _PAIRS.shape))
    t = _TRIPLES
    roots = _apollonius_centers(*(v[:, t[:, k]] for k in range(3) for v in (sx, sy, sr)))
    cand.append(roots)
    supports.append(np.broadcast_to(np.concatenate([t, t]),
                                    (slots.shape[0], 2 * t.shape[0], 3)))
    cand = np.concatenate(cand, axis=1)
    supports = np.concatenate(supports, axis=1)
    with np.errstate(invalid='ignore'):
        reach = np.hypot(cand[:, :, None, 0] - sx[:, None, :],
                         cand[:, :, None, 1] - sy[:, None, :]) + sr[:, None, :]
    radius = reach.max(axis=2)
    radius[~np.isfinite(radius)] = np.inf
    best = np.argmin(radius, axis=1)
    rows = np.arange(slots.shape[0])
    chosen = supports[rows, best]
    return cand[rows, best], radius[rows, best], slots[rows[:, None], chosen]


def _pair_center(x1: np.ndarray, y1: np.ndarray, r1: np.ndarray,
                 x2: np.ndarray, y2: np.ndarray, r2: np.ndarray) -> np.ndarray:
    """
    Centre of the circle through the far sides of two circles (..., 2).

    C = (c1 + c2) / 2 + (c2 - c1) (r2 - r1) / (2 d), d = |c2 - c1|, radius (d + r1 + r2) / 2;
    NaN for d = 0 (then one circle holds the other and the single candidate wins).
    """
    dx, dy = x2 - x1, y2 - y1
    with np.errstate(invalid='ignore', divide='ignore'):
        t = 0.5 + 0.5 * (r2 - r1) / np.hypot(dx, dy)
    return np.stack([x1 + t * dx, y1 + t * dy], axis=-1)


def _apollonius_centers(x1: np.ndarray, y1: np.ndarray, r1: np.ndarray,
                        x2: np.ndarray, y2: np.ndarray, r2: np.ndarray,
                        x3: np.ndarray, y3: np.ndarray, r3: np.ndarray) -> np.ndarray:
    """
    Centres of the circles internally tangent to three circles: |P - c_k| = R - r_k.

    With c1 at the origin, subtracting the first equation from the others is linear:
    2 P . p_k = |p_k|^2 - r_k^2 + r1^2 + 2 R (r_k - r1), k = 2, 3, so P = P0 + P1 R, and
    |P|^2 = (R - r1)^2 is a quadratic in R.  Both roots are returned (..., 2 * T, 2); NaN
    where the centres are collinear or there is no real root.
    """
    with np.errstate(invalid='ignore', divide='ignore', over='ignore'):
        ax, ay, bx, by = x2 - x1, y2 - y1, x3 - x1, y3 - y1
        det = 2.0 * (ax * by - ay * bx)
        u2 = ax * ax + ay * ay - r2 * r2 + r1 * r1
        u3 = bx * bx + by * by - r3 * r3 + r1 * r1
        w2, w3 = 2.0 * (r2 - r1), 2.0 * (r3 - r1)
        p0x, p0y = (u2 * by - u3 * ay) / det, (u3 * ax - u2 * bx) / det
        p1x, p1y = (w2 * by - w3 * ay) / det, (w3 * ax - w2 * bx) / det
        qa = p1x * p1x + p1y * p1y - 1.0
        qb = 2.0 * (p0x * p1x + p0y * p1y + r1)
        qc = p0x * p0x + p0y * p0y - r1 * r1
        disc = np.sqrt(qb * qb - 4.0 * qa * qc)
        linear = np.abs(qa) < 1e-12
        root_a = np.where(linear, -qc / qb, (-qb + disc) / (2.0 * qa))
        root_b = np.where(linear, -qc / qb, (-qb - disc) / (2.0 * qa))
        big_r = np.concatenate([root_a, root_b], axis=-1)
        px = np.concatenate([p0x, p0x], axis=-1) + np.concatenate([p1x, p1x], axis=-1) * big_r
        py = np.concatenate([p0y, p0y], axis=-1) + np.concatenate([p1y, p1y], axis=-1) * big_r
        ox, oy = np.concatenate([x1, x1], axis=-1), np.concatenate([y1, y1], axis=-1)
    return np.stack([px + ox, py + oy], axis=-1)


def _covered(world: World, keep_free: Sequence[Sequence[float]]) -> Dict[int, int]:
    """Map each keep_free point held by a grown planning obstacle to that obstacle."""
    points = np.asarray(keep_free, dtype=float).reshape(-1, 2)
    if points.shape[0] == 0 or world.num_obstacles == 0:
        return {}
    if not np.all(np.isfinite(points)):
        raise ValueError(f'keep_free points must be finite, got {points.tolist()}')
    m = world.num_obstacles
    disks = np.concatenate([world.obstacle_centers, points])
    reach = np.concatenate([world.effective_radii, np.zeros(points.shape[0])])
    i, j = spatial.overlapping_pairs(disks, reach)
    hold = (i < m) & (j >= m)
    covered: Dict[int, int] = {}
    for k, obstacle in zip((j[hold] - m).tolist(), i[hold].tolist()):
        covered.setdefault(k, obstacle)
    return covered
