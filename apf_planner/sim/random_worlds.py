# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
A seeded generator of random valid sphere worlds (for tests and benchmarks).

Obstacles are disks with radii drawn uniformly from ``radius_range``, placed by rejection
sampling so that every pair of surfaces and every surface and the boundary are at least
``clearance`` apart; start and goal are in free space at least ``endpoint_clearance`` from
every surface and at least ``min_start_goal_distance`` apart.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..world.world import World


@dataclass(frozen=True)
class RandomScenario:
    """One random world with its start and goal."""

    world: World
    start: np.ndarray
    goal: np.ndarray
    seed: int


def random_scenario(num_obstacles: int, seed: int, workspace_radius: float = 10.0,
                    radius_range: tuple = (0.3, 1.2), clearance: float = 0.1,
                    endpoint_clearance: float = 0.3, min_start_goal_distance: float = 8.0,
                    max_tries: int = 200000) -> RandomScenario:
    """Return a valid random sphere world; the same arguments give the same world."""
    rng = np.random.default_rng(seed)
    centers = np.empty((0, 2))
    radii = np.empty(0)
    tries = 0
    while len(radii) < num_obstacles:
        tries += 1
        if tries > max_tries:
            raise RuntimeError(f'could not place {num_obstacles} obstacles (seed {seed})')
        r = rng.uniform(*radius_range)
        c = _uniform_in_disk(rng, workspace_radius - r - clearance)
        if len(radii) and np.any(np.hypot(*(centers - c).T) < radii + r + clearance):
            continue
        centers = np.vstack([centers, c])
        radii = np.append(radii, r)
    world = World(np.zeros(2), float(workspace_radius), centers, radii)
    for _ in range(max_tries):
        start = _uniform_in_disk(rng, workspace_radius - endpoint_clearance)
        goal = _uniform_in_disk(rng, workspace_radius - endpoint_clearance)
        if (np.hypot(*(goal - start)) >= min_start_goal_distance
                and world.clearance(start) >= endpoint_clearance
                and world.clearance(goal) >= endpoint_clearance):
            return RandomScenario(world, start, goal, seed)
    raise RuntimeError(f'could not place start and goal (seed {seed})')


def _uniform_in_disk(rng: np.random.Generator, radius: float) -> np.ndarray:
    """Return a point uniformly distributed in the disk of ``radius`` about the origin."""
    angle = rng.uniform(0.0, 2.0 * np.pi)
    return np.sqrt(rng.uniform()) * radius * np.array([np.cos(angle), np.sin(angle)])
