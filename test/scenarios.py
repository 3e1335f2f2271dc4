# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""Paths to the package's params files, and configs built from them."""

from pathlib import Path

from apf_planner.config.planner_config import PlannerConfig
from apf_planner.config.params_file import load_params_file

CONFIG_DIR = Path(__file__).resolve().parent.parent / 'config'
GOAL_FAR = CONFIG_DIR / 'paper_goal_far.yaml'
GOAL_NEAR_OBSTACLE = CONFIG_DIR / 'paper_goal_near_obstacle.yaml'
LOCAL_MINIMUM = CONFIG_DIR / 'paper_local_minimum.yaml'
DEFAULTS = CONFIG_DIR / 'planner.yaml'


def config_from(path, **changes) -> PlannerConfig:
    """Return the checked config of a params file with some parameters changed."""
    values = load_params_file(str(path))
    values.update({name.replace('__', '.'): value for name, value in changes.items()})
    return PlannerConfig.from_parameters(values)
