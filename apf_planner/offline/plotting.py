# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""Pictures of worlds and paths (matplotlib, imported only here and only when used)."""

from __future__ import annotations

from typing import Optional, Sequence

import numpy as np

from ..world.grid_world import GridWorld
from ..world.world import World

METHOD_COLOURS = {'traditional': 'tab:red', 'improved': 'tab:blue', 'hybrid': 'tab:green'}


def _pyplot():
    """Import matplotlib with a file-only backend."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    return plt


def draw_grid_world(ax, world: GridWorld, start=None, goal=None) -> None:
    """Draw a grid world's obstacle cells (dark), its free cells (white), start and goal."""
    width, height = world.grid.size
    x0, y0 = world.origin
    shade = np.where(world.mask, 0.2, np.where(world.free, 1.0, 0.85))
    ax.imshow(shade, origin='lower', cmap='gray', vmin=0.0, vmax=1.0,
              extent=(x0, x0 + width, y0, y0 + height), interpolation='nearest')
    if start is not None:
        ax.plot(*start, 'ko', ms=6, label='start')
    if goal is not None:
        ax.plot(*goal, marker='*', color='gold', mec='k', ms=14, ls='', label='goal')
    ax.set_aspect('equal')
    ax.set_xlabel('x (m)')
    ax.set_ylabel('y (m)')


def draw_world(ax, world: World, influence_distance: Optional[float] = None,
               start=None, goal=None) -> None:
    """Draw the workspace, obstacles, their influence rings, start and goal on ``ax``."""
    if isinstance(world, GridWorld):
        draw_grid_world(ax, world, start, goal)
        return
    from matplotlib.patches import Circle
    ax.add_patch(Circle(world.center, world.radius, fill=False, color='k', lw=1.5))
    for (x, y), r in zip(world.obstacle_centers, world.obstacle_radii):
        ax.add_patch(Circle((x, y), r, color='0.45'))
        if influence_distance:
            ax.add_patch(Circle((x, y), r + world.robot_radius + influence_distance,
                                fill=False, ls=':', color='0.55', lw=0.8))
    if start is not None:
        ax.plot(*start, 'ko', ms=6, label='start')
    if goal is not None:
        ax.plot(*goal, marker='*', color='gold', mec='k', ms=14, ls='', label='goal')
    ax.set_aspect('equal')
    pad = 0.5
    ax.set_xlim(world.center[0] - world.radius - pad, world.center[0] + world.radius + pad)
    ax.set_ylim(world.center[1] - world.radius - pad, world.center[1] + world.radius + pad)
    ax.set_xlabel('x (m)')
    ax.set_ylabel('y (m)')


def draw_path(ax, path: Sequence, label: str, colour: str, switch_points=(),
              status: str = '') -> None:
    """Draw one path, its end and the points where the hybrid switched fields."""
    points = np.asarray(path, dtype=float).reshape(-1, 2)
    ax.plot(points[:, 0], points[:, 1], '-', color=colour, lw=1.6,
            label=f'{label} ({status})' if status else label)
    ax.plot(points[-1, 0], points[-1, 1], 'x', color=colour, ms=9, mew=2)
    for i, (x, y) in enumerate(switch_points):
        ax.plot(x, y, 'D', color='m', ms=7, mec='k',
                label='switch to navigation function' if i == 0 else None)


def save_plan_figure(out: str, world: World, results: dict, influence_distance: float,
                     start, goal, title: str = '') -> None:
    """Save a figure with the world and one path per method ({method: PlanResult})."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(5.5, 5.5), dpi=110)
    draw_world(ax, world, influence_distance, start, goal)
    for method, result in results.items():
        if result.path:
            draw_path(ax, result.path, method, METHOD_COLOURS.get(method, 'tab:purple'),
                      result.switch_points, result.status)
    ax.legend(loc='lower left', fontsize=7)
    ax.set_title(title, fontsize=9)
    fig.tight_layout()
    fig.savefig(out)
    plt.close(fig)
