# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""The offline planner ``plan_path``: output, exit status and pictures."""

import json

import pytest

from apf_planner.offline.plan_path import main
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


def write_params_file(tmp_path, body, name='case.yaml'):
    path = tmp_path / name
    path.write_text('apf_planner:\n  ros__parameters:\n'
                    + ''.join(f'    {line}\n' for line in body.splitlines()))
    return path


def test_rclpys_own_parameters_and_qos_overrides_are_accepted(capsys, tmp_path):
    case = write_params_file(tmp_path, 'use_sim_time: true\nqos_overrides:\n  /obstacles:\n'
                                       '    subscription:\n      durability: volatile\n'
                                       'qos_overrides./obstacles.subscription.depth: 5')
    status, out = run(capsys, '--params-file', LOCAL_MINIMUM, '--params-file', case)
    assert status == 0, out


@pytest.mark.parametrize('body, message', [
    ('max_obstacles: -5', 'max_obstacles: -5 is out of range'),
    ('visualization_rate: 0.0', 'visualization_rate: 0.0 is out of range'),
    ('use_sim_time: 1', 'use_sim_time: expected a bool'),
    ('qos_overrides./obstacles.subscription.durabilty: volatile',
     'qos_overrides./obstacles.subscription.durabilty: unknown QoS policy'),
])
def test_node_only_values_are_checked_as_the_node_checks_them(capsys, tmp_path, body, message):
    case = write_params_file(tmp_path, body)
    status, out = run(capsys, '--params-file', LOCAL_MINIMUM, '--params-file', case)
    assert status == 2 and message in out


@pytest.mark.parametrize('content', [
    b'apf_planner:\n  ros__parameters:\n    frame_id: caf\xe9\n',
    bytes(range(256)),
    b'apf_planner:\n  ros__parameters: 5\n',
    b'apf_planner:\n  ros__parameters:\n    max_speed: [1.0\n',
    b'apf_planner: {ros__parameters: {max_speed: 1.0}\n',
], ids=['latin-1', 'binary', 'ros__parameters-5', 'unclosed-list', 'unclosed-mapping'])
def test_an_unreadable_params_file_is_one_line_and_status_2(capsys, tmp_path, content):
    bad = tmp_path / 'bad.yaml'
    bad.write_bytes(content)
    status, out = run(capsys, '--params-file', bad)
    assert status == 2 and out.startswith(f'invalid: {bad}: ') and out.count('\n') == 1, out


@pytest.mark.parametrize('which', ['missing', 'directory'])
def test_a_missing_params_file_or_a_directory_is_one_line_and_status_2(capsys, tmp_path,
                                                                       which):
    path = tmp_path / 'missing.yaml' if which == 'missing' else tmp_path
    status, out = run(capsys, '--params-file', path, '--json')
    result = json.loads(out)
    assert (status, result['status']) == (2, 'invalid')
    assert result['message'].startswith(f'{path}: cannot read')


@pytest.mark.parametrize('plot', ['no/such/directory/path.png', 'path.foo', 'path'],
                         ids=['missing-directory', 'unknown-extension', 'no-extension'])
def test_a_plot_matplotlib_cannot_write_is_refused_before_planning(capsys, tmp_path, plot):
    pytest.importorskip('matplotlib')
    status, out = run(capsys, '--params-file', GOAL_NEAR_OBSTACLE, '--method', 'traditional',
                      '--plot', tmp_path / plot)
    assert status == 2 and out.startswith(f'invalid: --plot {tmp_path / plot}: ') and \
        out.count('\n') == 1, out
    assert not list(tmp_path.iterdir())


def test_plot_writes_the_format_of_its_extension(capsys, tmp_path):
    pytest.importorskip('matplotlib')
    out = tmp_path / 'path.SVG'
    status, _ = run(capsys, '--params-file', LOCAL_MINIMUM, '--plot', out)
    assert status == 0 and b'<svg' in out.read_bytes()[:1000]


def test_help_documents_every_exit_status(capsys):
    with pytest.raises(SystemExit):
        main(['--help'])
    text = capsys.readouterr().out
    for line in ('0  reached', '1  stuck', '2  invalid'):
        assert line in text
    assert 'output path' in text or '--plot' in text.split('exit status')[1]
