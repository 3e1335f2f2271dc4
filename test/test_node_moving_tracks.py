# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
Topic-level tests of the node's tracks (tracking.enabled, the default): moving markers.

The probe publishes an obstacle crossing the robot's line as markers with a stable (ns, id)
and their header stamps at OBSTACLE_RATE Hz (ros_harness.ObstaclePlayer, stamped) while the
node runs its simulated robot with robot_radius 0.3.  The body must never touch the
obstacle where it really was at each odom stamp (test_moving_obstacles.body_clearances),
and the node must draw the track's velocity on ``markers`` (namespace ``tracks``, ARROW),
deleting the arrow when the track is gone.
"""

import numpy as np
import pytest
from visualization_msgs.msg import Marker

from ros_harness import NodeProcess, ObstaclePlayer, Probe
from test_moving_obstacles import body_clearances, compress, ramp, ROBOT_RADIUS

CONTROL_RATE = 50.0
MAX_SPEED = 2.0          # m/s
OBSTACLE_RATE = 20.0     # Hz
TIMEOUT = 40.0           # s until reached

pytestmark = pytest.mark.usefixtures('ros_context')


def crossing(t):
    """Cross the robot's line x = 0 upwards at 1 m/s (y -3 -> 6)."""
    return [(0.0, ramp(t, 0.0, 9.0, -3.0, 6.0), 0.5)]


def fast_crossing(t):
    """Cross at 2 m/s (the robot's speed) at x = 1 from y = -6, about when the robot is there."""
    return [(1.0, ramp(t, 0.0, 7.0, -6.0, 8.0), 0.5)]


def arrows(probe, action):
    """Return the tracks markers with ``action`` that the probe received so far."""
    return [m for array in probe.markers for m in array.markers
            if m.ns == 'tracks' and m.action == action]


@pytest.fixture
def node(request):
    """Start the node at (-6, 0) in an empty room; return (node, probe)."""
    process = NodeProcess([
        '-p', f'control_rate:={CONTROL_RATE}', '-p', f'max_speed:={MAX_SPEED}',
        '-p', f'robot_radius:={ROBOT_RADIUS}', '-p', 'visualization_rate:=10.0',
        '-p', 'start:=[-6.0, 0.0]', '-p', 'goal:=[]',
        '-p', 'obstacles.x:=[]', '-p', 'obstacles.y:=[]', '-p', 'obstacles.radius:=[]'])
    request.addfinalizer(process.stop)
    probe = Probe()
    request.addfinalizer(probe.destroy)
    probe.wait_state('idle')
    return process, probe


@pytest.mark.parametrize('trajectory, speed', [(crossing, 1.0), (fast_crossing, 2.0)],
                         ids=['crossing', 'fast_crossing'])
def test_a_tracked_crossing_obstacle_is_avoided_and_its_velocity_drawn(node, trajectory, speed):
    process, probe = node
    player = ObstaclePlayer(probe, trajectory, OBSTACLE_RATE, stamped=True)
    process.wait_for_output(r'obstacles: 1 received')
    probe.send_goal(6.0, 0.0)
    player.start()
    try:
        probe.wait_state('reached', timeout=TIMEOUT)
    finally:
        player.stop()
        clearances = body_clearances(probe, player)
        report = (f'min clearance {clearances.min():.4f} m over {clearances.size} odom poses; '
                  f'states {compress(probe.states)}')
        print(report)
    assert clearances.min() > 0.0, f'the body touched the obstacle: {report}'
    drawn = arrows(probe, Marker.ADD)
    assert drawn, 'no tracks arrow on markers'
    velocities = np.array([(m.points[1].x - m.points[0].x, m.points[1].y - m.points[0].y)
                           for m in drawn])
    assert np.median(velocities[:, 1]) == pytest.approx(speed, abs=0.15)  # 1 s of motion
    assert np.all(np.abs(velocities[:, 0]) < 0.3)
    # the set without the obstacle: its track is gone, and so is its arrow
    ids = {m.id for m in drawn}
    probe.send_obstacles([])
    probe.spin_until(lambda: ids & {m.id for m in arrows(probe, Marker.DELETE)},
                     what='a DELETE of the tracks arrow')
