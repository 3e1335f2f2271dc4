# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""The launch file: compiled here (launch and launch_ros are not available as wheels)."""

import ast
from pathlib import Path

LAUNCH = Path(__file__).resolve().parent.parent / 'launch' / 'planner.launch.py'


def test_launch_file_compiles_and_defines_generate_launch_description():
    tree = ast.parse(LAUNCH.read_text(), str(LAUNCH))
    compile(tree, str(LAUNCH), 'exec')
    functions = {node.name for node in tree.body if isinstance(node, ast.FunctionDef)}
    assert 'generate_launch_description' in functions


def test_launch_file_runs_the_installed_executable_under_the_node_name():
    text = LAUNCH.read_text()
    assert "executable='planner_node'" in text and "name='apf_planner'" in text
