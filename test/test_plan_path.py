# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""The offline planner ``plan_path``: output, exit status and pictures."""

import json

import pytest

from apf_planner.plan_path import main
from scenarios import GOAL_NEAR_OBSTACLE, LOCAL_MINIMUM


def run(capsys, *argv):
    status = main([str(a) for a in argv])
    return status, capsys.readouterr().out


def test_json_has_every_field_and_exit_status_0_when_reached(capsys):
    status, out = run(capsys, '--params-file', LOCAL_MINIMUM, '--json')
    result = json.loads(out)
    assert status == 0
    assert {'status', 'steps', 'path_length', 'final', 'switches', 'k', 'path'} <= set(result)
    assert result['status'] == 'reached' and result['switches'] >= 1
    assert result['path'][0] == [2.0, 8.0]


def test_stuck_exits_with_status_1(capsys):
    status, out = run(capsys, '--params-file', GOAL_NEAR_OBSTACLE, '--method', 'traditional',
                      '--json')
    assert (status, json.loads(out)['status']) == (1, 'stuck')


def test_an_invalid_world_exits_with_status_2_and_names_the_obstacle(capsys):
    status, out = run(capsys, '--params-file', LOCAL_MINIMUM, '-p', 'obstacles.x:=[4.28, 4.9, '
                      '2.66, 7.38]', '--json')
    result = json.loads(out)
    assert (status, result['status']) == (2, 'invalid')
    assert 'obstacle 0' in result['message'] and 'overlaps obstacle 1' in result['message']


def test_a_wrong_type_in_the_params_file_exits_with_status_2(capsys, tmp_path):
    bad = tmp_path / 'bad.yaml'
    bad.write_text('apf_planner:\n  ros__parameters:\n    influence_distance: 2\n')
    status, out = run(capsys, '--params-file', bad)
    assert status == 2 and 'influence_distance: expected a double' in out


def test_a_goal_inside_an_obstacle_is_invalid(capsys):
    status, out = run(capsys, '--params-file', LOCAL_MINIMUM, '-p', 'goal:=[7.38, 3.76]')
    assert status == 2 and 'goal (7.38, 3.76) is inside obstacle 3' in out


def test_the_summary_names_the_switch(capsys):
    status, out = run(capsys, '--params-file', LOCAL_MINIMUM)
    assert 'hybrid: reached' in out and 'navigation function' in out


def test_help_lists_the_exit_statuses(capsys):
    with pytest.raises(SystemExit):
        main(['--help'])
    assert 'exit status' in capsys.readouterr().out


def test_plot_writes_a_png(capsys, tmp_path):
    pytest.importorskip('matplotlib')
    out = tmp_path / 'path.png'
    run(capsys, '--params-file', LOCAL_MINIMUM, '--plot', out)
    assert out.read_bytes()[:8] == b'\x89PNG\r\n\x1a\n'
