# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""The world's markers (markers.py): what RViz is sent, read back from the wire."""

import math

import numpy as np
import pytest
from rclpy.serialization import deserialize_message
from visualization_msgs.msg import Marker, MarkerArray

from apf_planner.ros.visualization import MAX_DRAWN, moving_array, world_array
from apf_planner.world.world import World


def decoded(data: bytes) -> list:
    return deserialize_message(data, MarkerArray).markers


def world(n: int, radius: float = 100.0) -> World:
    return World((0.0, 0.0), radius, [(3.0 * i - 40.0, 0.0) for i in range(n)], [1.0] * n, 0.2)


def test_every_obstacle_is_a_cylinder_with_its_influence_disc_and_the_workspace_a_ring():
    markers = decoded(world_array(world(3), 2.0, 'map')[0])
    kinds = [(m.ns, m.id, m.type, m.action) for m in markers]
    assert kinds == [('obstacles', i, Marker.CYLINDER, Marker.ADD) for i in range(3)] + \
        [('influence', i, Marker.CYLINDER, Marker.ADD) for i in range(3)] + \
        [('workspace', 0, Marker.LINE_STRIP, Marker.ADD)]
    obstacle, influence = markers[1], markers[4]
    assert (obstacle.pose.position.x, obstacle.scale.x, obstacle.scale.y) == (-37.0, 2.0, 2.0)
    assert influence.scale.x == 2.0 * (1.0 + 0.2 + 2.0)
    assert all(m.header.frame_id == 'map' for m in markers)
    ring = np.array([[p.x, p.y] for p in markers[-1].points])
    np.testing.assert_allclose(np.hypot(*ring.T), 100.0)


def test_the_ids_that_went_away_are_deleted():
    _, counts = world_array(world(5), 2.0, 'map', scan_circles=(np.zeros((2, 2)), [1.0, 1.0]))
    markers = decoded(world_array(world(2), 2.0, 'map', previous=counts)[0])
    deleted = sorted((m.ns, m.id) for m in markers if m.action == Marker.DELETE)
    assert deleted == [('influence', 2), ('influence', 3), ('influence', 4),
                       ('obstacles', 2), ('obstacles', 3), ('obstacles', 4),
                       ('scan_obstacles', 0), ('scan_obstacles', 1)]


def test_at_most_max_drawn_obstacles_are_drawn():
    markers = decoded(world_array(world(MAX_DRAWN + 20, 1e4), 2.0, 'map')[0])
    assert sum(m.ns == 'obstacles' for m in markers) == MAX_DRAWN


def test_the_moving_parts_are_the_robot_its_mode_the_goal_and_finite_force_arrows():
    forces = {'attractive': (3.0, 4.0), 'repulsive': (float('nan'), 0.0), 'total': (0.5, 0.0)}
    data, keys = moving_array((1.0, 2.0), (5.0, 6.0), forces, 'moving (apf, k = 3)', 'map',
                              (7, 8), yaw=0.5)
    markers = {(m.ns, m.id): m for m in decoded(data)}
    assert set(markers) == set(keys) == {('robot', 0), ('mode', 0), ('goal', 0), ('forces', 0),
                                         ('forces', 2)}
    assert markers[('mode', 0)].text == 'moving (apf, k = 3)'
    assert markers[('robot', 0)].header.stamp.sec == 7
    assert markers[('robot', 0)].pose.orientation.z == pytest.approx(math.sin(0.25))
    arrow = markers[('forces', 0)].points
    assert (arrow[1].x - arrow[0].x, arrow[1].y - arrow[0].y) == pytest.approx((1.2, 1.6))


def test_the_moving_parts_that_went_away_are_deleted():
    _, keys = moving_array((0.0, 0.0), (1.0, 1.0), {'attractive': (1.0, 0.0),
                                                    'repulsive': (0.0, 1.0),
                                                    'total': (1.0, 1.0)}, 'moving', 'map', (0, 0))
    markers = decoded(moving_array((0.0, 0.0), None, None, 'idle', 'map', (0, 0),
                                   previous=keys)[0])
    assert sorted((m.ns, m.id) for m in markers if m.action == Marker.DELETE) == [
        ('forces', 0), ('forces', 1), ('forces', 2), ('goal', 0)]


def test_each_moving_track_is_an_arrow_along_its_velocity_and_a_gone_one_is_deleted():
    tracks = (np.array([4, 9]), np.array([[1.0, 2.0], [3.0, -1.0]]),
              np.array([[0.5, 0.0], [0.0, -1.5]]))
    data, keys = moving_array((0.0, 0.0), None, None, 'moving', 'map', (0, 0), tracks=tracks)
    arrows = {m.id: m for m in decoded(data) if m.ns == 'tracks'}
    assert sorted(arrows) == [4, 9] and {('tracks', 4), ('tracks', 9)} <= keys
    assert all(m.type == Marker.ARROW and m.action == Marker.ADD for m in arrows.values())
    tail, tip = arrows[9].points
    assert (tail.x, tail.y, tip.x - tail.x, tip.y - tail.y) == pytest.approx((3.0, -1.0, 0.0,
                                                                              -1.5))
    data, _ = moving_array((0.0, 0.0), None, None, 'moving', 'map', (0, 0), previous=keys,
                           tracks=tuple(a[1:] for a in tracks))
    markers = [(m.ns, m.id, m.action) for m in decoded(data) if m.ns == 'tracks']
    assert markers == [('tracks', 4, Marker.DELETE), ('tracks', 9, Marker.ADD)]


def test_at_most_max_tracks_arrows_are_drawn():
    n = 30
    tracks = (np.arange(n), np.zeros((n, 2)), np.ones((n, 2)))
    data, _ = moving_array((0.0, 0.0), None, None, 'moving', 'map', (0, 0), tracks=tracks,
                           max_tracks=7)
    assert sum(m.ns == 'tracks' for m in decoded(data)) == 7
