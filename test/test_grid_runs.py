# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""sim/grid_runs: the map known with obstacles not on it, and the stall rule of the field."""

import numpy as np
import pytest

from apf_planner.config.planner_config import PlannerConfig
from apf_planner.config.table import default_values
from apf_planner.sim import grid_runs
from apf_planner.sim.grid_runs import run_on_grid
from apf_planner.world.occupancy import FREE, OCCUPIED, OccupancyGrid

RES = 0.05


def config(kinematics='holonomic') -> PlannerConfig:
    """Return the maps benchmark's robot: radius 0.22 m, 0.5 m/s."""
    values = default_values()
    values.update({'robot_radius': 0.22, 'max_speed': 0.5, 'robot.kinematics': kinematics})
    return PlannerConfig.from_parameters(values)


def room(width: float, height: float, blocks=()) -> OccupancyGrid:
    """Return a walled room (0.2 m walls) with boxes (xmin, ymin, xmax, ymax) occupied."""
    data = np.full((int(round(height / RES)), int(round(width / RES))), FREE, dtype=np.int8)
    data[:4], data[-4:], data[:, :4], data[:, -4:] = OCCUPIED, OCCUPIED, OCCUPIED, OCCUPIED
    for x0, y0, x1, y1 in blocks:
        data[int(round(y0 / RES)):int(round(y1 / RES)),
             int(round(x0 / RES)):int(round(x1 / RES))] = OCCUPIED
    return OccupancyGrid(data, RES, (0.0, 0.0))


def test_a_known_map_without_an_obstacle_is_mended_by_the_scans_of_the_truth():
    # The map lacks a box on the straight way; the planner starts on the map, sees the box
    # with the lidar (ray-cast on the truth), goes round it, and never touches it.
    known = room(6.0, 4.0)
    truth = room(6.0, 4.0, [(2.8, 1.2, 3.3, 2.8)])
    run = run_on_grid(config(), truth, (1.0, 2.0), (5.0, 2.0), known_map=known)
    assert run.reached
    assert run.world_builds > 1          # the scans changed the belief the map gave
    assert run.min_clearance >= 0.0       # measured on the truth, box included
    plain = run_on_grid(config(), known, (1.0, 2.0), (5.0, 2.0))
    assert plain.world_builds == 1        # the map alone: nothing to see, one world


def test_lidar_only_has_no_known_map():
    grid = room(4.0, 4.0)
    with pytest.raises(ValueError):
        run_on_grid(config(), grid, (1.0, 1.0), (3.0, 3.0), lidar=True, known_map=grid)


@pytest.mark.parametrize('kinematics', ['holonomic', 'differential'])
def test_a_stall_rebuilds_the_field_at_the_next_scan_even_if_the_belief_stays(
        monkeypatch, kinematics):
    # A wall not on the map, first seen beyond the start's lidar range, stands across the
    # straight way with a passage above it.  The blocked rule is made to miss it (as it
    # missed a pillar beside the field's cell path): the kept field leads into the wall,
    # the plan stalls there, and only the stall rule rebuilds the field that goes round.
    monkeypatch.setattr(grid_runs, 'path_blocked', lambda *args: False)
    known = room(9.4, 4.0)
    truth = room(9.4, 4.0, [(5.0, 0.2, 5.3, 2.7)])
    run = run_on_grid(config(kinematics), truth, (0.7, 1.0), (8.5, 1.0), known_map=known)
    assert run.reached, run.events[-1:]
    assert run.field_builds >= 2
    assert run.min_clearance >= 0.0


def test_the_clearance_of_a_run_counts_the_disks_not_on_the_map():
    truth = room(4.0, 4.0)
    points = np.array([[2.0, 2.0], [2.0, 1.9]])
    walls = grid_runs.run_clearance(truth, 0.22, points)
    assert walls == pytest.approx(1.9 - 0.2 - 0.22, abs=1e-9)    # the nearest wall
    disk = (np.array([[2.0, 2.6]]), np.array([0.1]))
    assert grid_runs.run_clearance(truth, 0.22, points, disk) == pytest.approx(
        0.6 - 0.1 - 0.22)                                      # the unmapped disk
