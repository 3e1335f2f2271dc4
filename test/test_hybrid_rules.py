# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
The hybrid's two finer rules (hybrid.py): the release back to the APF (5), the bisector (1b).

Rule 5: the navigation function hands back to the improved APF once the robot is
navigation.release_distance closer to the goal than the trap and the two directions agree;
never after the last allowed switch or a trap near an earlier one.  Rule 1b: a reversing
step follows the bisector of the new and the previous direction, so a fixed step does not
zig-zag across a thin wall of the field.
"""

import math
import re

import numpy as np
import pytest

from apf_planner.config.enums import State
from apf_planner.planner.hybrid import HybridPlanner, Mode
from apf_planner.offline.planning import plan
from apf_planner.sim.random_worlds import random_scenario
from scenarios import config_from, DEFAULTS, LOCAL_MINIMUM, PAPER_CHECK

RELEASE = 'APF descends again'
TRAP = 'APF trap'


def reversals(path) -> int:
    """Return how often the path turns back: consecutive moving steps at more than 90 deg."""
    steps = np.diff(np.asarray(path, dtype=float), axis=0)
    steps = steps[np.hypot(*steps.T) > 0.0]
    return int(np.sum(np.sum(steps[1:] * steps[:-1], axis=1) < 0.0))


def fly(config, world=None):
    """Run the planner alone (the point robot, step for step); return (planner, records)."""
    world = world or config.world()
    planner = HybridPlanner(config, world, config.goal)
    position, records = np.array(config.start, dtype=float), []
    while planner.status not in (State.REACHED, State.STUCK):
        mode = planner.mode
        result = planner.step(position)
        records.append((position.copy(), mode, planner.mode, result))
        position = position + result.step
    return planner, records


def random_plan(num_obstacles, seed, **changes):
    """Plan the hybrid in a seeded random world (random_worlds.py)."""
    scenario = random_scenario(num_obstacles, seed=seed)
    config = config_from(DEFAULTS, goal=scenario.goal.tolist(),
                         start=scenario.start.tolist(), **{**PAPER_CHECK, **changes})
    return plan(config, world=scenario.world)


def point_of(event: str) -> tuple:
    """Return the (x, y) an event names first."""
    x, y = re.search(r'at \((-?[\d.]+), (-?[\d.]+)\)', event).groups()
    return float(x), float(y)


# ------------------------------------------------------------------ rule 5: the release
def test_in_the_paper_local_minimum_the_hybrid_switches_once_and_returns_to_the_apf():
    result = plan(config_from(LOCAL_MINIMUM))
    assert result.status == 'reached'
    assert [e.split(' at ')[0] for e in result.events if TRAP in e or RELEASE in e] == \
        [TRAP, RELEASE]
    assert result.switches == 1


def test_the_modes_of_the_paper_local_minimum_are_apf_escape_apf():
    _, records = fly(config_from(LOCAL_MINIMUM))
    modes = [mode for _, _, mode, _ in records]
    runs = [m for i, m in enumerate(modes) if i == 0 or m is not modes[i - 1]]
    assert runs == [Mode.APF, Mode.NAVIGATION_FUNCTION, Mode.APF]
    assert records[-1][3].status is State.REACHED


def test_the_release_comes_release_distance_closer_to_the_goal_than_the_trap():
    config = config_from(LOCAL_MINIMUM)
    result = plan(config)
    release = point_of(next(e for e in result.events if RELEASE in e))
    trap = result.switch_points[0]
    assert math.dist(release, config.goal) <= \
        math.dist(trap, config.goal) - config.navigation_release_distance


def test_the_released_step_descends_the_apf():
    config = config_from(LOCAL_MINIMUM)
    planner, records = fly(config)
    position, _, _, result = next(r for r in records if r[1] is Mode.NAVIGATION_FUNCTION
                                  and r[2] is Mode.APF)
    assert result.status is State.MOVING and RELEASE in result.event
    apf = planner.forces(position)['total']
    step = result.step
    assert step @ apf / (np.linalg.norm(step) * np.linalg.norm(apf)) > \
        config.navigation_release_alignment


def test_without_agreement_of_the_two_directions_there_is_no_release():
    result = plan(config_from(LOCAL_MINIMUM, navigation__release_alignment=1.0))
    assert result.status == 'reached' and not any(RELEASE in e for e in result.events)


def test_a_release_distance_longer_than_the_way_to_the_goal_keeps_the_escape():
    result = plan(config_from(LOCAL_MINIMUM, navigation__release_distance=100.0))
    assert result.status == 'reached' and not any(RELEASE in e for e in result.events)


def test_the_last_allowed_switch_latches_the_navigation_function():
    result = plan(config_from(LOCAL_MINIMUM, navigation__max_switches=1))
    assert result.status == 'reached' and not any(RELEASE in e for e in result.events)


def test_a_trap_near_an_earlier_trap_latches_the_navigation_function():
    """Seed 22 of 50 obstacles: released once, then trapped again within 1 m of the trap."""
    result = random_plan(50, 22)
    first, second = result.switch_points
    assert result.status == 'reached'
    assert math.dist(first, second) < 1.0
    marks = [e.split(' at ')[0] for e in result.events if TRAP in e or RELEASE in e]
    assert marks == [TRAP, RELEASE, TRAP]


# ------------------------------------------------------------------ rule 1b: the bisector
def test_a_reversing_direction_follows_the_bisector():
    config = config_from(LOCAL_MINIMUM)
    planner = HybridPlanner(config, config.world(), config.goal)
    planner._previous_direction = (1.0, 0.0)
    new = (math.cos(2.5), math.sin(2.5))  # 143 degrees from the previous one
    bisector = np.add(new, (1.0, 0.0))
    np.testing.assert_allclose(planner._damp_zigzag(new), bisector / np.linalg.norm(bisector))


def test_a_plain_back_and_forth_is_kept_for_the_trap_detector():
    config = config_from(LOCAL_MINIMUM)
    planner = HybridPlanner(config, config.world(), config.goal)
    planner._previous_direction = (1.0, 0.0)
    assert planner._damp_zigzag((-1.0, 0.0)) == (-1.0, 0.0)


@pytest.mark.parametrize('num_obstacles, seed, most_reversals', [(20, 10, 0), (50, 13, 2)])
def test_the_escape_through_a_dense_world_does_not_zigzag(num_obstacles, seed,
                                                          most_reversals):
    """
    Seeds where the descent meets thin walls of the field (24 and 65 reversals without 1b).

    Without the bisector, seed 13 of 50 obstacles even ends stuck (k raised to k_max by the
    zig-zag taken for a stall).
    """
    result = random_plan(num_obstacles, seed)
    assert result.status == 'reached', result.message
    assert reversals(result.path) <= most_reversals
