# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
Regenerate the pictures in docs/: the paper's comparisons, the fields, the two drives.

    python -m benchmarks.figures [--out docs]
"""

from __future__ import annotations

import argparse
from pathlib import Path
import sys

import numpy as np

from apf_planner.fields import navigation_function
from apf_planner.fields import potential_field
from apf_planner.config.planner_config import PlannerConfig
from apf_planner.config.params_file import load_params_file
from apf_planner.offline.planning import plan
from apf_planner.offline.plotting import _pyplot, draw_path, draw_world, METHOD_COLOURS

ROOT = Path(__file__).resolve().parent.parent
WORLDS = {'paper_goal_far': 'Fig. 3: goal far from obstacles',
          'paper_goal_near_obstacle': 'Fig. 4: goal near an obstacle (GNRON)',
          'paper_local_minimum': 'Fig. 5: a local minimum'}


def comparison(name: str, out: Path) -> None:
    """Draw traditional, improved and hybrid on one paper world."""
    plt = _pyplot()
    values = load_params_file(str(ROOT / 'config' / f'{name}.yaml'))
    config = PlannerConfig.from_parameters(values)
    world = config.world()
    fig, axes = plt.subplots(1, 3, figsize=(12, 4.3), dpi=90, sharey=True)
    for ax, method in zip(axes, ('traditional', 'improved', 'hybrid')):
        result = plan(config.replace(method=method))
        draw_world(ax, world, config.influence_distance, config.start, config.goal)
        draw_path(ax, result.path, method, METHOD_COLOURS[method], result.switch_points,
                  result.status)
        ax.set_title(f'{method}: {result.status}, {result.steps} steps', fontsize=9)
        ax.set_xlim(-1.0, 10.0)
        ax.set_ylim(-1.0, 10.0)
        ax.legend(loc='lower left', fontsize=7)
    fig.suptitle(WORLDS[name], fontsize=10)
    fig.tight_layout()
    fig.savefig(out / f'{name}.png')
    plt.close(fig)


def field_picture(out: Path) -> None:
    """Contours of the improved APF and of the navigation function on the trap world."""
    plt = _pyplot()
    values = load_params_file(str(ROOT / 'config' / 'paper_local_minimum.yaml'))
    config = PlannerConfig.from_parameters(values)
    world, goal = config.world(), np.array(config.goal)
    side = np.linspace(-1.0, 10.0, 300)
    grid = np.stack(np.meshgrid(side, side), axis=-1)
    free = np.ones(grid.shape[:2], dtype=bool)
    free &= np.all(world.surface_distances(grid) > 0.0, axis=-1)
    free &= world.boundary_distance(grid) > 0.0
    apf = np.where(free, potential_field.improved_potential(grid, goal, world, config.gains),
                   np.nan)
    k = config.starting_k(world.num_obstacles)
    fig, axes = plt.subplots(1, 2, figsize=(10, 4.6), dpi=90)
    contour = axes[0].contourf(side, side, np.log10(apf + 1e-3), levels=30, cmap='viridis')
    fig.colorbar(contour, ax=axes[0], shrink=0.8)
    axes[0].set_title('improved APF: log10 U', fontsize=9)
    coarse = np.linspace(-0.8, 9.8, 28)
    points = np.stack(np.meshgrid(coarse, coarse), axis=-1).reshape(-1, 2)
    points = points[[world.clearance(p) > 0.05 for p in points]]
    arrows = navigation_function.descent_direction(points, goal, world, k)
    arrows /= np.maximum(np.hypot(arrows[:, 0], arrows[:, 1]), 1e-300)[:, None]
    axes[1].quiver(points[:, 0], points[:, 1], arrows[:, 0], arrows[:, 1], color='0.3',
                   scale=40, width=0.003)
    axes[1].set_title(f'navigation function descent direction (k = {k:g}) and the hybrid path',
                      fontsize=9)
    for ax in axes:
        draw_world(ax, world, None, config.start, config.goal)
        ax.set_xlim(-1.0, 10.0)
        ax.set_ylim(-1.0, 10.0)
    result = plan(config)
    draw_path(axes[1], result.path, 'hybrid', 'tab:green', result.switch_points, result.status)
    fig.tight_layout()
    fig.savefig(out / 'fields.png')
    plt.close(fig)


def differential_picture(out: Path) -> None:
    """Draw the hybrid on the trap world: the holonomic point robot and the differential drive."""
    plt = _pyplot()
    values = load_params_file(str(ROOT / 'config' / 'paper_local_minimum.yaml'))
    config = PlannerConfig.from_parameters(values)
    world = config.world()
    fig, ax = plt.subplots(figsize=(5.5, 5.5), dpi=100)
    draw_world(ax, world, config.influence_distance, config.start, config.goal)
    for kinematics, colour in (('holonomic', 'tab:green'), ('differential', 'tab:purple')):
        result = plan(config.replace(**{'robot.kinematics': kinematics}))
        draw_path(ax, result.path, f'{kinematics}: {result.steps} steps, '
                  f'{result.path_length:.2f} m', colour, result.switch_points, result.status)
    ax.set_xlim(-1.0, 10.0)
    ax.set_ylim(-1.0, 10.0)
    ax.legend(loc='lower left', fontsize=7)
    ax.set_title('hybrid on the local-minimum world: holonomic and differential drive '
                 f'(start yaw {config.start_yaw:g} rad)', fontsize=8)
    fig.tight_layout()
    fig.savefig(out / 'differential.png')
    plt.close(fig)


def lidar_picture(out: Path) -> None:
    """Draw a lidar run: the scan points, the scan's circles, the planner's world, the path."""
    import math

    from apf_planner.navigation.navigator import Navigator
    from apf_planner.config.planner_config import check_parameters
    from apf_planner.sim.scan_simulation import simulate_scan
    from matplotlib.patches import Circle, Rectangle
    plt = _pyplot()
    values = load_params_file(str(ROOT / 'config' / 'lidar.yaml'))
    config, node_values = check_parameters({**values, 'control_rate': 50.0,
                                            'max_speed': 1.5})
    circles = [(0.5, 0.8, 0.4), (-2.0, 2.0, 0.5), (2.0, -0.5, 0.35)]
    boxes = [(1.5, -3.0, 2.5, -2.0), (-1.0, -1.5, -0.4, -0.9)]
    navigator = Navigator(config, {**config.to_parameters(), **node_values}, config.world())
    navigator.set_goal([3.5, 3.0])
    beams, path, shots, now = 360, [], [], 0.0
    for tick in range(4000):
        if tick % 5 == 0:
            pose = navigator.pose
            ranges = simulate_scan((pose.x, pose.y, pose.yaw), circles, boxes, 5.0, beams,
                                   0.1, 12.0)
            navigator.take_scan(ranges, -math.pi, 2.0 * math.pi / beams, 0.1, 12.0, now, now)
            if tick % 100 == 0:
                shots.append((pose.position, navigator.scan, navigator.world))
        output = navigator.tick(now)
        path.append(navigator.pose.position)
        if output.state.final:
            break
        now += config.period
    fig, axes = plt.subplots(1, 2, figsize=(11, 5.3), dpi=90)
    for ax, (position, scan, world) in zip(axes, (shots[1], shots[len(shots) // 2])):
        for x, y, r in circles:
            ax.add_patch(Circle((x, y), r, color='0.8'))
        for x0, y0, x1, y1 in boxes:
            ax.add_patch(Rectangle((x0, y0), x1 - x0, y1 - y0, color='0.8'))
        ax.add_patch(Rectangle((-5.0, -5.0), 10.0, 10.0, fill=False, color='0.5', lw=2))
        for (x, y), r in zip(world.obstacle_centers, world.obstacle_radii):
            ax.add_patch(Circle((x, y), r, fill=False, color='tab:blue', lw=1.0))
        for (x, y), r in zip(scan.centers, scan.radii):
            ax.add_patch(Circle((x, y), r, fill=False, color='tab:purple', ls=':', lw=1.0))
        ax.plot(scan.points[:, 0], scan.points[:, 1], '.', color='tab:red', ms=2,
                label='scan points')
        trail = np.array(path)
        ax.plot(trail[:, 0], trail[:, 1], '-', color='tab:green', lw=1.5,
                label=f'path ({output.state.value})')
        ax.plot(*position, 'ko', ms=5, label='robot at this scan')
        ax.plot(3.5, 3.0, marker='*', color='gold', mec='k', ms=14, ls='')
        ax.plot([], [], color='tab:purple', ls=':', label="the scan's circles")
        ax.plot([], [], color='tab:blue', label="the planner's sphere world")
        ax.set_aspect('equal')
        ax.set_xlim(-6.2, 6.2)
        ax.set_ylim(-6.2, 6.2)
        ax.legend(loc='lower right', fontsize=7)
    fig.suptitle('obstacle_sources [scan]: grey = the real world (room walls, pillars, boxes)',
                 fontsize=10)
    fig.tight_layout()
    fig.savefig(out / 'lidar.png')
    plt.close(fig)


def main(argv=None) -> int:
    """Write the figures."""
    parser = argparse.ArgumentParser(description=__doc__.strip().splitlines()[0])
    parser.add_argument('--out', default=str(ROOT / 'docs'))
    args = parser.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    for name in WORLDS:
        comparison(name, out)
    field_picture(out)
    differential_picture(out)
    lidar_picture(out)
    print(f'figures written to {out}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
