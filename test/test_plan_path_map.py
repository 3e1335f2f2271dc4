# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""plan_path --map, and a generated building crossed through the rollout: map known, lidar only."""

import json

import numpy as np
import pytest

from apf_planner.config.planner_config import PlannerConfig
from apf_planner.config.table import default_values
from apf_planner.offline.plan_path import main
from apf_planner.sim.grid_clearance import true_clearance
from apf_planner.sim.grid_paths import DiscGraph
from apf_planner.sim.grid_runs import run_on_grid
from apf_planner.sim.map_worlds import rooms_and_doorways
from apf_planner.world.map_file import save_map

RADIUS = 0.22
BUILDING = rooms_and_doorways(5)


def centre(box):
    x0, y0, x1, y1 = box
    return [round((x0 + x1) / 2.0, 3), round((y0 + y1) / 2.0, 3)]


START, GOAL = centre(BUILDING.start_region), centre(BUILDING.goal_region)


def run(capsys, *argv):
    status = main([str(a) for a in argv])
    return status, capsys.readouterr().out


@pytest.fixture(scope='module')
def map_yaml(tmp_path_factory):
    return save_map(BUILDING.grid, tmp_path_factory.mktemp('map') / 'rooms.yaml')


@pytest.mark.parametrize('kinematics', ['holonomic', 'differential'])
def test_plan_path_crosses_a_map_of_rooms_and_doorways_without_touching(
        capsys, map_yaml, kinematics):
    status, out = run(capsys, '--map', map_yaml, '--json', '-p', f'robot_radius:={RADIUS}',
                      '-p', 'max_speed:=0.5', '-p', f'robot.kinematics:={kinematics}',
                      '-p', f'start:={START}', '-p', f'goal:={GOAL}')
    result = json.loads(out)
    assert (status, result['status']) == (0, 'reached'), result['message']
    path = np.array(result['path'])
    assert np.hypot(*(path[-1] - GOAL)) <= 0.05
    assert true_clearance(BUILDING.grid, RADIUS, path).min() >= 0.0
    shortest = DiscGraph(BUILDING.grid, RADIUS).length(START, GOAL)   # through the doorways
    assert shortest - 1e-6 <= result['path_length'] <= 1.3 * shortest


def test_a_map_with_the_sphere_world_function_or_a_start_off_the_map_is_refused(
        capsys, map_yaml):
    status, out = run(capsys, '--map', map_yaml, '-p', 'navigation.function:=sphere_world',
                      '-p', f'start:={START}', '-p', f'goal:={GOAL}')
    assert status == 2 and 'navigation.function: sphere_world cannot plan on a map' in out
    status, out = run(capsys, '--map', map_yaml, '-p', 'start:=[-3.0, 1.0]', '-p',
                      f'goal:={GOAL}')
    assert status == 2 and 'start (-3, 1) is outside the map' in out


def test_a_map_file_that_cannot_be_read_is_one_line_and_status_2(capsys, tmp_path):
    status, out = run(capsys, '--map', tmp_path / 'none.yaml', '-p', f'goal:={GOAL}')
    assert status == 2 and out.startswith('invalid: ') and 'none.yaml' in out
    assert len(out.strip().splitlines()) == 1


def test_without_a_params_file_or_a_map_plan_path_asks_for_one(capsys):
    with pytest.raises(SystemExit) as exit_:
        main([])
    assert exit_.value.code == 2
    assert '--params-file (or --map)' in capsys.readouterr().err


@pytest.mark.slow
@pytest.mark.parametrize('kinematics', ['holonomic', 'differential'])
def test_lidar_only_the_rollout_crosses_the_rooms_without_touching(kinematics):
    config = PlannerConfig.from_parameters({**default_values(), 'robot_radius': RADIUS,
                                            'max_speed': 0.5,
                                            'robot.kinematics': kinematics})
    run_ = run_on_grid(config, BUILDING.grid, START, GOAL, lidar=True)
    assert run_.reached, run_.events[-3:]
    assert run_.min_clearance >= 0.0
    assert run_.world_builds > 10          # the belief grew as the lidar saw the rooms
