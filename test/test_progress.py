# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""The progress monitor (planner/progress.py): each trap rule alone."""

import numpy as np

from apf_planner.planner.progress import ProgressMonitor


def feed(monitor, points, goal=(10.0, 0.0)):
    """Feed positions; return the reasons the monitor gave (None where none)."""
    return [monitor.update(np.asarray(p, dtype=float), float(np.hypot(*np.subtract(goal, p))))
            for p in points]


def test_steady_progress_is_no_trap():
    monitor = ProgressMonitor(10, 0.125, 400, 0.4)
    assert all(r is None for r in feed(monitor, [(0.05 * i, 0.0) for i in range(100)]))


def test_an_oscillation_moves_too_little_over_the_window():
    monitor = ProgressMonitor(10, 0.125, 400)
    reasons = feed(monitor, [(0.05 * (i % 2), 0.0) for i in range(11)])
    assert reasons[:10] == [None] * 10 and 'moved 0.000 m in 10 steps' in reasons[10]


def test_no_improvement_for_patience_steps_is_a_trap():
    monitor = ProgressMonitor(10, 0.0, 20)
    circle = [(10.0 - 5.0 * np.cos(a), 5.0 * np.sin(a)) for a in np.linspace(0, 6, 40)]
    reasons = feed(monitor, circle)  # a limit cycle at a constant goal distance
    assert next(i for i, r in enumerate(reasons) if r) == 20
    assert 'no progress towards the goal for 20 steps' in reasons[20]


def test_a_detour_gains_too_little_towards_the_goal():
    monitor = ProgressMonitor(10, 0.125, 400, min_progress=0.4)
    sideways = [(0.0, 0.05 * i) for i in range(11)]
    assert 'a detour' in feed(monitor, sideways)[10]
    assert feed(ProgressMonitor(10, 0.125, 400), sideways)[10] is None  # detour rule off


def test_reset_forgets_the_window():
    monitor = ProgressMonitor(10, 0.125, 400)
    feed(monitor, [(0.0, 0.0)] * 10)
    monitor.reset()
    assert feed(monitor, [(0.0, 0.0)] * 10) == [None] * 10
