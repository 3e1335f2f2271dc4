# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
Every params file in config/ works with both plan_path and planner_node.

plan_path plans on each file (with the goal its usage comment shows, ``-p "goal:=[x, y]"``,
where the file has none) and the plan is not ``invalid``: a file for a robot on odometry
still needs a start inside its workspace for plan_path, which simulates the robot.  The node,
started with each file alone, becomes active and publishes its state.
"""

import json
import re

import pytest

from apf_planner.config.enums import State
from apf_planner.config.params_file import load_params_file
from apf_planner.offline.plan_path import EXIT_INVALID, main as plan_path
from scenarios import CONFIG_DIR

SHIPPED = sorted(CONFIG_DIR.glob('*.yaml'))
#: The goal a file's usage comment passes on the command line.
GOAL_IN_COMMENT = re.compile(r'-p "(goal:=\[[^\]]*\])"')
#: A cap on the node's start-up (s), never a fixed sleep: the machine may be loaded.
STARTUP_DEADLINE = 40.0
#: The node's log line once it is active (planner_node.on_activate).
ACTIVE = r'\]: active: '


def goal_arguments(path) -> list:
    """Return [] for a file with a goal, else the ``-p goal:=...`` of its usage comment."""
    if load_params_file(str(path)).get('goal'):
        return []
    match = GOAL_IN_COMMENT.search(path.read_text())
    assert match, f'{path.name} has no goal and its comment shows none (-p "goal:=[x, y]")'
    return ['-p', match.group(1)]


def test_config_holds_params_files():
    assert len(SHIPPED) >= 2


@pytest.mark.parametrize('path', SHIPPED, ids=lambda path: path.name)
def test_plan_path_plans_with_every_shipped_file(path, capsys):
    status = plan_path(['--params-file', str(path), *goal_arguments(path), '--json'])
    result = json.loads(capsys.readouterr().out)
    assert result['status'] != State.INVALID.value, result.get('message')
    assert status != EXIT_INVALID


@pytest.mark.usefixtures('ros_context')
@pytest.mark.parametrize('path', SHIPPED, ids=lambda path: path.name)
def test_the_node_starts_with_every_shipped_file(path, start_node):
    node, probe = start_node('--params-file', path)
    node.wait_for_output(ACTIVE, STARTUP_DEADLINE)
    assert probe.lifecycle_state() == 'active'
    probe.spin_until(lambda: probe.states, what=f'a state from the node with {path.name}')
    assert probe.states[-1] in {state.value for state in State}
