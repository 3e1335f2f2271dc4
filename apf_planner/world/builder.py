# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
Make any set of circles a valid sphere world without losing occupied space: the rules' driver.

A live robot graph reports circles (centres c_i, radii r_i) that may overlap one another,
straddle the workspace boundary or lie outside it.  ``build_sphere_world`` turns them into
a valid ``World`` (disjoint disks strictly inside a disk workspace) by these rules, with
c0, R the workspace disk and rho = robot_radius:

* **The drop rule** (defensive): an input with a non-finite centre or a radius that is not
  a positive finite number is dropped (listed in ``SphereWorld.dropped``).
* **The ignore rule**: an input entirely outside the workspace disk, |c_i - c0| - r_i >= R,
  is ignored (listed in ``SphereWorld.ignored``); the robot never goes there.
* **The merge rule**: inputs whose grown disks (r + rho) overlap or touch,
  |c_i - c_j| <= r_i + r_j + 2 rho + eps  (eps = MERGE_EPS max(1, R)),
  are joined (union-find over ``disks.overlap_components``), and each connected component
  of two or more is replaced by its smallest enclosing circle (enclosing.py), which
  contains every member disk: R_k >= |C_k - c_i| + r_i.  The new circles may overlap
  others, so the merge repeats until no two grown disks touch; every round removes at least
  one circle, so there are at most N rounds (2 for dense sets, about 12 when merges cascade
  across a sparse set).  Circles that take part in no merge are kept bit for bit, and the
  planning obstacles keep the order of their smallest input index.
* **The shrink rule** (instead of a merge): a merge would be worse than the overlap when its
  enclosing circle holds a ``keep_free`` point (the robot, the goal) deeper than
  COVER_DEPTH (the walls of the room the robot is in, seen as chains of circles, would
  become one circle swallowing the robot), or, when asked, invents much occupied space
  (area above ``max_inflation`` times the members').  Then the members stay apart, each
  shrunk so that no two grown disks touch,
  r_i' = min(r_i, min_j r_i / (r_i + r_j) (|c_i - c_j| - 2 rho - eps)), and take part in
  no further merge (a circle shrunk below MIN_SHRUNK_RADIUS leaves).  With the clear rule
  these are the rules that give up occupied space, in the planner's belief only: every
  step is still checked against the real shapes (free_space.py), so the robot keeps off
  them.
* **The clear rule** (with ``clear_keep_free``, as the node does for the robot and the
  goal): a planning disk that would hold a ``keep_free`` point, grown by rho, shrinks about
  its centre to leave it (the planner must start from free space); the real shapes still
  stop a robot that is really covered.
* **The pocket rule** (with ``route = (robot, goal)``; the robot must be a ``keep_free``
  point): whether a merge given up by the shrink rule is a U around the robot, and its
  exit (pockets.py).  The planning world is still the one of the shrink rule (the members
  shrunk apart, with gaps that the real shapes close); the hybrid planner leaves the pocket
  by its exit before it descends to the goal.
* **The wall rule** (with ``route``): a merge is given up as by the shrink rule when its
  group is *flat* and has the robot and the goal on the same side.  Flat: with m the mean
  of the members' centres and a the principal axis of their spread
  (geometry.principal_axis), every member lies in the strip |(c_i - m) x a| + r_i <= w, and
  w <= FLAT_RATIO l, 2 l the members' extent along a.  Same side: (robot - m) x a and
  (goal - m) x a have the same sign and both exceed w.  The enclosing circle of a wall of
  length 2 l reaches about l in front of it, over free space the robot needs (the room it
  is in), and the robot never has to cross that wall; a wall between the robot and the goal
  is still merged, so that the navigation function goes around it instead of into the gaps
  between its circles.
* **The grow rule**: if some grown obstacle is not strictly inside the shrunk workspace,
  |C_k - c0| + R_k + rho >= R - rho, the *planning* workspace radius grows about the same
  centre to
  R' = max_k(|C_k - c0| + R_k + 2 rho) + max(grow_margin, GROW_RELATIVE max_k(...))
  (grow_margin = GROW_MARGIN = 1 mm by default), so a straddling obstacle stays a whole
  obstacle.  The robot is still held inside the real workspace (radius R) by the planner's
  own safety check.

Result: ``SphereWorld.world`` is a valid ``World`` (it validates itself): every input that
is not ignored, dropped or shrunk (the shrink, clear and wall rules) lies inside one
planning disk, the planning disks are pairwise disjoint once grown by rho, and all are
strictly inside the planning workspace.

Cost: O(N log N + K) per round for K overlapping pairs, no Python loop per circle; after the
first round only the pairs with a circle made in the round before are searched.  About 20 ms
for 10^4 mostly disjoint circles, 65 ms for 10^4 that cascade into one (12 rounds), 0.5 s for
10^5 (``python -m benchmarks.sphere_world_bench``).

One module though just over 400 lines: one idea, the builder's rules run in one loop.
"""

from __future__ import annotations

import collections.abc
from dataclasses import dataclass, field
from typing import Dict, Iterator, List, Optional, Sequence, Tuple

import numpy as np

from . import disks as spatial
from .enclosing import enclose_groups
from .geometry import principal_axis
from .pockets import find_pocket
from .world import Pocket, World

#: Smallest growth (m) of the planning workspace beyond the farthest grown obstacle (the
#: grow rule).
GROW_MARGIN = 1e-3

#: Relative growth of the planning workspace beyond the farthest grown obstacle (the grow
#: rule).
GROW_RELATIVE = 1e-6

#: The shrink rule: a merge whose enclosing circle has more than this times the members' area of
#: disks shrinks the members apart instead (off by default: a closed U of obstacles must
#: become one obstacle for the navigation function to lead around it).
MAX_MERGE_INFLATION = np.inf

#: The shrink rule: a circle shrunk below this radius (m) leaves the planning world.
MIN_SHRUNK_RADIUS = 1e-3

#: The shrink rule: a merge gives way to a keep_free point only if it would hold the point
#: deeper than this (m); a shallower one is merged and cleared off the point by the clear
#: rule (hysteresis: a robot that reached the surface of a merged obstacle does not dissolve
#: it).
COVER_DEPTH = 0.5

#: The clear rule: the gap (m) left between a keep_free point and a planning disk shrunk off it.
CLEAR_MARGIN = 1e-6

#: The wall rule: a group is flat (a wall) when its half-width is at most this times its
#: half-length.
FLAT_RATIO = 0.4

#: Touch tolerance of the merge rule, relative to max(1, R).
MERGE_EPS = 1e-9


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
        The valid planning ``World`` (radius ``world.radius`` is R', the grow rule).
    source_index:
        ``source_index[k]``: the input indices inside planning obstacle k.
    owner:
        (N,) planning obstacle of each input; -1 for ignored and dropped inputs.
    ignored:
        Indices of the inputs entirely outside the workspace (the ignore rule).
    dropped:
        Indices of the inputs with a non-finite centre or a non-positive radius (the drop rule).
    merged:
        How many inputs were merged into others (the merge rule).
    shrunk:
        How many inputs were shrunk away (the shrink rule: radius below
        MIN_SHRUNK_RADIUS).
    rounds:
        Merge rounds that changed something (the merge rule).
    grown_workspace:
        True when the planning workspace is larger than the real one (the grow rule).
    workspace_radius:
        The real workspace radius R.
    covered:
        For each ``keep_free`` point index that is not free, the planning obstacle covering it.
    pocket:
        The robot's pocket and its exit (the pocket rule), or None.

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
    Build a valid planning world from arbitrary circles by the module's rules.

    ``center``/``radius`` is the real workspace disk, ``centers`` (N, 2) and ``radii`` (N,)
    the circles, ``keep_free`` (K, 2) points such as the robot and the goal whose covering
    planning obstacle, if any, is reported in ``covered``; ``route = (robot, goal)``
    asks for the robot's pocket (the pocket rule).  Raises InvalidWorldError for a bad workspace or
    robot radius and ValueError for mismatched shapes.  (One function of ~70 lines: the rules'
    driver, each rule a few lines in the order of the module docstring.)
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
        # The clear rule: no planning disk holds a keep_free point (the planner's own belief).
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
        pocket = find_pocket(world, big_r, route_points[0], route_points[1], given_up,
                             centers[kept], radii[kept], kept)
    return SphereWorld(
        world=world, source_index=SourceIndex(owner, world.num_obstacles), owner=owner,
        ignored=np.flatnonzero(outside), dropped=np.flatnonzero(~valid),
        merged=int(kept.size - world.num_obstacles - shrunk), rounds=rounds, shrunk=shrunk,
        grown_workspace=planning_r > big_r, workspace_radius=big_r,
        covered=_covered(world, keep_free), pocket=pocket)


# One function (~71 lines): one loop of merge rounds; the wall, pocket and shrink rules act
# inside a round on the round's own arrays.
def _merge(centers: np.ndarray, radii: np.ndarray, margin: float,
           keep_free: np.ndarray, max_inflation: float, route: Optional[np.ndarray] = None
           ) -> Tuple[np.ndarray, np.ndarray, np.ndarray, int, int, list]:
    """
    Merge touching circles into enclosing circles, or shrink them apart.

    The merge, shrink and wall rules.

    Returns the circles, the circle index of every input (-1: shrunk away), the number of
    rounds, the number of inputs shrunk and the merges given up with the robot (``route[0]``)
    deeper than COVER_DEPTH inside (the pocket rule: (centre, radius, input indices) each).  After
    the first round only pairs with a circle made in the round before can touch: the others
    were apart then and have not changed.  (One function of ~70 lines: the round's state -
    circles, owners, frozen and fresh flags - is updated in one place.)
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
        merged_c, merged_r = enclose_groups(centers, radii, group, roots.size)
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
        # The shrink rule: the members of a bad group stay apart, each shrunk for every neighbour.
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


def _wall_beside(centers: np.ndarray, radii: np.ndarray, group: np.ndarray, count: int,
                 route: np.ndarray) -> np.ndarray:
    """Return, per group, whether the wall rule gives it up (flat, the route on one side)."""
    n = np.bincount(group, minlength=count).astype(float)
    mx = np.bincount(group, centers[:, 0], count) / n
    my = np.bincount(group, centers[:, 1], count) / n
    dx, dy = centers[:, 0] - mx[group], centers[:, 1] - my[group]
    ax, ay = principal_axis(np.bincount(group, dx * dy, count),
                            np.bincount(group, dx * dx - dy * dy, count))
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
    Return the shrink rule's radii, for which no two grown disks of ``centers`` touch.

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
