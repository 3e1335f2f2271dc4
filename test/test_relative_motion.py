# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""Time to collision and closest approach of discs at constant velocity (relative_motion)."""

import math

from hypothesis import given, settings, strategies as st
import numpy as np
import pytest

from apf_planner.world.relative_motion import closest_approach, time_to_collision

PROPERTIES = settings(max_examples=300, deadline=None, derandomize=True)
_VALUE = st.floats(-10.0, 10.0)
_VECTOR = st.tuples(_VALUE, _VALUE)


# --- analytic cases -----------------------------------------------------------------------

@pytest.mark.parametrize('p, v, radius, expected', [
    ((5.0, 0.0), (-1.0, 0.0), 1.0, 4.0),            # head-on: gap 4 m at 1 m/s
    ((5.0, 0.0), (1.0, 0.0), 1.0, math.inf),        # separating
    ((5.0, 0.0), (0.0, 0.0), 1.0, math.inf),        # both still
    ((5.0, 2.0), (-1.0, 0.0), 1.0, math.inf),       # passing 2 m wide of a 1 m sum
    ((5.0, 1.0), (-1.0, 0.0), 1.0, 5.0),            # grazing: touches at x = 0
    ((5.0, 0.6), (-2.0, 0.0), 1.0, 2.1),            # off-centre: x = 5 - 0.8 at t = 2.1
    ((0.5, 0.0), (1.0, 0.0), 1.0, 0.0),             # already overlapping, separating
    ((1.0, 0.0), (-1.0, 0.0), 1.0, 0.0),            # touching now
    ((3.0, 4.0), (-3.0, -4.0), 0.0, 1.0),           # points meeting
])
def test_time_to_collision_analytic(p, v, radius, expected):
    assert time_to_collision(np.array(p), np.array(v), radius) == pytest.approx(expected)


def test_time_to_collision_broadcasts():
    p = np.array([[[5.0, 0.0]], [[0.0, 3.0]]])          # (2, 1, 2)
    v = np.array([[-1.0, 0.0], [0.0, -2.0], [1.0, 0.0]])  # (3, 2)
    t = time_to_collision(p, v, np.array([1.0, 1.0, 1.0]))
    assert t.shape == (2, 3)
    np.testing.assert_allclose(t, [[4.0, math.inf, math.inf], [math.inf, 1.0, math.inf]])


def test_time_to_collision_is_accurate_when_far_and_fast():
    """The cancellation-free root: 1e6 m away at 1e3 m/s, radius 1 m."""
    t = time_to_collision(np.array([1e6, 0.0]), np.array([-1e3, 0.0]), 1.0)
    assert t == pytest.approx((1e6 - 1.0) / 1e3, rel=1e-12)


@pytest.mark.parametrize('p, v, horizon, t, d', [
    ((5.0, 2.0), (-1.0, 0.0), 10.0, 5.0, 2.0),
    ((5.0, 2.0), (-1.0, 0.0), 3.0, 3.0, math.hypot(2.0, 2.0)),   # cut by the horizon
    ((5.0, 2.0), (1.0, 0.0), 10.0, 0.0, math.hypot(5.0, 2.0)),   # separating: now
    ((5.0, 2.0), (0.0, 0.0), 10.0, 0.0, math.hypot(5.0, 2.0)),   # still
    ((5.0, 0.0), (-1.0, 0.0), math.inf, 5.0, 0.0),
    ((5.0, 0.0), (-1.0, 0.0), 0.0, 0.0, 5.0),
])
def test_closest_approach_analytic(p, v, horizon, t, d):
    time, distance = closest_approach(np.array(p), np.array(v), horizon)
    assert (time, distance) == (pytest.approx(t), pytest.approx(d))


def test_nan_is_not_hidden():
    assert math.isnan(time_to_collision(np.array([np.nan, 0.0]), np.array([1.0, 0.0]), 1.0))
    assert math.isnan(closest_approach(np.array([np.nan, 0.0]), np.array([1.0, 0.0]), 1.0)[1])


# --- against brute-force sampling ---------------------------------------------------------

def _distances(p, v, times):
    return np.hypot(p[0] + v[0] * times, p[1] + v[1] * times)


@given(p=_VECTOR, v=_VECTOR, radius=st.floats(0.0, 5.0))
@PROPERTIES
def test_time_to_collision_against_sampling(p, v, radius):
    """Before the returned time the discs are apart, at it they touch; inf: never within 100 s."""
    p, v = np.array(p), np.array(v)
    t = float(time_to_collision(p, v, radius))
    assert t >= 0.0
    times = np.linspace(0.0, 100.0, 200001)
    d = _distances(p, v, times)
    step = (times[1] - times[0]) * np.hypot(*v)   # how far the centre moves between samples
    if math.isinf(t):
        assert np.all(d > radius - 1e-9)
        return
    if t == 0.0:
        assert math.hypot(*p) <= radius * (1 + 1e-12) + 1e-12
        return
    assert float(_distances(p, v, np.array([t]))[0]) == pytest.approx(radius, abs=1e-6)
    before = times < t
    assert np.all(d[before] >= radius - 1e-6)
    if t < 100.0:
        assert d[~before].min() <= radius + step + 1e-9


@given(p=_VECTOR, v=_VECTOR, horizon=st.floats(0.0, 20.0))
@PROPERTIES
def test_closest_approach_against_sampling(p, v, horizon):
    p, v = np.array(p), np.array(v)
    t, distance = closest_approach(p, v, horizon)
    assert 0.0 <= t <= horizon
    assert float(_distances(p, v, np.array([t]))[0]) == pytest.approx(float(distance))
    times = np.linspace(0.0, horizon, 20001)
    d = _distances(p, v, times)
    step = (times[1] - times[0]) * np.hypot(*v)
    assert d.min() - step - 1e-9 <= distance <= d.min() + 1e-9
