# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
plan_path and planner_node accept and refuse the same params files.

Each case is a params file layered on config/paper_local_minimum.yaml.  plan_path refuses a
file with exit status 2 (any other status means it planned).  The node, started with
``--params-file BASE --params-file CASE -p autostart:=false``, refuses a file by exiting
with status 1 after a FATAL line that names the key; it accepts it when it reaches its
executor loop, still running.  The node prints nothing of its own at start-up when it waits
for a lifecycle manager, so the signal is rcl's debug line for the first wait set (rcl's
logger only at debug level).  Every node case starts at once, then each is checked: the
whole module takes a few seconds, not a few seconds per case.
"""

import re

import pytest

from apf_planner.offline.plan_path import EXIT_INVALID, main as plan_path
from ros_harness import NodeProcess
from scenarios import LOCAL_MINIMUM

ACCEPTED, REFUSED = 'accepted', 'refused'
#: rcl's debug line when an executor first waits: the node passed every start-up check.
SPINNING = r'\[rcl\]: Initializing wait set'
FATAL = r'\[FATAL\][^\n]*'
#: A cap on each wait (s), never a fixed sleep: all the nodes start at once on few cores.
DEADLINE = 40.0

CASES = [
    pytest.param('max_speed: 0.5', ACCEPTED, None, id='core-value'),
    pytest.param('max_obstacles: 10\nvisualization_rate: 5.0\n'
                 'obstacle_sources: [markers, scan]', ACCEPTED, None, id='node-only-values'),
    pytest.param('use_sim_time: true', ACCEPTED, None, id='use_sim_time'),
    pytest.param('start_type_description_service: false', ACCEPTED, None,
                 id='start_type_description_service'),
    pytest.param('qos_overrides./obstacles.subscription.durability: volatile', ACCEPTED, None,
                 id='qos-override-dotted'),
    pytest.param('qos_overrides:\n  /obstacles:\n    subscription:\n      depth: 5\n'
                 '      reliability: best_effort\n      history: keep_last', ACCEPTED, None,
                 id='qos-override-nested'),
    pytest.param('navigation.k_max: 1e5', ACCEPTED, None, id='rcl-double-without-a-dot'),
    pytest.param('enable_stamped_cmd_vel: y', ACCEPTED, None, id='rcl-bool-y'),
    pytest.param('max_obstacles: -5', REFUSED, 'max_obstacles', id='node-only-out-of-range'),
    pytest.param('visualization_rate: 0.0', REFUSED, 'visualization_rate',
                 id='node-only-open-bound'),
    pytest.param('influence_distance: 2', REFUSED, 'influence_distance', id='wrong-type'),
    pytest.param('influence_distance: -1.0', REFUSED, 'influence_distance', id='out-of-range'),
    pytest.param('influence: 2.0', REFUSED, 'influence', id='unknown-key'),
    pytest.param('max_steps: 1_000', REFUSED, 'max_steps', id='rcl-no-underscore-integers'),
    pytest.param('method: ~', REFUSED, 'method', id='rcl-tilde-is-a-string'),
    pytest.param('use_sim_time: 1', REFUSED, 'use_sim_time', id='use_sim_time-wrong-type'),
    pytest.param('qos_overrides./obstacles.subscription.durabilty: volatile', REFUSED,
                 'qos_overrides./obstacles.subscription.durabilty', id='qos-unknown-policy'),
    pytest.param('qos_overrides./obstacles.subscription.reliability: sometimes', REFUSED,
                 'qos_overrides./obstacles.subscription.reliability', id='qos-unknown-value'),
]


def write_case(directory, name: str, body: str):
    path = directory / f'{name}.yaml'
    lines = ['apf_planner:', '  ros__parameters:']
    lines += [f'    {line}' for line in body.splitlines()]
    path.write_text('\n'.join(lines) + '\n')
    return path


@pytest.fixture(scope='module')
def case_files(tmp_path_factory):
    directory = tmp_path_factory.mktemp('params_files')
    return {param.id: write_case(directory, param.id, param.values[0]) for param in CASES}


@pytest.fixture(scope='module')
def nodes(case_files):
    """Start one node per case, all at once; stop them all at the end."""
    started = {
        name: NodeProcess(['--params-file', LOCAL_MINIMUM, '--params-file', path,
                           '-p', 'autostart:=false', '--log-level', 'rcl:=debug'])
        for name, path in case_files.items()}
    yield started
    for node in started.values():
        if node.process.poll() is None:
            node.interrupt()
    for node in started.values():
        node.stop()


def node_verdict(node: NodeProcess) -> tuple:
    """Return (ACCEPTED or REFUSED, the FATAL line or '')."""
    match = node.wait_for_output(f'{SPINNING}|{FATAL}', DEADLINE)
    if match.group(0).startswith('[FATAL]'):
        assert node.wait_exit(DEADLINE) == 1, node.output()
        return REFUSED, match.group(0)
    assert node.process.poll() is None, node.output()
    return ACCEPTED, ''


@pytest.mark.parametrize('body, verdict, key', CASES)
def test_plan_path_and_the_node_agree(body, verdict, key, request, case_files, nodes, capsys):
    name = request.node.callspec.id
    status = plan_path(['--params-file', str(LOCAL_MINIMUM), '--params-file',
                        str(case_files[name])])
    out = capsys.readouterr().out
    offline = REFUSED if status == EXIT_INVALID else ACCEPTED
    online, fatal = node_verdict(nodes[name])
    assert (offline, online) == (verdict, verdict), f'plan_path: {out}node: {fatal}'
    if verdict == REFUSED:
        assert re.search(rf'{re.escape(key)}: ', out), out
        assert re.search(rf'{re.escape(key)}\b', fatal), fatal
    if key and out.count(': unknown parameter'):
        assert f'{key}: unknown parameter' in fatal, fatal
