# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
The node in a building: on its map (obstacle_sources map), and on a lidar alone.

A generated building of rooms and doorways (sim/map_worlds.py, not one of the shared maps)
is published once, as map_server does; the simulated robot crosses it to a goal in another
room, and its body never touches a wall (every odom pose checked against the map's cells);
a bad map is refused with a warning naming the fault and the last good map stays in force.
Lidar only (obstacle_sources scan, no map): the test plays a TurtleBot3's LDS-01 (360 beams,
0.12-3.5 m, 10 Hz) ray-cast on the building from the newest odom pose; the node plans on its
belief of what the scans saw and crosses the same building without touching.
"""

from array import array
import math
import time

import numpy as np
import pytest
from nav_msgs.msg import OccupancyGrid

from apf_planner.sim.grid_clearance import true_clearance
from apf_planner.sim.grid_lidar import (LDS01_BEAMS, LDS01_RANGE_MAX, LDS01_RANGE_MIN,
                                        simulate_grid_scan)
from apf_planner.sim.map_worlds import rooms_and_doorways
from apf_planner.ros.inputs import THROTTLE
from ros_harness import NodeProcess, Probe, write_params
from test_node_lidar import Lidar

RADIUS = 0.22
BUILDING = rooms_and_doorways(7)

pytestmark = pytest.mark.usefixtures('ros_context')


def centre(box):
    x0, y0, x1, y1 = box
    return (x0 + x1) / 2.0, (y0 + y1) / 2.0


def map_message(grid, frame_id='map', resolution=None, data=None) -> OccupancyGrid:
    message = OccupancyGrid()
    message.header.frame_id = frame_id
    message.info.resolution = float(grid.resolution if resolution is None else resolution)
    message.info.height, message.info.width = (int(n) for n in grid.shape)
    message.info.origin.position.x, message.info.origin.position.y = grid.origin
    message.info.origin.orientation.w = 1.0
    message.data = array('b', grid.data.tobytes()) if data is None else data
    return message


def map_node(tmp_path, kinematics='holonomic'):
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
    start = centre(BUILDING.start_region)
    params = write_params(tmp_path, 'map.yaml', obstacle_sources='[map]',
                          robot_radius=str(RADIUS), obstacles__x='[]', obstacles__y='[]',
                          obstacles__radius='[]', start=f'[{start[0]}, {start[1]}]',
                          control_rate='50.0', max_speed='1.0', goal='[]',
                          robot__kinematics=kinematics, visualization_rate='5.0')
    node = NodeProcess(['--params-file', params])
    probe = Probe()
    latched = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)
    publisher = probe.node.create_publisher(OccupancyGrid, 'map', latched)
    return node, probe, publisher


@pytest.mark.parametrize('kinematics', ['holonomic', 'differential'])
def test_the_node_crosses_a_building_on_its_map_without_touching(tmp_path, kinematics):
    node, probe, publisher = map_node(tmp_path, kinematics)
    try:
        probe.wait_state('idle')
        publisher.publish(map_message(BUILDING.grid))
        node.wait_for_output(r'map: \d+ x \d+ cells')
        probe.send_goal(*centre(BUILDING.goal_region))
        probe.wait_state('reached', timeout=120)
        points = np.array([[o.pose.pose.position.x, o.pose.pose.position.y]
                           for o in probe.odom])
        assert len(points) > 100
        assert true_clearance(BUILDING.grid, RADIUS, points).min() >= 0.0
    finally:
        node.stop()
        probe.destroy()


def test_a_bad_map_is_refused_with_its_fault_and_the_good_one_stays(tmp_path):
    node, probe, publisher = map_node(tmp_path)
    try:
        probe.wait_state('idle')
        publisher.publish(map_message(BUILDING.grid, resolution=0.0))
        node.wait_for_output('map: resolution 0 is not a positive number: map unused')
        time.sleep(THROTTLE)  # the refusals' warning is throttled
        publisher.publish(map_message(BUILDING.grid, frame_id='odom'))
        node.wait_for_output("map: frame_id 'odom'")
        publisher.publish(map_message(BUILDING.grid))
        node.wait_for_output(r'map: \d+ x \d+ cells')
        time.sleep(THROTTLE)
        publisher.publish(map_message(BUILDING.grid, data=array('b', [0] * 10)))
        node.wait_for_output('map: 10 cells of data for width x height')
        probe.send_goal(*centre(BUILDING.goal_region))
        probe.wait_state('reached', timeout=120)  # on the good map, kept
    finally:
        node.stop()
        probe.destroy()


@pytest.mark.parametrize('kinematics', ['holonomic', 'differential'])
def test_the_node_on_a_lidar_alone_crosses_the_building_without_touching(tmp_path, kinematics):
    grid = BUILDING.grid
    start, goal = centre(BUILDING.start_region), centre(BUILDING.goal_region)
    width, height = grid.size
    middle = (grid.origin[0] + width / 2.0, grid.origin[1] + height / 2.0)
    params = write_params(tmp_path, 'lidar_building.yaml', obstacle_sources='[scan]',
                          robot_radius=str(RADIUS), obstacles__x='[]', obstacles__y='[]',
                          obstacles__radius='[]', start=f'[{start[0]}, {start[1]}]',
                          workspace__center=f'[{middle[0]}, {middle[1]}]',
                          workspace__radius=str(math.hypot(width, height) / 2.0 + 1.0),
                          control_rate='50.0', max_speed='0.5', goal='[]',
                          robot__kinematics=kinematics, visualization_rate='5.0')
    node = NodeProcess(['--params-file', params])
    probe = Probe()
    Lidar(probe, None, cast=lambda pose: simulate_grid_scan(grid, pose),  # an LDS-01
          geometry=(LDS01_BEAMS, 0.0, LDS01_RANGE_MIN, LDS01_RANGE_MAX))
    try:
        probe.wait_state('idle')
        probe.send_goal(*goal)
        probe.wait_state('reached', timeout=240)
        points = np.array([[o.pose.pose.position.x, o.pose.pose.position.y]
                           for o in probe.odom])
        assert math.dist(points[-1], goal) < 0.2
        assert true_clearance(grid, RADIUS, points).min() >= 0.0
    finally:
        node.stop()
        probe.destroy()
