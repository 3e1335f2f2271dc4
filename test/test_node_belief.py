# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
The lidar belief on the topics: the node on LaserScan alone, planning on the grid.

The lidar of test_node_lidar.py (ray-cast at 10 Hz from the odom pose) feeds a node with
``obstacle_sources: [scan]`` and ``navigation.function: grid``: it plans on the rolling
window of its scans (navigation/scan_belief.py), built beside the loop, holds in planning
until the goal's first field is ready, publishes the window on ~/belief, and reaches the goal
without the body touching a real shape.
"""

from nav_msgs.msg import OccupancyGrid
import numpy as np
import pytest

from ros_harness import LATCHED
from test_node_lidar import CLUTTER, lidar_node, true_clearance, wait_reached

pytestmark = pytest.mark.usefixtures('ros_context')


def test_the_node_on_a_lidar_alone_plans_on_its_belief_and_reaches_the_goal(tmp_path):
    node, probe = lidar_node(tmp_path, CLUTTER, (-3.5, -3.5), navigation__function='grid',
                             grid__window_size='8.0')
    beliefs = []
    probe.node.create_subscription(OccupancyGrid, f'{probe.node_path}/belief', beliefs.append,
                                   LATCHED)
    try:
        probe.wait_state('idle')
        probe.send_goal(3.5, 3.0)
        wait_reached(node, probe, 90)
        points = np.array([[o.pose.pose.position.x, o.pose.pose.position.y]
                           for o in probe.odom])
        assert true_clearance(points, CLUTTER) > 0.0
        # the planning grid is the lidar window (8 m at 0.05 m), and it moved with the robot
        assert beliefs and {(b.info.width, b.info.height) for b in beliefs} == {(160, 160)}
        assert len({(b.info.origin.position.x, b.info.origin.position.y) for b in beliefs}) > 1
        assert 'robot_covered' not in probe.states
    finally:
        node.stop()
        probe.destroy()
