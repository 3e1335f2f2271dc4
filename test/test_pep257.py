# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""ROS 2 style: pep257 docstrings over the package."""

from pathlib import Path

from ament_pep257.main import main
import pytest

ROOT = Path(__file__).resolve().parent.parent


@pytest.mark.linter
@pytest.mark.pep257
def test_pep257():
    rc = main(argv=[str(ROOT / 'apf_planner'), str(ROOT / 'benchmarks'), str(ROOT / 'launch')])
    assert rc == 0, 'Found code style errors / warnings'
