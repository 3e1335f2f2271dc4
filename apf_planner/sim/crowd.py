# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
CrowdNav's crowd-navigation benchmark, re-implemented from its published definition.

One job: generate CrowdNav's test cases, simulate a robot policy among ORCA humans and
score the episodes as CrowdNav does (Chen et al., "Crowd-Robot Interaction", ICRA 2019;
vita-epfl/CrowdNav crowd_sim/envs/crowd_sim.py, configs/env.config), so that a planner can
be compared with the published figures on the very same benchmark.

Scenarios (test case i is drawn from np.random.RandomState(1000 + i): the legacy Mersenne
Twister with CrowdNav's seed, case_capacity['val'] + i, and its order of random calls):

* circle crossing: per human, repeat {angle = 2 pi U; noise_x = (U - 1/2) v_pref;
  noise_y = (U - 1/2) v_pref; p = 4 (cos angle, sin angle) + noise} until p is at least
  r_h + r_a + 0.2 m (the discomfort distance) from the position and from the goal of the
  robot and of every human placed before; goal = -p;
* square crossing (square width 10 m): per human, sign = -1 if U > 1/2 else 1; repeat
  {p = (10 U / 2 sign, 10 (U - 1/2))} until p is that far from every earlier agent's
  position; repeat {g = (-10 U / 2 sign, 10 (U - 1/2))} until g is that far from every
  earlier agent's goal.

The robot goes from (0, -4) to (0, 4); all discs have radius 0.3 m, v_pref 1 m/s; start
velocities zero.  One step of dt = 0.25 s, as CrowdNav's env.step:

1. the robot's action (vx, vy) comes from its policy, which sees the robot's own state and
   the humans' positions, velocities and radii (the robot is holonomic, unclipped);
2. each human's new velocity is ORCA (orca.py: neighbour distance 10 m, 10 neighbours,
   time horizon 5 s, radius + 0.01 m, max speed v_pref, preferred velocity g - p scaled
   down to 1 m/s when longer) over the other humans only: the robot is invisible to them;
3. collision: for every human, the distance from the robot's centre to the segment swept by
   the human's centre relative to the robot's, p_h - p_r + s (v_h - v_action) dt for s in
   [0, 1], minus both radii, is negative.  CrowdNav takes v_h as the human's velocity
   *before* the step (its state), not the velocity it is about to move with
   (collision_check 'crowdnav'); 'exact' takes the new one (the true relative motion);
4. success: |p_r + v_action dt - g_r| < r_robot (the robot's radius, 0.3 m);
5. the episode ends in order of priority: timeout if t >= time_limit - 1 s (t is the time
   at the start of the step; CrowdNav's rule, so no step starts at or after 24 s), else
   collision, else success; then every agent moves (p += v dt) and t += dt.  An episode's
   time is t after its last step.

Metrics: the rates of success, collision and timeout over the cases and the mean time of
the successes (CrowdNav's "navigation time"; the time limit when nothing succeeds).

One module though just over 400 lines: one idea, CrowdNav's benchmark as it defines it.
"""

from __future__ import annotations

from dataclasses import dataclass, field
import math
from typing import Callable, List, Optional, Protocol, Sequence, Tuple

import numpy as np

from .orca import orca_velocities

# CrowdNav configs/env.config and crowd_sim.py: the benchmark's definition.
CIRCLE_RADIUS = 4.0  # m, [sim] circle_radius: humans' starts and the robot's start / goal
SQUARE_WIDTH = 10.0  # m, [sim] square_width
HUMAN_NUM = 5  # [sim] human_num
AGENT_RADIUS = 0.3  # m, [humans] / [robot] radius
V_PREF = 1.0  # m/s, [humans] / [robot] v_pref
DISCOMFORT_DIST = 0.2  # m, [reward] discomfort_dist: the extra gap kept when spawning
TIME_STEP = 0.25  # s, [env] time_step
TIME_LIMIT = 25.0  # s, [env] time_limit
TIMEOUT_MARGIN = 1.0  # s, crowd_sim.step: timeout once global_time >= time_limit - 1
TEST_SEED_OFFSET = 1000  # case_capacity['val']: test case i is seeded with 1000 + i
# CrowdNav's ORCA policy (crowd_sim/envs/policy/orca.py), for humans and the ORCA robot.
ORCA_NEIGHBOR_DIST = 10.0  # m
ORCA_MAX_NEIGHBORS = 10
ORCA_TIME_HORIZON = 5.0  # s
ORCA_RADIUS_MARGIN = 0.01  # m, added to every radius the ORCA policy sees
PREF_SPEED_CAP = 1.0  # m/s: the policy scales g - p to unit length when longer (not v_pref)

SUCCESS, COLLISION, TIMEOUT = 'success', 'collision', 'timeout'
COLLISION_CHECKS = ('crowdnav', 'exact')


@dataclass(frozen=True)
class Scenario:
    """One test case: the robot's and the humans' starts, goals, radii and v_pref."""

    robot_start: np.ndarray
    robot_goal: np.ndarray
    human_starts: np.ndarray  # (N, 2)
    human_goals: np.ndarray  # (N, 2)
    robot_radius: float = AGENT_RADIUS
    robot_v_pref: float = V_PREF
    human_radii: np.ndarray = field(default_factory=lambda: np.full(HUMAN_NUM, AGENT_RADIUS))
    human_v_prefs: np.ndarray = field(default_factory=lambda: np.full(HUMAN_NUM, V_PREF))
    name: str = ''


@dataclass(frozen=True)
class Observation:
    """What a policy with a perfect tracker sees at the start of a step."""

    time: float
    position: np.ndarray
    velocity: np.ndarray
    goal: np.ndarray
    radius: float
    v_pref: float
    human_positions: np.ndarray  # (N, 2)
    human_velocities: np.ndarray  # (N, 2), the humans' current velocities
    human_radii: np.ndarray  # (N,)


class RobotPolicy(Protocol):
    """A robot controller for the benchmark: holonomic velocity commands."""

    def reset(self, scenario: Scenario) -> None:
        """Prepare for a new episode."""

    def act(self, observation: Observation) -> Tuple[float, float]:
        """Return the velocity (vx, vy) in m/s for the next step."""


@dataclass(frozen=True)
class SimConfig:
    """The simulation's rules (CrowdNav's by default)."""

    time_step: float = TIME_STEP
    time_limit: float = TIME_LIMIT
    timeout_margin: float = TIMEOUT_MARGIN
    collision_check: str = 'crowdnav'
    robot_visible: bool = False
    neighbor_dist: float = ORCA_NEIGHBOR_DIST
    max_neighbors: int = ORCA_MAX_NEIGHBORS
    time_horizon: float = ORCA_TIME_HORIZON
    radius_margin: float = ORCA_RADIUS_MARGIN


@dataclass(frozen=True)
class Trajectory:
    """Positions at the start of every step and after the last one."""

    times: np.ndarray  # (T + 1,)
    robot_positions: np.ndarray  # (T + 1, 2)
    human_positions: np.ndarray  # (T + 1, N, 2)


@dataclass(frozen=True)
class EpisodeResult:
    """How one episode ended."""

    status: str  # SUCCESS, COLLISION or TIMEOUT
    time: float  # s, the simulated time after the last step
    min_separation: float  # m, smallest robot-human gap along the steps (< 0: overlap)
    min_human_separation: float  # m, smallest human-human gap at the step starts
    trajectory: Trajectory


@dataclass(frozen=True)
class Metrics:
    """CrowdNav's summary of a set of episodes."""

    cases: int
    success_rate: float
    collision_rate: float
    timeout_rate: float
    mean_success_time: float  # s; the time limit when nothing succeeded (as CrowdNav)


def _far_enough(point, others, min_dist) -> bool:
    return all(math.hypot(point[0] - o[0], point[1] - o[1]) >= min_dist for o in others)


def circle_crossing(rng: np.random.RandomState, human_num: int = HUMAN_NUM) -> Scenario:
    """Return CrowdNav's circle-crossing case drawn from rng (generate_circle_crossing_human)."""
    robot_start, robot_goal = (0.0, -CIRCLE_RADIUS), (0.0, CIRCLE_RADIUS)
    starts, goals = [robot_start], [robot_goal]
    min_dist = 2 * AGENT_RADIUS + DISCOMFORT_DIST
    for _ in range(human_num):
        while True:
            angle = rng.random_sample() * 2.0 * math.pi
            noise_x = (rng.random_sample() - 0.5) * V_PREF
            noise_y = (rng.random_sample() - 0.5) * V_PREF
            p = (CIRCLE_RADIUS * math.cos(angle) + noise_x,
                 CIRCLE_RADIUS * math.sin(angle) + noise_y)
            if _far_enough(p, starts, min_dist) and _far_enough(p, goals, min_dist):
                break
        starts.append(p)
        goals.append((-p[0], -p[1]))
    return _scenario(starts, goals, human_num, 'circle')


def square_crossing(rng: np.random.RandomState, human_num: int = HUMAN_NUM) -> Scenario:
    """Return CrowdNav's square-crossing case drawn from rng (generate_square_crossing_human)."""
    starts, goals = [(0.0, -CIRCLE_RADIUS)], [(0.0, CIRCLE_RADIUS)]
    min_dist = 2 * AGENT_RADIUS + DISCOMFORT_DIST
    for _ in range(human_num):
        sign = -1.0 if rng.random_sample() > 0.5 else 1.0
        while True:
            p = (rng.random_sample() * SQUARE_WIDTH * 0.5 * sign,
                 (rng.random_sample() - 0.5) * SQUARE_WIDTH)
            if _far_enough(p, starts, min_dist):
                break
        while True:
            g = (rng.random_sample() * SQUARE_WIDTH * 0.5 * -sign,
                 (rng.random_sample() - 0.5) * SQUARE_WIDTH)
            if _far_enough(g, goals, min_dist):
                break
        starts.append(p)
        goals.append(g)
    return _scenario(starts, goals, human_num, 'square')


def _scenario(starts, goals, human_num: int, name: str) -> Scenario:
    return Scenario(robot_start=np.array(starts[0]), robot_goal=np.array(goals[0]),
                    human_starts=np.array(starts[1:]).reshape(-1, 2),
                    human_goals=np.array(goals[1:]).reshape(-1, 2),
                    human_radii=np.full(human_num, AGENT_RADIUS),
                    human_v_prefs=np.full(human_num, V_PREF), name=name)


SCENARIOS = {'circle': circle_crossing, 'square': square_crossing}


def crowdnav_case(kind: str, case: int, human_num: int = HUMAN_NUM) -> Scenario:
    """Return CrowdNav's test case number `case` (seed 1000 + case) of kind circle/square."""
    rng = np.random.RandomState(TEST_SEED_OFFSET + case)
    return SCENARIOS[kind](rng, human_num)


def preferred_velocities(positions, goals) -> np.ndarray:
    """Return CrowdNav's ORCA preferred velocities: g - p, cut to 1 m/s when longer."""
    delta = np.asarray(goals, dtype=float) - np.asarray(positions, dtype=float)
    norm = np.linalg.norm(delta, axis=-1, keepdims=True)
    return np.where(norm > PREF_SPEED_CAP, delta / np.maximum(norm, 1e-300) * PREF_SPEED_CAP,
                    delta)


def swept_gaps(robot_position, robot_velocity, human_positions, human_velocities,
               robot_radius: float, human_radii, dt: float) -> np.ndarray:
    """
    Return each human's smallest gap to the robot along one step of relative motion.

    The relative centre q(s) = (p_h - p_r) + s (v_h - v_r) dt, s in [0, 1]; the gap is
    min |q(s)| - r_h - r_r (CrowdNav's point_to_segment_dist to the origin).
    """
    start = np.asarray(human_positions, dtype=float) - np.asarray(robot_position, dtype=float)
    step = (np.asarray(human_velocities, dtype=float) - np.asarray(robot_velocity)) * dt
    length_sq = np.sum(step * step, axis=-1)
    s = np.where(length_sq > 0.0, -np.sum(start * step, axis=-1) /
                 np.where(length_sq > 0.0, length_sq, 1.0), 0.0)
    s = np.clip(s, 0.0, 1.0)
    closest = start + s[..., None] * step
    return np.linalg.norm(closest, axis=-1) - np.asarray(human_radii) - robot_radius


class CrowdSim:
    """The humans' and the robot's state, advanced one CrowdNav step at a time."""

    def __init__(self, scenario: Scenario, config: SimConfig = SimConfig()):
        """Place every agent at its start, at rest, at time zero."""
        if config.collision_check not in COLLISION_CHECKS:
            raise ValueError(f'collision_check must be one of {COLLISION_CHECKS}')
        self.scenario, self.config = scenario, config
        self.time = 0.0
        self.robot_position = np.array(scenario.robot_start, dtype=float)
        self.robot_velocity = np.zeros(2)
        self.human_positions = np.array(scenario.human_starts, dtype=float).reshape(-1, 2)
        self.human_velocities = np.zeros_like(self.human_positions)

    def observation(self) -> Observation:
        """Return the robot's observation of the current state (copies)."""
        s = self.scenario
        return Observation(time=self.time, position=self.robot_position.copy(),
                           velocity=self.robot_velocity.copy(), goal=np.array(s.robot_goal),
                           radius=s.robot_radius, v_pref=s.robot_v_pref,
                           human_positions=self.human_positions.copy(),
                           human_velocities=self.human_velocities.copy(),
                           human_radii=np.array(s.human_radii, dtype=float))

    def human_actions(self) -> np.ndarray:
        """Return every human's ORCA velocity over the agents it sees (N, 2)."""
        s, c = self.scenario, self.config
        n = len(self.human_positions)
        positions, velocities = self.human_positions, self.human_velocities
        radii, speeds = np.asarray(s.human_radii, float), np.asarray(s.human_v_prefs, float)
        pref = preferred_velocities(positions, s.human_goals)
        if c.robot_visible:  # the robot joins as one more agent; its own row is not used
            positions = np.vstack([positions, self.robot_position])
            velocities = np.vstack([velocities, self.robot_velocity])
            radii, speeds = np.append(radii, s.robot_radius), np.append(speeds, s.robot_v_pref)
            pref = np.vstack([pref, np.zeros(2)])
        return orca_velocities(positions, velocities, radii + c.radius_margin, pref, speeds,
                               c.time_horizon, c.neighbor_dist, c.max_neighbors,
                               c.time_step, agents=range(n))

    def step(self, action) -> Tuple[Optional[str], float]:
        """Advance one step with the robot's action; return (end status or None, min gap)."""
        s, c = self.scenario, self.config
        action = np.asarray(action, dtype=float).reshape(2)
        new_human_velocities = self.human_actions()
        seen = self.human_velocities if c.collision_check == 'crowdnav' else new_human_velocities
        gaps = swept_gaps(self.robot_position, action, self.human_positions, seen,
                          s.robot_radius, s.human_radii, c.time_step)
        min_gap = float(np.min(gaps)) if gaps.size else math.inf
        end = self.robot_position + action * c.time_step
        status = None
        if self.time >= c.time_limit - c.timeout_margin:
            status = TIMEOUT
        elif min_gap < 0.0:
            status = COLLISION
        elif np.linalg.norm(end - s.robot_goal) < s.robot_radius:
            status = SUCCESS
        self.robot_position, self.robot_velocity = end, action
        self.human_positions = self.human_positions + new_human_velocities * c.time_step
        self.human_velocities = new_human_velocities
        self.time += c.time_step
        return status, min_gap


def _human_gap(positions: np.ndarray, radii) -> float:
    if len(positions) < 2:
        return math.inf
    d = np.linalg.norm(positions[:, None, :] - positions[None, :, :], axis=-1)
    d -= np.asarray(radii)[:, None] + np.asarray(radii)[None, :]
    return float(np.min(d[np.triu_indices(len(positions), 1)]))


def run_episode(scenario: Scenario, policy: RobotPolicy,
                config: SimConfig = SimConfig()) -> EpisodeResult:
    """Run one episode of `policy` on `scenario` until success, collision or timeout."""
    sim = CrowdSim(scenario, config)
    policy.reset(scenario)
    times, robot, humans = [sim.time], [sim.robot_position], [sim.human_positions]
    min_gap, min_human_gap = math.inf, _human_gap(sim.human_positions, scenario.human_radii)
    status = None
    while status is None:
        action = policy.act(sim.observation())
        status, gap = sim.step(action)
        min_gap = min(min_gap, gap)
        min_human_gap = min(min_human_gap, _human_gap(sim.human_positions, scenario.human_radii))
        times.append(sim.time)
        robot.append(sim.robot_position)
        humans.append(sim.human_positions)
    trajectory = Trajectory(np.array(times), np.array(robot), np.array(humans))
    return EpisodeResult(status, sim.time, min_gap, min_human_gap, trajectory)


def summarize(results: Sequence[EpisodeResult],
              time_limit: float = TIME_LIMIT) -> Metrics:
    """Return CrowdNav's rates and the mean success time of the results."""
    n = len(results)
    statuses = [r.status for r in results]
    success_times = [r.time for r in results if r.status == SUCCESS]
    return Metrics(cases=n, success_rate=statuses.count(SUCCESS) / n,
                   collision_rate=statuses.count(COLLISION) / n,
                   timeout_rate=statuses.count(TIMEOUT) / n,
                   mean_success_time=(float(np.mean(success_times)) if success_times
                                      else time_limit))


def run_cases(make_policy: Callable[[], RobotPolicy], kind: str, cases: Sequence[int],
              config: SimConfig = SimConfig()) -> List[EpisodeResult]:
    """Run a fresh policy on each of CrowdNav's test cases (numbers `cases`)."""
    return [run_episode(crowdnav_case(kind, i), make_policy(), config) for i in cases]


class StraightLinePolicy:
    """Head for the goal at v_pref, blind to the humans (CrowdNav's 'linear' policy)."""

    def reset(self, scenario: Scenario) -> None:
        """Keep nothing between episodes."""

    def act(self, observation: Observation) -> Tuple[float, float]:
        """Return v_pref along the line to the goal (zero at the goal)."""
        delta = observation.goal - observation.position
        norm = float(np.linalg.norm(delta))
        if norm == 0.0:
            return (0.0, 0.0)
        v = delta / norm * observation.v_pref
        return (float(v[0]), float(v[1]))


class OrcaRobotPolicy:
    """
    CrowdNav's ORCA robot: ORCA on the humans, assuming they take half the avoidance.

    The humans are modelled with their observed velocities and radius + 0.01 m, the robot
    with radius + 0.01 m + safety_space and max speed v_pref; time horizon 5 s, 10 m,
    10 neighbours, as CrowdNav's ORCA policy (whose test.py sets safety_space 0).
    """

    def __init__(self, safety_space: float = 0.0, time_step: float = TIME_STEP,
                 time_horizon: float = ORCA_TIME_HORIZON,
                 neighbor_dist: float = ORCA_NEIGHBOR_DIST,
                 max_neighbors: int = ORCA_MAX_NEIGHBORS):
        """Store the ORCA parameters; time_step is ORCA's overlap cut-off time."""
        self.safety_space, self.time_step = safety_space, time_step
        self.time_horizon, self.neighbor_dist = time_horizon, neighbor_dist
        self.max_neighbors = max_neighbors

    def reset(self, scenario: Scenario) -> None:
        """Keep nothing between episodes (ORCA is memoryless)."""

    def act(self, observation: Observation) -> Tuple[float, float]:
        """Return the robot's ORCA velocity for the observed state."""
        o = observation
        margin = ORCA_RADIUS_MARGIN
        positions = np.vstack([o.position, o.human_positions])
        velocities = np.vstack([o.velocity, o.human_velocities])
        radii = np.concatenate([[o.radius + margin + self.safety_space],
                                np.asarray(o.human_radii) + margin])
        pref = np.zeros_like(positions)  # the humans' goals are unknown to the robot
        pref[0] = preferred_velocities(o.position, o.goal)
        speeds = np.concatenate([[o.v_pref], np.full(len(o.human_positions), V_PREF)])
        v = orca_velocities(positions, velocities, radii, pref, speeds, self.time_horizon,
                            self.neighbor_dist, self.max_neighbors, self.time_step,
                            agents=[0])[0]
        return (float(v[0]), float(v[1]))
