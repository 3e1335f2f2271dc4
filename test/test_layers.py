# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
The layers of apf_planner: every import (ast, lazy ones too) goes down, never up or across.

Only ``ros`` imports rclpy or a ROS message/interface package; a layer imports only the
layers of LAYERS[layer].  The checker is tested on planted violations first, so that a
checker that sees nothing cannot pass.
"""

import ast
from pathlib import Path
import re

import pytest

PACKAGE = Path(__file__).resolve().parent.parent / 'apf_planner'

CORE = {'world', 'config', 'fields', 'perception', 'planner', 'robot'}
#: What each layer may import (besides itself).
LAYERS = {
    'world': set(),
    'config': {'world'},
    'fields': {'config', 'world'},
    'perception': {'config', 'world'},
    'planner': {'fields', 'config', 'world'},
    'robot': {'planner', 'fields', 'config', 'world'},
    'navigation': CORE,
    'offline': CORE,
    'sim': CORE,
    'ros': CORE | {'navigation'},
}
#: Top-level modules that only the ros layer may import.
ROS_MODULES = re.compile(r'^(rclpy|rcl_interfaces|builtin_interfaces|rosidl_\w+|rpyutils'
                         r'|launch|launch_ros|ament_index_python|\w+_msgs|\w+_srvs)$')


def imported_modules(source: str, module: str):
    """Yield (line, absolute dotted name) of every import in ``source`` of ``module``."""
    package = module.split('.')[:-1]
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import):
            for alias in node.names:
                yield node.lineno, alias.name
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package[:len(package) - node.level + 1]
                name = '.'.join(base + ([node.module] if node.module else []))
                if node.module is None:  # from . import a, b: each is a module
                    for alias in node.names:
                        yield node.lineno, f'{name}.{alias.name}'
                    continue
                yield node.lineno, name
            else:
                yield node.lineno, node.module


def violations(source: str, module: str):
    """Return the layer rules that ``module`` (dotted, 'apf_planner.x.y') breaks."""
    parts = module.split('.')
    layer = parts[1] if len(parts) > 2 else None
    found = []
    for line, name in imported_modules(source, module):
        top = name.split('.')
        if ROS_MODULES.match(top[0]) and layer != 'ros':
            found.append(f'{module}:{line} imports {name} outside apf_planner.ros')
        if top[0] == 'apf_planner' and len(top) > 1 and layer is not None:
            target = top[1]
            if target != layer and target not in LAYERS[layer]:
                found.append(f'{module}:{line} ({layer}) imports {name} ({target})')
    return found


def modules():
    """Yield (dotted module name, source) of every module of the package."""
    for path in sorted(PACKAGE.rglob('*.py')):
        rel = path.relative_to(PACKAGE.parent).with_suffix('')
        parts = list(rel.parts)
        if parts[-1] == '__init__':
            parts = parts[:-1] + ['__init__']
        yield '.'.join(parts), path.read_text()


@pytest.mark.parametrize('source, module, expected', [
    ('import rclpy\n', 'apf_planner.planner.hybrid', 1),
    ('from geometry_msgs.msg import Pose\n', 'apf_planner.world.world', 1),
    ('def f():\n    from rclpy.node import Node\n', 'apf_planner.robot.drive', 1),
    ('from ..ros.conversions import x\n', 'apf_planner.navigation.navigator', 1),
    ('from ..offline.planning import start_pose\n', 'apf_planner.navigation.navigator', 1),
    ('from ..fields import kernels\n', 'apf_planner.config.checks', 1),
    ('from apf_planner.planner.hybrid import X\n', 'apf_planner.world.builder', 1),
    ('from .. import navigation\n', 'apf_planner.robot.rollout', 1),
    ('import rclpy\nfrom ..navigation.navigator import N\n', 'apf_planner.ros.node', 0),
    ('from .disks import overlapping\nimport numpy\n', 'apf_planner.world.world', 0),
    ('from ..world.world import World\n', 'apf_planner.fields.kernels', 0),
])
def test_the_checker_sees_planted_violations(source, module, expected):
    assert len(violations(source, module)) == expected


def test_every_layer_is_a_package_with_a_docstring_saying_its_job():
    for layer in LAYERS:
        init = PACKAGE / layer / '__init__.py'
        assert init.is_file(), layer
        assert ast.get_docstring(ast.parse(init.read_text())), layer


def test_no_module_lies_outside_a_layer():
    flat = [p.name for p in PACKAGE.glob('*.py') if p.name != '__init__.py']
    assert flat == []
    assert {p.name for p in PACKAGE.iterdir() if p.is_dir() and p.name != '__pycache__'} \
        == set(LAYERS)


def test_every_import_goes_down_the_layers():
    found = [v for module, source in modules() for v in violations(source, module)]
    assert found == []
