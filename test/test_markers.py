# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""The world's markers (markers.py): what RViz is sent, read back from the wire."""

import numpy as np
from rclpy.serialization import deserialize_message
from visualization_msgs.msg import Marker, MarkerArray

from apf_planner.markers import MAX_DRAWN, world_array
from apf_planner.world import World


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
