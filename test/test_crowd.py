# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
The CrowdNav benchmark harness (apf_planner/crowd.py, benchmarks/crowd.py), rule by rule.

Scenario generation (CrowdNav's seeding, random-call order, spacing and mirror rules), the
step (the humans' ORCA among themselves, the robot invisible to them, CrowdNav's collision
check along the step with the humans' previous velocities), the end rules (success on the
step's end point, timeout from t >= time_limit - 1 s, their priority) and the metrics, on
hand-made cases and a few test cases; the 500-case figures belong to the benchmark.
"""

import math

import numpy as np
import pytest

from apf_planner.sim import crowd
from apf_planner.sim.orca import orca_velocities
from benchmarks import crowd as bench

MIN_SPAWN_GAP = 2 * crowd.AGENT_RADIUS + crowd.DISCOMFORT_DIST


class StandStill:
    """A robot that never moves."""

    def reset(self, scenario):
        """Keep nothing."""

    def act(self, observation):
        """Return zero velocity."""
        return (0.0, 0.0)


def alone(start=(0.0, -4.0), goal=(0.0, 4.0), humans=(), human_goals=()):
    """Return a scenario with the given humans (default: none)."""
    n = len(humans)
    return crowd.Scenario(robot_start=np.array(start), robot_goal=np.array(goal),
                          human_starts=np.array(humans, dtype=float).reshape(n, 2),
                          human_goals=np.array(human_goals, dtype=float).reshape(n, 2),
                          human_radii=np.full(n, 0.3), human_v_prefs=np.full(n, 1.0))


def pairwise_min(points):
    """Return the smallest distance between two of the points."""
    d = np.linalg.norm(points[:, None] - points[None], axis=-1)
    return d[np.triu_indices(len(points), 1)].min()


@pytest.mark.parametrize('case', range(5))
def test_circle_crossing_follows_crowdnav_rules(case):
    """Starts 4 m out within the noise box, goals mirrored, spawn gaps kept."""
    s = crowd.crowdnav_case('circle', case)
    assert s.robot_start == pytest.approx([0.0, -4.0])
    assert s.robot_goal == pytest.approx([0.0, 4.0])
    assert len(s.human_starts) == crowd.HUMAN_NUM
    assert s.human_goals == pytest.approx(-s.human_starts)
    r = np.linalg.norm(s.human_starts, axis=1)
    assert np.all(np.abs(r - 4.0) <= 0.5 * math.sqrt(2.0) + 1e-12)
    for i, p in enumerate(s.human_starts):  # against everyone placed before it
        earlier = np.vstack([[s.robot_start, s.robot_goal], s.human_starts[:i],
                             s.human_goals[:i]])
        assert np.linalg.norm(earlier - p, axis=1).min() >= MIN_SPAWN_GAP


def test_circle_crossing_draws_in_crowdnav_order_from_seed_1000_plus_case():
    """Human k is the first accepted (angle, noise x, noise y) triple of the seed's stream."""
    for case in range(20):
        s = crowd.crowdnav_case('circle', case)
        rng = np.random.RandomState(1000 + case)
        placed = [np.array([0.0, -4.0]), np.array([0.0, 4.0])]
        for k in range(crowd.HUMAN_NUM):
            while True:
                a, nx, ny = rng.random_sample(3)
                p = 4.0 * np.array([math.cos(2 * math.pi * a), math.sin(2 * math.pi * a)])
                p += np.array([nx - 0.5, ny - 0.5])
                if min(np.linalg.norm(q - p) for q in placed) >= MIN_SPAWN_GAP:
                    break
            assert s.human_starts[k] == pytest.approx(p, abs=1e-12)
            placed += [p, -p]
    assert not np.allclose(crowd.crowdnav_case('circle', 0).human_starts,
                           crowd.crowdnav_case('circle', 1).human_starts)


@pytest.mark.parametrize('case', range(5))
def test_square_crossing_follows_crowdnav_rules(case):
    """Start and goal on opposite sides of x = 0 inside the 10 m square, gaps kept."""
    s = crowd.crowdnav_case('square', case)
    half = crowd.SQUARE_WIDTH / 2
    assert np.all(s.human_starts[:, 0] * s.human_goals[:, 0] <= 0.0)
    assert np.all(np.abs(np.vstack([s.human_starts, s.human_goals])) <= half)
    assert pairwise_min(np.vstack([s.robot_start, s.human_starts])) >= MIN_SPAWN_GAP
    assert pairwise_min(np.vstack([s.robot_goal, s.human_goals])) >= MIN_SPAWN_GAP


def test_square_crossing_draws_in_crowdnav_order_from_seed_1000_plus_case():
    """Per human: side, then (x, y) pairs until the start fits, then until the goal fits."""
    rejected = 0
    for case in range(20):
        s = crowd.crowdnav_case('square', case)
        rng = np.random.RandomState(1000 + case)
        starts, goals = [np.array([0.0, -4.0])], [np.array([0.0, 4.0])]
        for k in range(crowd.HUMAN_NUM):
            sign = -1.0 if rng.random_sample() > 0.5 else 1.0
            for side, placed in ((sign, starts), (-sign, goals)):
                while True:
                    x, y = rng.random_sample(2)
                    q = np.array([x * 5.0 * side, (y - 0.5) * 10.0])
                    if min(np.linalg.norm(o - q) for o in placed) >= MIN_SPAWN_GAP:
                        break
                    rejected += 1
                placed.append(q)
            assert s.human_starts[k] == pytest.approx(starts[-1], abs=1e-12)
            assert s.human_goals[k] == pytest.approx(goals[-1], abs=1e-12)
    assert rejected > 0  # the rejection rule was exercised


def test_success_is_the_first_step_ending_within_the_robot_radius():
    """Straight at 1 m/s from 8 m: success on the first step whose end is < 0.3 m away."""
    result = crowd.run_episode(alone(), crowd.StraightLinePolicy())
    steps = next(k for k in range(1, 1000) if abs(8.0 - 0.25 * k) < 0.3)
    assert result.status == crowd.SUCCESS
    assert result.time == pytest.approx(steps * crowd.TIME_STEP)
    assert len(result.trajectory.times) == steps + 1
    assert result.trajectory.robot_positions[-1] == pytest.approx([0.0, -4.0 + 0.25 * steps])


def test_timeout_once_a_step_starts_at_time_limit_minus_one_second():
    """A robot standing still: the step that starts at 24 s ends the episode, at 24.25 s."""
    result = crowd.run_episode(alone(), StandStill())
    assert result.status == crowd.TIMEOUT
    assert result.time == pytest.approx(crowd.TIME_LIMIT - crowd.TIMEOUT_MARGIN
                                        + crowd.TIME_STEP)
    late = crowd.run_episode(alone(), StandStill(), crowd.SimConfig(timeout_margin=0.0))
    assert late.time == pytest.approx(crowd.TIME_LIMIT + crowd.TIME_STEP)


def test_timeout_takes_priority_over_success():
    """A goal reached only on the step that starts at 24 s is a timeout (CrowdNav's order)."""
    far = 24.4  # m at 1 m/s: 0.4 m short at 24 s, 0.15 m (< 0.3 m) short at 24.25 s
    s = alone(start=(0.0, 0.0), goal=(0.0, far))
    result = crowd.run_episode(s, crowd.StraightLinePolicy())
    assert (result.status, result.time) == (crowd.TIMEOUT, pytest.approx(24.25))
    late = crowd.run_episode(s, crowd.StraightLinePolicy(), crowd.SimConfig(timeout_margin=0))
    assert (late.status, late.time) == (crowd.SUCCESS, pytest.approx(24.25))


def test_swept_gap_catches_a_pass_through_between_step_ends():
    """A human crossing the robot within one step: ends apart, the segment overlaps."""
    gaps = crowd.swept_gaps([0.0, 0.0], [0.0, 0.0], [[-1.0, 0.0]], [[8.0, 0.0]],
                            0.3, [0.3], 0.25)
    assert gaps[0] == pytest.approx(-0.6)
    ends = np.linalg.norm(np.array([[-1.0, 0.0], [1.0, 0.0]]), axis=1) - 0.6
    assert np.all(ends > 0.0)


def test_standing_human_on_the_line_is_a_collision():
    """Blind straight line through a human who stays at its goal: collision, gap < 0."""
    s = alone(humans=[(0.0, 0.0)], human_goals=[(0.0, 0.0)])
    result = crowd.run_episode(s, crowd.StraightLinePolicy())
    assert result.status == crowd.COLLISION
    assert result.min_separation < 0.0
    assert result.time < 4.0  # before it could have passed the human


def test_crowdnav_check_uses_the_humans_previous_velocities():
    """First step: humans were at rest, so a human closing in is not yet seen ('crowdnav')."""
    s = alone(start=(0.0, 0.0), goal=(0.0, 10.0), humans=[(0.0, 0.9)], human_goals=[(0, -10)])
    status = {}
    for check in crowd.COLLISION_CHECKS:
        sim = crowd.CrowdSim(s, crowd.SimConfig(collision_check=check))
        status[check] = sim.step((0.0, 1.0))[0]
    assert status == {'crowdnav': None, 'exact': crowd.COLLISION}


def test_humans_run_orca_among_themselves_blind_to_the_robot():
    """Their actions are ORCA over the humans only; the robot's position changes nothing."""
    s = crowd.crowdnav_case('circle', 3)
    sim = crowd.CrowdSim(s)
    sim.human_velocities = np.random.default_rng(1).uniform(-0.5, 0.5, (5, 2))
    pref = crowd.preferred_velocities(sim.human_positions, s.human_goals)
    expected = orca_velocities(sim.human_positions, sim.human_velocities, 0.31, pref, 1.0,
                               5.0, 10.0, 10, 0.25)
    assert sim.human_actions() == pytest.approx(expected)
    sim.robot_position = sim.human_positions[0] + np.array([0.4, 0.0])
    assert sim.human_actions() == pytest.approx(expected)
    visible = crowd.CrowdSim(s, crowd.SimConfig(robot_visible=True))
    visible.human_velocities, visible.robot_position = sim.human_velocities, sim.robot_position
    assert not np.allclose(visible.human_actions(), expected)


def test_preferred_velocity_is_cut_to_one_metre_per_second():
    """g - p when shorter than 1 m, else its unit vector."""
    pref = crowd.preferred_velocities([[0.0, 0.0], [0.0, 0.0]], [[3.0, 4.0], [0.3, 0.4]])
    assert pref == pytest.approx(np.array([[0.6, 0.8], [0.3, 0.4]]))


def test_orca_robot_alone_follows_its_preferred_velocity_to_the_goal():
    """No humans: 1 m/s along the line, then g - p (slowing) in the last metre."""
    result = crowd.run_episode(alone(), crowd.OrcaRobotPolicy())
    distance, steps = 8.0, 0
    while True:
        distance -= min(distance, 1.0) * crowd.TIME_STEP
        steps += 1
        if distance < crowd.AGENT_RADIUS:
            break
    assert result.status == crowd.SUCCESS
    assert result.time == pytest.approx(steps * crowd.TIME_STEP)
    xs = result.trajectory.robot_positions[:, 0]
    assert xs == pytest.approx(np.zeros_like(xs), abs=1e-12)


def test_orca_robot_keeps_away_from_humans_that_avoid_it():
    """Robot visible (reciprocal humans): every episode is collision-free."""
    config = crowd.SimConfig(robot_visible=True)
    results = crowd.run_cases(crowd.OrcaRobotPolicy, 'circle', range(4), config)
    assert all(r.status != crowd.COLLISION and r.min_separation >= 0.0 for r in results)


def test_orca_humans_do_not_overlap_each_other():
    """A few cases of both scenarios: the humans' own gaps stay positive."""
    for kind in crowd.SCENARIOS:
        for r in crowd.run_cases(crowd.StraightLinePolicy, kind, range(3)):
            assert r.min_human_separation > 0.0


def test_summarize_counts_rates_and_the_mean_success_time():
    """Rates over all cases; mean time over the successes; time limit if none succeeded."""
    traj = crowd.Trajectory(np.zeros(1), np.zeros((1, 2)), np.zeros((1, 0, 2)))
    make = [crowd.EpisodeResult(st, t, 0.1, 1.0, traj) for st, t in
            [(crowd.SUCCESS, 10.0), (crowd.SUCCESS, 12.0), (crowd.COLLISION, 3.0),
             (crowd.TIMEOUT, 24.25)]]
    m = crowd.summarize(make)
    assert (m.cases, m.success_rate, m.collision_rate, m.timeout_rate) == (4, 0.5, 0.25, 0.25)
    assert m.mean_success_time == pytest.approx(11.0)
    assert crowd.summarize(make[2:]).mean_success_time == crowd.TIME_LIMIT


def test_benchmark_writes_its_table(tmp_path):
    """A three-case run prints and writes the markdown table with the published figure."""
    out = tmp_path / 'crowd.md'
    metrics = bench.main(['--policy', 'orca', '--scenario', 'circle', '--cases', '3',
                          '--out', str(out)])
    m = metrics['circle: CrowdNav rules']
    assert m.cases == 3
    assert m.success_rate + m.collision_rate + m.timeout_rate == pytest.approx(1.0)
    text = out.read_text()
    assert '| circle | CrowdNav rules | 0-2 |' in text and '0.43 / 0.57 / 10.86' in text
