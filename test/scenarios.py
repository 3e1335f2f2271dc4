# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""Paths to the package's params files, and what is built from them: configs, a Navigator."""

from pathlib import Path

from apf_planner.config.planner_config import PlannerConfig
from apf_planner.config.params_file import load_params_file
from apf_planner.sim import u_traps

CONFIG_DIR = Path(__file__).resolve().parent.parent / 'config'
GOAL_FAR = CONFIG_DIR / 'paper_goal_far.yaml'
GOAL_NEAR_OBSTACLE = CONFIG_DIR / 'paper_goal_near_obstacle.yaml'
LOCAL_MINIMUM = CONFIG_DIR / 'paper_local_minimum.yaml'
DEFAULTS = CONFIG_DIR / 'planner.yaml'
#: The paper's one-period end-point safety check (as the paper_*.yaml files): for tests of the
#: planner's own rules in random worlds, which a real base's longer check (robot/rollout.py
#: rule 5, the defaults) would re-anchor where it slows the robot near an obstacle.
PAPER_CHECK = {'safety__command_hold_periods': 1.0, 'safety__margin': 0.0}


def config_from(path, **changes) -> PlannerConfig:
    """Return the checked config of a params file with some parameters changed."""
    values = load_params_file(str(path))
    values.update({name.replace('__', '.'): value for name, value in changes.items()})
    return PlannerConfig.from_parameters(values)


def u_trap_run(case: u_traps.Case, start, goal, kinematics: str = 'holonomic',
               seconds: float = u_traps.SECONDS, function: str = 'auto') -> dict:
    """
    Drive a u_traps case from ``start``: a Navigator of the node's lidar settings (DEFAULTS).

    ``function``: navigation.function (auto: the lidar belief's grid, world_model.py).
    """
    from apf_planner.navigation.navigator import Navigator
    from apf_planner.ros.node_parameters import check_node_parameters  # imports rclpy
    values = u_traps.node_values(load_params_file(str(DEFAULTS)), start, kinematics,
                                 case.radius)
    values['navigation.function'] = function
    return u_traps.drive(Navigator(*check_node_parameters(values)), case, goal, seconds)


def u_trap_navigator(name: str, index: int, kinematics: str, held: bool = False) -> tuple:
    """
    Return (Navigator, case, goal) of the named u_traps case from its start ``index``.

    The node's lidar settings (DEFAULTS); ``held``: the real base's latency in the check.
    """
    from apf_planner.navigation.navigator import Navigator
    from apf_planner.ros.node_parameters import check_node_parameters  # imports rclpy
    case = next(c for c in u_traps.CASES if c.name == name)
    start, goal = u_traps.starts(case)[index]
    values = u_traps.node_values(load_params_file(str(DEFAULTS)), start, kinematics,
                                 case.radius, held=held)
    return Navigator(*check_node_parameters(values)), case, goal
