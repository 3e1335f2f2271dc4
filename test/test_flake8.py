# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""ROS 2 style: flake8 with the package's setup.cfg (99 columns)."""

from pathlib import Path

from ament_flake8.main import main_with_errors
import pytest

ROOT = Path(__file__).resolve().parent.parent


@pytest.mark.flake8
@pytest.mark.linter
def test_flake8():
    rc, errors = main_with_errors(argv=['--config', str(ROOT / 'setup.cfg'), str(ROOT)])
    assert rc == 0, f'Found {len(errors)} code style errors / warnings:\n' + '\n'.join(errors)
