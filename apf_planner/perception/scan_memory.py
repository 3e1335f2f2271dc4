# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
The scan groups remembered for the current goal: the planner's memory of what the lidar saw.

The lidar sees a group in parts from some places (a U's arm edge-on from beside its tip: the
tip and the rest are two objects with a gap the robot cannot pass).  Remembered, the group
stays one obstacle for the planner, so that the navigation function does not lead into the
gap.  Planning only: every step is still checked against the real shapes (free_space.py).
The memory rule, in three parts (numpy over the remembered circles, no rclpy):

1. **The remember rule** (``remember``): a planning obstacle merged by the merge rule
   (world/builder.py) from two or more circles of the newest scan and nothing else (no
   marker or obstacles.* circle: markers are complete sets; no remembered circle: memory
   never feeds itself), or the enclosing circle of a pocket (the pocket rule,
   world/pockets.py) of scan circles only.  A new circle inside a
   remembered one is not kept, a remembered one inside a new one is replaced; at most
   MAX_REMEMBERED, the oldest forgotten first.
2. **The newest-scan rule** (``forget_unseen``): a remembered circle is forgotten at once
   unless (i) some point of the newest scan lies inside it, and (ii) the newest scan sees no
   free way through it as wide as the robot: no run of consecutive beams, spanning at least
   2 robot_radius at the circle's centre distance (one beam for a point robot), each of which
   enters the circle, passes within half its radius of its centre and returns beyond it (or
   not at all); in a full scan a run may cross its seam.  Beams ending
   inside the circle (into a U's pocket, at its base) see no way through; a gap narrower than
   the robot between a group's boxes is not one either.
3. **The use rule** (``added_to``): a remembered circle that holds the robot, the goal or
   the differential plan's head deeper than COVER_DEPTH (grown by the robot radius) is left
   out: there the shrink, clear and pocket rules of world/builder.py decide from what is
   seen now.
4. The Navigator clears the memory with every new goal (or none).
"""

from __future__ import annotations

from typing import Optional, Sequence

import numpy as np

from ..world.builder import COVER_DEPTH, SphereWorld
from ..world.geometry import is_full_scan, ray_disk

#: Scan groups remembered per goal (the remember rule); the oldest is forgotten first.
MAX_REMEMBERED = 16


class ScanMemory:
    """The remembered scan groups: circles ``centers`` (K, 2), ``radii`` (K,)."""

    def __init__(self) -> None:
        """Remember nothing."""
        self.clear()

    def __len__(self) -> int:
        """Return the number of remembered circles."""
        return int(self.radii.size)

    def clear(self) -> None:
        """Forget every remembered circle (a new goal, or none)."""
        self.centers, self.radii = np.zeros((0, 2)), np.zeros(0)

    def added_to(self, centers: np.ndarray, radii: np.ndarray,
                 keep_free: Sequence[Sequence[float]], robot_radius: float) -> tuple:
        """Return (centres, radii) with the remembered circles that may be used (the use rule)."""
        if self.radii.size == 0:
            return centers, radii
        c, r = self.centers, self.radii
        reach = r + robot_radius - COVER_DEPTH
        use = np.ones(r.size, dtype=bool)
        for point in keep_free:  # the robot, the goal, the plan's head: three at most
            use &= np.hypot(*(c - np.asarray(point, dtype=float)).T) > reach
        return np.vstack([centers, c[use]]), np.concatenate([radii, r[use]])

    def remember(self, built: SphereWorld, first_scan: int, scan_count: int) -> None:
        """
        Remember the scan groups of a new planning world (the remember rule).

        The circles given to build_sphere_world from index ``first_scan`` on, ``scan_count``
        of them, are the newest scan's.
        """
        if scan_count == 0:
            return
        owner = built.owner
        scan = np.zeros(owner.size, dtype=bool)
        scan[first_scan:first_scan + scan_count] = True
        count = built.world.num_obstacles
        valid = owner >= 0
        members = np.bincount(owner[valid], minlength=count)
        foreign = np.bincount(owner[valid & ~scan], minlength=count)
        merged = (members > 1) & (foreign == 0)
        c = [self.centers, built.world.obstacle_centers[merged]]
        r = [self.radii, built.world.obstacle_radii[merged]]
        pocket = built.pocket
        if pocket is not None and np.all(scan[pocket.members]):
            c.append(pocket.center.reshape(1, 2))
            r.append(np.array([pocket.radius]))
        c, r = np.vstack(c), np.concatenate(r)
        if r.size == self.radii.size:
            return
        # j inside i: |c_i - c_j| + r_j <= r_i; of two equal circles the newer is kept
        inside = np.hypot(*(c[:, None] - c[None]).transpose(2, 0, 1)) + r[None] <= r[:, None]
        np.fill_diagonal(inside, False)
        order = np.arange(r.size)
        inside &= (r[:, None] > r[None]) | (order[:, None] > order[None])
        keep = ~inside.any(axis=0)
        self.centers = c[keep][-MAX_REMEMBERED:]
        self.radii = r[keep][-MAX_REMEMBERED:]

    def forget_unseen(self, points: Optional[np.ndarray], beams: Optional[tuple],
                      robot_radius: float) -> None:
        """
        Keep the remembered circles that the newest scan agrees with (the newest-scan rule).

        ``points`` (N, 2) are the newest scan's points (None: no scan); ``beams`` is (sensor
        (2,), beam angles (B,), ranges (B,), inf for no return), or None (a scan given as
        obstacles only: the newest-scan rule's (i) alone).
        """
        if self.radii.size == 0:
            return
        c, r = self.centers, self.radii
        if points is None or points.shape[0] == 0:
            self.clear()
            return
        d2 = ((points[None, :, :] - c[:, None, :]) ** 2).sum(axis=-1)     # (M, N)
        keep = (d2 <= (r * r)[:, None]).any(axis=1)
        if beams is not None and keep.any():
            sensor, angles, ranges = beams
            fx, fy = sensor[0] - c[:, 0], sensor[1] - c[:, 1]             # (M,)
            ux, uy = np.cos(angles), np.sin(angles)                       # (B,)
            hit = ray_disk(fx[:, None], fy[:, None], ux[None], uy[None], r[:, None])  # (M, B)
            miss2 = (fx * fx + fy * fy)[:, None] - hit.b * hit.b          # squared offset
            through = ((miss2 <= (0.25 * r * r)[:, None]) & (-hit.b > 0.0)
                       & (ranges[None] > hit.exit))
            # longest run of consecutive crossing beams, per circle (around the seam of a
            # full scan too: the beams are laid out twice, the run capped at all of them)
            step = abs(float(angles[1] - angles[0])) if angles.size > 1 else 0.0
            if angles.size > 1 and is_full_scan(angles.size, step):
                through = np.concatenate([through, through], axis=1)
            index = np.arange(through.shape[1])
            last_gap = np.maximum.accumulate(np.where(through, -1, index[None]), axis=1)
            run = np.minimum((index[None] - last_gap).max(axis=1), angles.size)
            width = run * step * np.hypot(fx, fy)
            # a point robot passes through any crossing beam; a robot of radius rho needs a
            # run as wide as 2 rho
            keep &= (run == 0) | (width < 2.0 * robot_radius)
        self.centers, self.radii = c[keep], r[keep]
