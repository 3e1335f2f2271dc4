# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
The same world scaled in time gives the same decisions (robot/head.py's head rule).

The planner plans in steps of step_length metres; the robot follows the plan at max_speed.
So at any speed and control rate the plan has the same statuses, switches, trap points and
end, and the robot's path lies on the same polyline, sampled at other times.  Before the head
rule a TurtleBot's 0.22 m/s at 20 Hz made every goal a trap (10 steps of 0.011 m moved less
than local_minimum.min_displacement).  The safety check is the paper's one-period check (the
paper worlds' files, PAPER_CHECK): a real base's longer one depends on speed and rate by design.
"""

import math

import numpy as np
import pytest

from apf_planner.offline.planning import plan
from apf_planner.sim.random_worlds import random_scenario
from scenarios import (config_from, DEFAULTS, GOAL_FAR, GOAL_NEAR_OBSTACLE, LOCAL_MINIMUM,
                       PAPER_CHECK)

#: (max_speed m/s, control_rate Hz): a slow indoor base, a TurtleBot, the paper's robot, a
#: fast one; the drive step ranges from 0.25 mm to 0.2 m a period (four planner steps).
SPEEDS = [(0.05, 10.0), (0.22, 20.0), (0.22, 200.0), (1.0, 20.0), (2.0, 10.0), (2.0, 200.0)]


def worlds():
    """Yield (name, config changes, world or None) of the paper worlds and random worlds."""
    for path, method in ((GOAL_FAR, 'improved'), (GOAL_NEAR_OBSTACLE, 'hybrid'),
                         (LOCAL_MINIMUM, 'hybrid'), (LOCAL_MINIMUM, 'improved')):
        yield f'{path.stem}-{method}', path, {'method': method}, None
    for seed in (3, 7):
        scenario = random_scenario(20, seed=seed)
        # the paper's check: a real base's (the defaults) slows a fast robot near obstacles
        # over its speed-dependent horizon and so re-anchors the plan at other places
        yield (f'random-20-{seed}', DEFAULTS,
               {'start': scenario.start.tolist(), 'goal': scenario.goal.tolist(),
                **PAPER_CHECK}, scenario.world)


WORLDS = list(worlds())


def polyline_distance(points: np.ndarray, polyline: np.ndarray) -> np.ndarray:
    """Return each point's distance (m) to the polyline."""
    a, b = polyline[:-1], polyline[1:]
    ab = b - a
    length2 = np.maximum(np.einsum('ij,ij->i', ab, ab), 1e-300)
    t = np.clip(np.einsum('kij,ij->ki', points[:, None, :] - a[None], ab) / length2, 0.0, 1.0)
    nearest = a[None] + t[..., None] * ab[None]
    return np.min(np.linalg.norm(points[:, None, :] - nearest, axis=2), axis=1)


@pytest.fixture(scope='module')
def reference():
    """The plans at the paper's speed and rate (1 m/s, 20 Hz)."""
    return {name: plan(config_from(path, **changes), world=world)
            for name, path, changes, world in WORLDS}


@pytest.mark.parametrize('speed, rate', SPEEDS)
@pytest.mark.parametrize('name, path, changes, world', WORLDS, ids=[w[0] for w in WORLDS])
def test_the_plan_does_not_depend_on_speed_or_control_rate(reference, name, path, changes,
                                                           world, speed, rate):
    expected = reference[name]
    config = config_from(path, max_speed=speed, control_rate=rate, **changes)
    result = plan(config, world=world)
    assert (result.status, result.switches, result.k) == \
        (expected.status, expected.switches, expected.k), result.message
    np.testing.assert_allclose(result.switch_points, expected.switch_points, atol=1e-9)
    # the end: within the goal tolerance of the goal, or where the plan stuck, less the
    # plan ahead of the robot (at most a step, or a period of travel)
    end = 2.0 * config.goal_tolerance + max(config.step_length, speed / rate)
    assert math.dist(result.final, expected.final) <= end
    # the robot drives along the reference plan's polyline, from its start to its end: it
    # passes a point within half a period of travel of it and, at other speeds than the
    # paper's, cuts the plan's zig-zags and turns by at most half a step or a period
    far = polyline_distance(np.asarray(result.path), np.asarray(expected.path))
    assert far.max() <= 0.5 * max(config.step_length, speed / rate) + 1e-9
    assert result.path_length <= expected.path_length + config.goal_tolerance
    if result.status == 'reached':
        assert result.path_length >= 0.85 * expected.path_length


@pytest.mark.parametrize('speed, rate', [(0.22, 20.0), (0.1, 20.0), (0.05, 20.0)])
def test_a_slow_robot_in_an_empty_world_is_not_trapped(speed, rate):
    """The issue's TurtleBot case: improved, nothing in the way, a goal 1.5 m ahead."""
    config = config_from(DEFAULTS, method='improved', max_speed=speed, control_rate=rate,
                         start=[0.0, 0.0], goal=[1.5, 0.0], obstacles__x=[], obstacles__y=[],
                         obstacles__radius=[], workspace__center=[0.0, 0.0],
                         workspace__radius=3.0)
    result = plan(config)
    assert result.status == 'reached', result.message
    assert result.switches == 0
    assert result.path_length == pytest.approx(1.5, abs=0.06)
