# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
Topic-level tests with moving obstacles: the robot's body must never touch one.

The probe publishes the obstacle set at OBSTACLE_RATE Hz from a timer in its executor (the
same ns and ids, the positions changing each message; ros_harness.ObstaclePlayer) while the
node runs its simulated robot at CONTROL_RATE Hz with robot_radius 0.3.  Each test waits for
``reached`` and then measures the true clearance of every odom pose: its distance to every
obstacle where that obstacle really was at the odom stamp (the published trajectory
interpolated by time), minus the obstacle's radius and robot_radius.  It must stay positive.

The node may stop (robot_covered) when an obstacle runs into a robot that stands still; the
scenarios are made so that no obstacle's own motion reaches a robot that stays out of its way
(on its straight line to the goal, or pushed off it by the field), so a contact means that the
robot drove into an obstacle.
"""

import math

import numpy as np
import pytest

from ros_harness import NodeProcess, ObstaclePlayer, Probe

CONTROL_RATE = 50.0
MAX_SPEED = 2.0          # m/s: a 0.04 m step, a 12 m crossing in about 6 s
OBSTACLE_RATE = 25.0     # Hz
ROBOT_RADIUS = 0.3
TIMEOUT = 40.0           # s until reached


pytestmark = pytest.mark.usefixtures('ros_context')


@pytest.fixture
def run(request):
    """Run one scenario: start, obstacles, goal; return (clearances, states, node output)."""
    started = []

    def scenario(start, goal, trajectory, timeout=TIMEOUT):
        node = NodeProcess([
            '-p', f'control_rate:={CONTROL_RATE}', '-p', f'max_speed:={MAX_SPEED}',
            '-p', f'robot_radius:={ROBOT_RADIUS}', '-p', 'visualization_rate:=10.0',
            '-p', f'start:=[{start[0]}, {start[1]}]', '-p', 'goal:=[]',
            '-p', 'obstacles.x:=[]', '-p', 'obstacles.y:=[]', '-p', 'obstacles.radius:=[]'])
        started.append(node)
        probe = Probe()
        request.addfinalizer(probe.destroy)
        probe.wait_state('idle')
        player = ObstaclePlayer(probe, trajectory, OBSTACLE_RATE)
        request.addfinalizer(player.stop)
        count = len(trajectory(0.0))
        node.wait_for_output(rf'obstacles: {count} received')
        probe.send_goal(*goal)
        player.start()
        try:
            probe.wait_state('reached', timeout=timeout)
        finally:
            clearances = body_clearances(probe, player)
            report = (f'min clearance {clearances.min():.4f} m over {clearances.size} odom '
                      f'poses; states {compress(probe.states)}')
            print(report)
        return clearances, probe.states, report

    yield scenario
    for node in started:
        node.stop()


def compress(states):
    """Return the states without repeats."""
    return [s for i, s in enumerate(states) if i == 0 or states[i - 1] != s]


def body_clearances(probe, player):
    """Return, per odom pose, the body's clearance to the nearest obstacle at that time."""
    stamps = np.array([m.header.stamp.sec + 1e-9 * m.header.stamp.nanosec
                       for m in probe.odom])
    poses = np.array([(m.pose.pose.position.x, m.pose.pose.position.y) for m in probe.odom])
    assert stamps.size, 'no odometry'
    nearest = np.full(stamps.size, np.inf)
    for index, (_, _, radius) in enumerate(player.samples[-1][1]):
        centers = player.position_at(index, stamps)
        nearest = np.minimum(nearest, np.hypot(*(poses - centers).T) - radius)
    return nearest - ROBOT_RADIUS


def ramp(t, t0, t1, a, b):
    """Return a + (b - a) * the fraction of [t0, t1] elapsed at t (clamped to [a, b])."""
    return a + (b - a) * min(max((t - t0) / (t1 - t0), 0.0), 1.0)


# ----------------------------------------------------------------- the scenarios
# Robot (-6, 0) -> (6, 0) at 2 m/s: it would pass x = 0 about 3 s after the goal.

def crossing(t):
    """Cross the line at x = 0 at 1 m/s (y -3 -> 6), about when the robot gets there."""
    return [(0.0, ramp(t, 0.0, 9.0, -3.0, 6.0), 0.5)]


def head_on(t):
    """Come down the robot's line at 0.5 m/s (x 5 -> -4), on it all the way."""
    return [(ramp(t, 0.0, 18.0, 5.0, -4.0), 0.0, 0.5)]


def fast_crossing(t):
    """
    Cross at 6 m/s (3 x max_speed) at x = 1.5, 2.75 s after the goal (the robot near x = -0.5).

    A robot cannot outrun an obstacle that chases it, nor dodge one that is faster than it
    and aims at it; a reasonable planner can avoid one that crosses its way ahead of it by
    holding back.  This one enters the influence distance from the side, crosses the robot's
    line about 2 m ahead of it (so the field pushes the robot back, away from its path) and
    leaves.
    """
    return [(1.5, ramp(t, 1.25, 4.25, -8.0, 10.0), 0.4)]


def fast_overtaking(t):
    """
    Overtake the robot at 6 m/s on a lane 1.2 m beside its line (x -9 -> 9).

    Faster than the robot, from behind: the robot cannot outrun it, but it never enters the
    robot's line, so a robot that does not swerve towards it is safe (0.5 m of clearance).
    """
    return [(ramp(t, 1.0, 4.0, -9.0, 9.0), 1.2, 0.4)]


def overtaken_on_the_line(t):
    """
    Move slowly (0.3 m/s) along the robot's line ahead of it (x 3 -> 5.2), then stand.

    The robot catches up with it near the goal, where the improved APF's repulsion fades, and
    passes it close, beside it and in front of it, while it still moves (until 7.3 s); it
    stops 0.2 m (body to body) short of the goal.
    """
    return [(ramp(t, 0.0, 2.2 / 0.3, 3.0, 5.2), 0.0, 0.3)]


#: A pillar centred on the workspace boundary (radius 10), 1.5 m inside it.
PILLAR = (0.0, -10.0, 1.5)
#: The moving obstacle swings on an arc about the pillar's centre, 0.3 m off the pillar
#: (closer than 2 robot_radius: the planning world merges them); its top, 7.3 m below the
#: centre, touches the body of a robot on the line y = -7 when it is right below it.
ARC, SWING_RADIUS = 2.2, 0.5


def beside_the_pillar(t):
    """Swing from 30 to 150 degrees on the arc and back (0.5 rad/s, 1.15 m/s at most)."""
    angle = math.radians(90.0 - 60.0 * math.cos(0.5 * t))
    return [PILLAR, (PILLAR[0] + ARC * math.cos(angle), PILLAR[1] + ARC * math.sin(angle),
                     SWING_RADIUS)]


# ----------------------------------------------------------------- the tests
def check(result):
    """Assert that the goal was reached and the body never touched an obstacle."""
    clearances, states, report = result
    assert states[-1] == 'reached', report
    assert clearances.min() > 0.0, f'the body touched an obstacle: {report}'


def test_an_obstacle_crossing_the_robots_line_is_avoided_and_the_goal_reached(run):
    check(run((-6.0, 0.0), (6.0, 0.0), crossing))


def test_a_head_on_obstacle_is_avoided_and_the_goal_reached(run):
    check(run((-6.0, 0.0), (6.0, 0.0), head_on))


def test_an_obstacle_crossing_ahead_faster_than_the_robot_is_avoided(run):
    check(run((-6.0, 0.0), (6.0, 0.0), fast_crossing))


def test_an_obstacle_overtaking_faster_than_the_robot_on_a_lane_beside_it_is_avoided(run):
    check(run((-6.0, 0.0), (6.0, 0.0), fast_overtaking))


def test_an_obstacle_moving_beside_a_pillar_on_the_workspace_boundary_is_avoided(run):
    check(run((-6.0, -7.0), (6.0, -7.0), beside_the_pillar))


def test_a_slow_obstacle_overtaken_on_the_robots_line_keeps_off_the_body(run):
    # The issue: with robot_radius 0.3 such an obstacle came to 0.285 m of the robot's centre.
    check(run((-6.0, 0.0), (6.0, 0.0), overtaken_on_the_line))
