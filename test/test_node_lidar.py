# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
Obstacles from the robot's own lidar: the node on LaserScan alone.

The test plays a lidar: it ray-casts a world of pillars and boxes inside square room walls
from the pose on odom (scan_simulation.py) and publishes a LaserScan at 10 Hz, best effort, as
lidar drivers do.  The node, with ``obstacle_sources: [scan]`` and no other obstacle input,
must reach its goals without the robot's body (robot_radius 0.2) touching a real shape.
"""

from array import array
import math
import re
import time

from builtin_interfaces.msg import Time
import numpy as np
import pytest
from rclpy.qos import qos_profile_sensor_data
from sensor_msgs.msg import LaserScan
from visualization_msgs.msg import Marker

from apf_planner.sim.scan_simulation import box_edges, room_edges, simulate_scan
from ros_harness import first_zero_after, NodeProcess, norm, Probe, write_params

ROBOT_RADIUS = 0.2
ROOM = 5.0  # the walls of [-5, 5]^2 reach into the workspace disk of radius 6
BEAMS, RANGE_MIN, RANGE_MAX = 360, 0.1, 12.0
CLUTTER = {'circles': [(0.5, 0.8, 0.4), (-2.0, 2.0, 0.5), (2.0, -0.5, 0.35)],
           'boxes': [(1.5, -3.0, 2.5, -2.0), (-1.0, -1.5, -0.4, -0.9)]}
#: A U of boxes opening towards the start: the APF's local minimum, which the hybrid escapes.
U_TRAP = {'circles': [],
          'boxes': [(0.6, -1.6, 0.9, 1.6), (-1.2, 1.3, 0.9, 1.6), (-1.2, -1.6, 0.9, -1.3)]}


pytestmark = pytest.mark.usefixtures('ros_context')


class Lidar:
    """Ray-cast the world from the newest odom pose; publish a LaserScan at 10 Hz."""

    def __init__(self, probe: Probe, world: dict, lag: int = 0, cast=None,
                 geometry=(BEAMS, -math.pi, RANGE_MIN, RANGE_MAX)):
        """
        Publish best effort on scan, in base_scan, stamped ``lag`` s before the odom.

        ``cast(pose)`` gives the ranges (default: ``world`` ray-cast by scan_simulation);
        ``geometry``: (beams, angle_min, range_min, range_max) of the scan over a full turn.
        """
        self.world, self.probe, self.lag = world, probe, lag
        self.cast = cast or (lambda pose: simulate_scan(
            pose, world['circles'], world['boxes'], ROOM, BEAMS, RANGE_MIN, RANGE_MAX))
        self.geometry = geometry
        self.publisher = probe.node.create_publisher(LaserScan, probe.prefix + 'scan',
                                                     qos_profile_sensor_data)
        probe.node.create_timer(0.1, self._tick)

    def _tick(self) -> None:
        if not self.probe.odom:
            return
        odom = self.probe.odom[-1]
        pose = odom.pose.pose
        yaw = 2.0 * math.atan2(pose.orientation.z, pose.orientation.w)
        ranges = self.cast((pose.position.x, pose.position.y, yaw))
        beams, angle_min, range_min, range_max = self.geometry
        increment = 2.0 * math.pi / beams
        message = LaserScan(angle_min=angle_min, angle_max=angle_min + 2.0 * math.pi - increment,
                            angle_increment=increment, range_min=range_min,
                            range_max=range_max)
        message.header.frame_id = 'base_scan'
        stamp = odom.header.stamp  # the scan is taken at the pose of odom
        message.header.stamp = Time(sec=stamp.sec - self.lag, nanosec=stamp.nanosec)
        message.ranges = [float(r) for r in ranges]
        self.publisher.publish(message)


def true_clearance(points: np.ndarray, world: dict) -> float:
    """Smallest distance from the robot centres to a real shape, minus the robot radius."""
    best = np.inf
    for x, y, r in world['circles']:
        best = min(best, float(np.min(np.hypot(points[:, 0] - x, points[:, 1] - y)) - r))
    edges = np.concatenate([box_edges(world['boxes']).reshape(-1, 2, 2),
                            room_edges(ROOM).reshape(-1, 2, 2)])
    a, b = edges[:, 0][None], edges[:, 1][None]
    q = points[:, None, :]
    t = np.clip(np.sum((q - a) * (b - a), -1) / np.sum((b - a) ** 2, -1), 0.0, 1.0)
    distance = np.linalg.norm(q - (a + t[..., None] * (b - a)), axis=-1)
    return min(best, float(distance.min())) - ROBOT_RADIUS


def wait_reached(node, probe, timeout):
    """Wait for state reached; on a time-out, show what the node said."""
    try:
        probe.wait_state('reached', timeout=timeout)
    except AssertionError as error:
        raise AssertionError(f'{error} (odom {len(probe.odom)}, cmd_vel {len(probe.cmd_vel)}, '
                             f'markers {len(probe.markers)}, paths {len(probe.paths)})'
                             f'\n{node.output()[-3000:]}') from None


def lidar_node(tmp_path, world: dict, start, kinematics='holonomic', lag=0, **values):
    params = write_params(tmp_path, 'lidar.yaml', obstacle_sources='[scan]',
                          robot_radius=str(ROBOT_RADIUS), workspace__radius='6.0',
                          obstacles__x='[]', obstacles__y='[]', obstacles__radius='[]',
                          start=f'[{start[0]}, {start[1]}]', control_rate='50.0',
                          max_speed='1.5', obstacle_timeout='0.5',
                          robot__kinematics=kinematics, visualization_rate='5.0', **values)
    node = NodeProcess(['--params-file', params])
    probe = Probe()
    Lidar(probe, world, lag)
    return node, probe


@pytest.mark.parametrize('kinematics, goal', [('holonomic', (3.5, 3.0)),
                                              ('holonomic', (-3.8, 3.2)),
                                              ('differential', (-3.8, 3.2))])
def test_the_node_on_a_lidar_alone_reaches_the_goal_without_touching(tmp_path, kinematics,
                                                                     goal):
    node, probe = lidar_node(tmp_path, CLUTTER, (-3.5, -3.5), kinematics)
    try:
        probe.wait_state('idle')
        probe.send_goal(*goal)
        wait_reached(node, probe, 60)
        points = np.array([[o.pose.pose.position.x, o.pose.pose.position.y]
                           for o in probe.odom])
        assert true_clearance(points, CLUTTER) > 0.0
        assert 'robot_covered' not in probe.states
    finally:
        node.stop()
        probe.destroy()


def test_the_hybrid_escapes_a_u_trap_made_of_boxes_seen_by_the_lidar(tmp_path):
    node, probe = lidar_node(tmp_path, U_TRAP, (-3.0, 0.0))
    try:
        probe.wait_state('idle')
        probe.send_goal(3.0, 0.0)
        wait_reached(node, probe, 90)
        points = np.array([[o.pose.pose.position.x, o.pose.pose.position.y]
                           for o in probe.odom])
        assert true_clearance(points, U_TRAP) > 0.0
    finally:
        node.stop()
        probe.destroy()


def test_a_scan_in_another_frame_is_refused_with_a_warning(tmp_path):
    params = write_params(tmp_path, 'lidar.yaml', obstacle_sources='[scan]',
                          scan__frame_id='laser', goal='[3.0, 3.0]')
    node = NodeProcess(['--params-file', params])
    probe = Probe()
    Lidar(probe, CLUTTER)
    try:
        probe.spin_until(lambda: "scan: frame_id 'base_scan' is not scan.frame_id 'laser'"
                         in node.output(), what='the frame warning')
        probe.wait_state('obstacles_stale')
        node.wait_for_output('waiting for the first scan')
    finally:
        node.stop()
        probe.destroy()


def test_a_lidar_that_stops_publishing_stops_the_robot(tmp_path):
    node, probe = lidar_node(tmp_path, CLUTTER, (-3.5, -3.5))
    try:
        probe.wait_state('idle')
        probe.send_goal(3.5, 3.0)
        probe.wait_state('moving')
        for timer in list(probe.node.timers):
            probe.node.destroy_timer(timer)
        probe.wait_state('obstacles_stale', timeout=3.0)
        node.wait_for_output(r'no scan for more than obstacle_timeout = 0.5 s')
    finally:
        node.stop()
        probe.destroy()


def test_a_scan_stamped_30_s_old_is_refused_and_the_robot_never_moves(tmp_path):
    """The stamp rule: placed at the oldest kept pose, the pillars would be metres off."""
    node, probe = lidar_node(tmp_path, CLUTTER, (-3.5, -3.5), lag=30)
    try:
        probe.wait_state('idle')
        probe.send_goal(3.5, 3.0)
        probe.wait_state('obstacles_stale')
        refused = re.compile(r'scan: stamped 30\.\d{3} s before now, before the pose history '
                             r'\(its oldest pose: \d+\.\d{3} s before now\): scan unused')
        probe.spin_until(lambda: refused.search(node.output()), what='the stamp warning')
        probe.spin_until(lambda: len(probe.cmd_vel) >= 50, what='50 cmd_vel')
        assert all(norm(twist) == 0.0 and twist.angular.z == 0.0 for twist in probe.cmd_vel)
        assert probe.states[-1] == 'obstacles_stale' and 'moving' not in probe.states
        node.wait_for_output('waiting for the first scan')
    finally:
        node.stop()
        probe.destroy()


def test_with_the_receive_time_the_scans_of_a_lidar_of_another_clock_are_used(tmp_path):
    """The scans are placed at their receipt (driving past obstacles so: test_navigator.py)."""
    node, probe = lidar_node(tmp_path, CLUTTER, (-3.5, -3.5), lag=30,
                             scan__time_source='receive')
    try:
        probe.wait_state('idle')
        probe.send_goal(3.5, 3.0)
        probe.wait_state('moving')
        assert 'scan unused' not in node.output()
    finally:
        node.stop()
        probe.destroy()


def test_a_scan_of_a_million_beams_is_refused_undecoded_and_the_node_keeps_ticking(tmp_path):
    """The scan size rule: refused from its length; the robot stops as for stale data."""
    node, probe = lidar_node(tmp_path, CLUTTER, (-3.5, -3.5))
    huge = LaserScan(angle_min=-math.pi, angle_increment=2.0 * math.pi / 10 ** 6,
                     range_min=RANGE_MIN, range_max=RANGE_MAX)
    huge.header.frame_id = 'base_scan'
    huge.ranges = array('f', bytes(4 * 10 ** 6))
    try:
        probe.wait_state('idle')
        probe.send_goal(3.5, 3.0)
        probe.wait_state('moving')
        for timer in list(probe.node.timers):  # the lidar now sends only huge scans
            probe.node.destroy_timer(timer)
        scan_pub = probe.node.create_publisher(LaserScan, 'scan', qos_profile_sensor_data)
        probe.node.create_timer(0.2, lambda: scan_pub.publish(huge))
        probe.spin_until(lambda: 'more than 804096 (at most 100000 beams): refused before '
                         'decoding, scan unused' in node.output(), what='the size warning')
        probe.wait_state('obstacles_stale', timeout=5.0)
        ticks = first_zero_after(probe, len(probe.cmd_vel))  # cmd_vel may trail the state
        probe.spin_until(lambda: len(probe.cmd_vel) >= ticks + 20, what='20 more cmd_vel')
        assert all(norm(t) == 0.0 for t in probe.cmd_vel[ticks:])
        assert node.process.poll() is None and 'Traceback' not in node.output()
    finally:
        node.stop()
        probe.destroy()


def test_a_pillar_the_lidar_sees_moving_is_tracked_and_drawn(tmp_path):
    """tracking.scan: a round object crossing the view gets a track, drawn in ``tracks``."""
    world = {'circles': [(-4.4, -1.5, 0.25)], 'boxes': []}
    node, probe = lidar_node(tmp_path, world, (-3.5, -3.5))
    try:
        probe.wait_state('idle')
        started = time.monotonic()

        def move() -> None:  # along y = -1.5 at 1.2 m/s, 2 m from the robot at the closest
            x = -4.4 + 1.2 * min(time.monotonic() - started, 7.0)
            world['circles'][0] = (x, -1.5, 0.25)

        probe.node.create_timer(0.02, move)
        probe.spin_until(lambda: any(m.ns == 'tracks' and m.action == Marker.ADD
                                     for array in probe.markers for m in array.markers),
                         timeout=20.0, what='a tracks arrow')
        arrow = next(m for array in probe.markers for m in array.markers
                     if m.ns == 'tracks' and m.action == Marker.ADD)
        assert arrow.type == Marker.ARROW
        tail, head = arrow.points[0], arrow.points[1]
        assert head.x - tail.x > 0.6 and abs(head.y - tail.y) < 0.4  # 1 m per m/s, along +x
    finally:
        node.stop()
        probe.destroy()
