# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
The message -> core converters (conversions.py), fuzzed over every field.

No exception but MessageError leaves a converter; an obstacle message is judged marker by
marker (a bad marker is dropped alone and named, the rest is used); an ellipse is covered by
its circle; the last of a repeated (ns, id) wins; the CDR reader agrees with rclpy's decoding.
"""

import math
import re

from builtin_interfaces.msg import Duration, Time
from geometry_msgs.msg import Point, Pose, Quaternion
from hypothesis import given, HealthCheck, settings, strategies as st
from nav_msgs.msg import Odometry
import numpy as np
import pytest
from rclpy.serialization import deserialize_message, serialize_message
from sensor_msgs.msg import CompressedImage
from std_msgs.msg import ColorRGBA, Header
from visualization_msgs.msg import Marker, MarkerArray, MeshFile, UVCoordinate

from apf_planner.ros import cdr_reader as cdr
from apf_planner.ros import conversions, marker_obstacles
from apf_planner.ros.conversions import MessageError
from apf_planner.robot.plant import Pose2D, wrap_angle

FRAME = 'map'
SETTINGS = settings(derandomize=True, deadline=None, max_examples=150,
                    suppress_health_check=[HealthCheck.too_slow])
#: Serialized arrays with every field drawn are slower to make: fewer examples.
SERIALIZED = settings(SETTINGS, max_examples=60)

# ------------------------------------------------------------------ strategies
SPECIAL = st.sampled_from([math.nan, math.inf, -math.inf, 1e308, -1e308, 0.0, -0.0, 5e-324,
                           -1.0])
ANY_FLOAT = st.floats(allow_nan=True, allow_infinity=True) | SPECIAL
FLOAT32 = st.floats(width=32, allow_nan=True, allow_infinity=True)
INT32 = st.integers(-2 ** 31, 2 ** 31 - 1)
TEXT = st.text(st.characters(exclude_categories=('Cs',), exclude_characters='\x00'),
               max_size=12)  # a ROS string holds no NUL
FRAMES = st.sampled_from([FRAME, 'odom', '', '/map', 'map ', 'MAP']) | TEXT
TYPES = st.sampled_from([Marker.CYLINDER, Marker.SPHERE, Marker.CUBE, Marker.ARROW,
                         Marker.MESH_RESOURCE, Marker.TRIANGLE_LIST, 12, -1]) | INT32
ACTIONS = st.sampled_from([Marker.ADD, Marker.DELETE, Marker.DELETEALL, 1, 4, -1]) | INT32
COORDINATE = st.floats(-50.0, 50.0)
DIAMETER = st.floats(1e-3, 10.0)
NAMESPACES = st.sampled_from(['', 'a', 'b'])
IDS = st.integers(0, 3)


@st.composite
def extras(draw) -> dict:
    """Draw the fields an obstacle does not use, to exercise every part of the encoding."""
    point = st.builds(Point, x=ANY_FLOAT, y=ANY_FLOAT, z=ANY_FLOAT)
    color = st.builds(ColorRGBA, r=FLOAT32, g=FLOAT32, b=FLOAT32, a=FLOAT32)
    return dict(
        stamp=Time(sec=draw(INT32), nanosec=draw(st.integers(0, 2 ** 32 - 1))),
        z=draw(ANY_FLOAT), orientation=Quaternion(x=draw(ANY_FLOAT), w=draw(ANY_FLOAT)),
        scale_z=draw(ANY_FLOAT), color=draw(color),
        lifetime=Duration(sec=draw(INT32), nanosec=draw(st.integers(0, 2 ** 32 - 1))),
        frame_locked=draw(st.booleans()), points=draw(st.lists(point, max_size=3)),
        colors=draw(st.lists(color, max_size=3)), texture_resource=draw(TEXT),
        texture=CompressedImage(header=Header(frame_id=draw(TEXT)), format=draw(TEXT),
                                data=draw(st.binary(max_size=7))),
        uv_coordinates=draw(st.lists(st.builds(UVCoordinate, u=FLOAT32, v=FLOAT32),
                                     max_size=3)),
        text=draw(TEXT), mesh_resource=draw(TEXT),
        mesh_file=MeshFile(filename=draw(TEXT), data=draw(st.binary(max_size=5))),
        mesh_use_embedded_materials=draw(st.booleans()))


def marker(frame=FRAME, ns='', marker_id=0, marker_type=Marker.CYLINDER, action=Marker.ADD,
           x=0.0, y=0.0, sx=1.0, sy=1.0, more=None) -> Marker:
    """Return a Marker with the fields an obstacle uses (and any others in ``more``)."""
    more = more or {}
    result = Marker(header=Header(frame_id=frame, stamp=more.get('stamp', Time())), ns=ns,
                    id=marker_id, type=marker_type, action=action)
    result.pose.position.x, result.pose.position.y = x, y
    result.pose.position.z = more.get('z', 0.0)
    result.pose.orientation = more.get('orientation', Quaternion())
    result.scale.x, result.scale.y, result.scale.z = sx, sy, more.get('scale_z', 0.0)
    for name in ('color', 'lifetime', 'frame_locked', 'points', 'colors', 'texture_resource',
                 'texture', 'uv_coordinates', 'text', 'mesh_resource', 'mesh_file',
                 'mesh_use_embedded_materials'):
        if name in more:
            setattr(result, name, more[name])
    return result


GOOD = st.builds(marker, ns=NAMESPACES, marker_id=IDS,
                 marker_type=st.sampled_from([Marker.CYLINDER, Marker.SPHERE]),
                 x=COORDINATE, y=COORDINATE, sx=DIAMETER, sy=DIAMETER | st.just(0.0))
ANY = st.builds(marker, frame=FRAMES, ns=NAMESPACES | TEXT, marker_id=IDS | INT32,
                marker_type=TYPES, action=ACTIONS, x=COORDINATE | ANY_FLOAT,
                y=COORDINATE | ANY_FLOAT, sx=DIAMETER | ANY_FLOAT, sy=DIAMETER | ANY_FLOAT)


@st.composite
def bad_markers(draw) -> tuple:
    """Draw a marker that is not an obstacle, with the word its problem must contain."""
    good = draw(GOOD)
    fault = draw(st.sampled_from(['frame', 'type', 'action', 'x', 'y', 'scale.x',
                                  'scale.y']))
    if fault == 'frame':
        good.header.frame_id = draw(FRAMES.filter(lambda f: f != FRAME))
        return good, 'frame_id'
    if fault == 'type':
        good.type = draw(TYPES.filter(lambda t: t not in (Marker.CYLINDER, Marker.SPHERE)))
        return good, 'marker type'
    if fault == 'action':
        good.action = draw(ACTIONS.filter(lambda a: a not in (
            Marker.ADD, Marker.DELETE, Marker.DELETEALL)))
        return good, 'action'
    bad = st.sampled_from([math.nan, math.inf, -math.inf])
    if fault in ('x', 'y'):
        setattr(good.pose.position, fault, draw(bad))
        return good, 'position'
    if fault == 'scale.x':
        good.scale.x = draw(bad | st.sampled_from([0.0, -0.0, -1.0, -1e308]))
        return good, 'scale.x'
    good.scale.y = draw(bad | st.sampled_from([-1.0, -5e-324, -1e308]))
    return good, 'scale.y'


def circles(result) -> list:
    """Return the circles of a MarkerObstacles as [(x, y, r)]."""
    return [(float(x), float(y), float(r)) for (x, y), r in zip(result.centers, result.radii)]


def label(index: int, m: Marker) -> str:
    """Return how a problem names a marker."""
    return f"marker {index} (ns '{m.ns}', id {m.id})"


def is_obstacle(m: Marker) -> bool:
    """Return True for a marker that the module's rule makes a circle."""
    return (m.action == Marker.ADD and m.type in (Marker.CYLINDER, Marker.SPHERE)
            and m.header.frame_id == FRAME and math.isfinite(m.pose.position.x)
            and math.isfinite(m.pose.position.y) and math.isfinite(m.scale.x)
            and m.scale.x > 0.0 and math.isfinite(m.scale.y) and m.scale.y >= 0.0)


def model(markers) -> tuple:
    """Return (circles, indices named in problems, duplicates, keys) by the module's rules."""
    kept, named, duplicates = {}, [], 0
    for index, m in enumerate(markers):
        if m.action == Marker.DELETEALL:
            kept.clear()
        elif m.action == Marker.DELETE:
            pass
        elif not is_obstacle(m):
            named.append(index)
        else:
            key = (m.ns, m.id)
            duplicates += key in kept
            kept.pop(key, None)
            kept[key] = (m.pose.position.x, m.pose.position.y, max(m.scale.x, m.scale.y) / 2)
    return list(kept.values()), named, duplicates, list(kept)


# ------------------------------------------------------------------ obstacles_from_markers
def test_the_stamp_is_the_newest_of_the_kept_markers_and_zero_when_none_is_set():
    def at(seconds, **fields):
        return marker(more={'stamp': Time(sec=seconds)}, **fields)

    markers = [at(7, marker_id=1), at(9, marker_id=2), at(30, marker_type=Marker.ARROW),
               at(8, marker_id=1)]
    result = marker_obstacles.obstacles_from_markers(MarkerArray(markers=markers), FRAME)
    assert (result.keys, result.stamp) == ([('', 2), ('', 1)], 9.0)  # the ARROW is dropped
    unset = marker_obstacles.obstacles_from_markers(MarkerArray(markers=[marker()]), FRAME)
    assert unset.stamp == 0.0


@SETTINGS
@given(st.lists(ANY, max_size=8))
def test_every_marker_is_judged_by_the_rules_and_nothing_else_escapes(markers):
    result = marker_obstacles.obstacles_from_markers(MarkerArray(markers=markers), FRAME)
    expected, named, duplicates, keys = model(markers)
    assert circles(result) == expected
    assert result.keys == keys  # each kept circle's (ns, id), for the tracker
    assert len(result.problems) == len(named)
    for index, problem in zip(named, result.problems):
        assert problem.startswith(label(index, markers[index]) + ':')
    assert result.duplicates == duplicates
    assert np.all(np.isfinite(result.centers)) and np.all(result.radii > 0.0)


@SETTINGS
@given(st.lists(GOOD, max_size=5), bad_markers(), st.data())
def test_a_bad_marker_is_dropped_alone_and_named(goods, bad, data):
    bad, word = bad
    for i, m in enumerate(goods):
        m.ns, m.id = 'good', i  # no repeats among the good ones
    index = data.draw(st.integers(0, len(goods)))
    markers = goods[:index] + [bad] + goods[index:]
    result = marker_obstacles.obstacles_from_markers(MarkerArray(markers=markers), FRAME)
    assert circles(result) == [(m.pose.position.x, m.pose.position.y,
                                max(m.scale.x, m.scale.y) / 2) for m in goods]
    assert len(result.problems) == 1
    assert result.problems[0].startswith(label(index, bad) + ':')
    assert word in result.problems[0]


@SETTINGS
@given(COORDINATE, COORDINATE, DIAMETER, DIAMETER,
       st.floats(0.0, 2 * math.pi, exclude_max=True))
def test_the_circle_of_an_ellipse_covers_it(x, y, sx, sy, angle):
    result = marker_obstacles.obstacles_from_markers(
        MarkerArray(markers=[marker(x=x, y=y, sx=sx, sy=sy)]), FRAME)
    (cx, cy), r = result.centers[0], result.radii[0]
    assert (cx, cy, r) == (x, y, max(sx, sy) / 2)
    assert math.hypot(sx / 2 * math.cos(angle), sy / 2 * math.sin(angle)) <= r + 4 * math.ulp(r)


def test_a_zero_scale_y_is_a_circle_of_scale_x():
    result = marker_obstacles.obstacles_from_markers(
        MarkerArray(markers=[marker(sx=2.0, sy=0.0)]), FRAME)
    assert circles(result) == [(0.0, 0.0, 1.0)]


@SETTINGS
@given(st.lists(GOOD, min_size=1, max_size=6))
def test_the_last_marker_of_a_repeated_ns_and_id_wins(markers):
    for m in markers:
        m.ns, m.id = 'same', 7
    result = marker_obstacles.obstacles_from_markers(MarkerArray(markers=markers), FRAME)
    last = markers[-1]
    assert circles(result) == [(last.pose.position.x, last.pose.position.y,
                                max(last.scale.x, last.scale.y) / 2)]
    assert result.duplicates == len(markers) - 1 and not result.problems


def test_a_repeated_marker_takes_the_place_of_the_last_one_in_the_order():
    markers = [marker(ns='a', x=1.0), marker(ns='b', x=2.0), marker(ns='a', x=3.0)]
    result = marker_obstacles.obstacles_from_markers(MarkerArray(markers=markers), FRAME)
    assert [x for x, _, _ in circles(result)] == [2.0, 3.0]


@SETTINGS
@given(st.lists(GOOD, max_size=4), st.lists(GOOD, max_size=4))
def test_deleteall_clears_the_markers_before_it(before, after):
    for i, m in enumerate(after):
        m.ns, m.id = 'after', i
    markers = before + [marker(action=Marker.DELETEALL, marker_type=-5, frame='x')] + after
    result = marker_obstacles.obstacles_from_markers(MarkerArray(markers=markers), FRAME)
    assert len(result.radii) == len(after) and not result.problems


def test_delete_markers_are_ignored():
    markers = [marker(ns='a'), marker(ns='a', action=Marker.DELETE, x=math.nan)]
    result = marker_obstacles.obstacles_from_markers(MarkerArray(markers=markers), FRAME)
    assert len(result.radii) == 1 and not result.problems


def test_an_empty_array_has_no_obstacles():
    result = marker_obstacles.obstacles_from_markers(MarkerArray(), FRAME)
    assert result.centers.shape == (0, 2) and result.radii.shape == (0,)


# ------------------------------------------------------------------ serialized MarkerArrays
@SERIALIZED
@given(st.lists(ANY, max_size=6), st.lists(extras(), min_size=6, max_size=6))
def test_marker_count_reads_the_length_of_a_serialized_array(markers, more):
    for m, fields in zip(markers, more):
        marker_with(m, fields)
    assert cdr.marker_count(serialize_message(MarkerArray(markers=markers))) == \
        len(markers)


def marker_with(m: Marker, fields: dict) -> Marker:
    """Fill the fields an obstacle does not use."""
    filled = marker(m.header.frame_id, m.ns, m.id, m.type, m.action, m.pose.position.x,
                    m.pose.position.y, m.scale.x, m.scale.y, fields)
    for name in filled.get_fields_and_field_types():
        setattr(m, name, getattr(filled, name))
    return m


@SERIALIZED
@given(st.lists(ANY, max_size=6), st.lists(extras(), min_size=6, max_size=6))
def test_the_cdr_reader_agrees_with_the_decoded_message(markers, more):
    for m, fields in zip(markers, more):
        marker_with(m, fields)
    serialized = serialize_message(MarkerArray(markers=markers))
    fast = marker_obstacles.obstacles_from_serialized(
        serialized, FRAME, lambda data: deserialize_message(data, MarkerArray))
    slow = marker_obstacles.obstacles_from_markers(
        deserialize_message(serialized, MarkerArray), FRAME)
    np.testing.assert_array_equal(fast.centers, slow.centers)
    np.testing.assert_array_equal(fast.radii, slow.radii)
    assert (fast.problems, fast.duplicates) == (slow.problems, slow.duplicates)
    assert (fast.keys, fast.stamp) == (slow.keys, pytest.approx(slow.stamp, abs=1e-9))


@SERIALIZED
@given(st.lists(ANY, min_size=1, max_size=4), st.lists(extras(), min_size=4, max_size=4),
       st.data())
def test_a_truncated_or_corrupted_array_raises_only_message_error(markers, more, data):
    for m, fields in zip(markers, more):
        marker_with(m, fields)
    serialized = bytearray(serialize_message(MarkerArray(markers=markers)))
    if data.draw(st.booleans(), label='truncate'):
        serialized = serialized[:data.draw(st.integers(0, len(serialized) - 1))]
    else:
        for _ in range(data.draw(st.integers(1, 8))):
            at = data.draw(st.integers(2, len(serialized) - 1))
            serialized[at] = data.draw(st.integers(0, 255))
    if len(serialized) >= 2:
        serialized[1] = data.draw(st.sampled_from([0, 1]))  # little or big endian CDR

    def refuse(_):
        raise AssertionError('plain CDR must not need deserialize_message')

    try:
        count = cdr.marker_count(bytes(serialized))
        result = marker_obstacles.obstacles_from_serialized(bytes(serialized), FRAME, refuse)
    except MessageError as error:
        assert str(error).startswith('obstacles: ')
    else:
        assert count >= 0 and np.all(np.isfinite(result.centers))
        assert np.all(np.isfinite(result.radii)) and np.all(result.radii > 0.0)


def test_a_serialized_array_shorter_than_its_header_is_truncated():
    with pytest.raises(MessageError, match='truncated'):
        cdr.marker_count(b'\x00\x01\x00')


# ------------------------------------------------------------------ poses and odometry
@SETTINGS
@given(ANY_FLOAT, ANY_FLOAT, ANY_FLOAT)
def test_a_pose_gives_its_point_or_a_message_error_naming_it(x, y, z):
    pose = Pose()
    pose.position.x, pose.position.y, pose.position.z = x, y, z
    try:
        point = conversions.point_from_pose(pose, 'goal_pose')
    except MessageError as error:
        assert not (math.isfinite(x) and math.isfinite(y))
        assert str(error).startswith('goal_pose: position')
    else:
        assert point.tolist() == [x, y]


@SETTINGS
@given(ANY_FLOAT, ANY_FLOAT, ANY_FLOAT, ANY_FLOAT)
def test_any_quaternion_gives_a_yaw_or_a_message_error(x, y, z, w):
    q = Quaternion(x=x, y=y, z=z, w=w)
    try:
        yaw = conversions.yaw_from_quaternion(q, 'odom')
    except MessageError as error:
        assert 'not a unit quaternion' in str(error) and str(error).startswith('odom: ')
    else:
        assert math.isfinite(yaw) and -math.pi <= yaw <= math.pi


@SETTINGS
@given(st.floats(-math.pi, math.pi))
def test_the_yaw_of_a_rotation_about_z_is_its_angle(yaw):
    found = conversions.yaw_from_quaternion(conversions.quaternion_from_yaw(yaw), 'odom')
    assert abs(wrap_angle(found - yaw)) < 1e-12


@SETTINGS
@given(st.floats(-3.0, 3.0), st.floats(0.6, 1.4))
def test_the_yaw_of_an_accepted_quaternion_does_not_depend_on_its_norm(yaw, norm):
    q = conversions.quaternion_from_yaw(yaw)
    scaled = Quaternion(x=q.x * norm, y=q.y * norm, z=q.z * norm, w=q.w * norm)
    assert conversions.yaw_from_quaternion(scaled, 'odom') == pytest.approx(yaw, abs=1e-9)


@st.composite
def odometry(draw) -> Odometry:
    """Draw an odometry message with every field of its pose fuzzed."""
    message = Odometry(header=Header(frame_id=draw(FRAMES)), child_frame_id=draw(TEXT))
    position = message.pose.pose.position
    position.x, position.y, position.z = (draw(COORDINATE | ANY_FLOAT) for _ in range(3))
    yaw = draw(st.floats(-math.pi, math.pi))
    unit = conversions.quaternion_from_yaw(yaw)
    message.pose.pose.orientation = draw(st.just(unit) | st.builds(
        Quaternion, x=ANY_FLOAT, y=ANY_FLOAT, z=ANY_FLOAT, w=ANY_FLOAT))
    message.pose.covariance = draw(st.lists(ANY_FLOAT, min_size=36, max_size=36))
    message.twist.twist.linear.x = draw(ANY_FLOAT)
    return message


@SETTINGS
@given(odometry())
def test_odometry_gives_a_finite_pose_in_the_planning_frame_or_a_message_error(message):
    try:
        pose = conversions.pose_from_odometry(message, FRAME)
    except MessageError as error:
        assert re.match(r'odom: (frame_id|position|orientation)', str(error))
        position = message.pose.pose.position
        q = message.pose.pose.orientation
        norm = math.sqrt(sum(v * v for v in (q.x, q.y, q.z, q.w)))
        assert (message.header.frame_id != FRAME or not math.isfinite(position.x)
                or not math.isfinite(position.y) or not 0.5 < norm < 1.5)
    else:
        assert message.header.frame_id == FRAME
        assert isinstance(pose, Pose2D)
        assert all(math.isfinite(v) for v in (pose.x, pose.y, pose.yaw))
        assert (pose.x, pose.y) == (message.pose.pose.position.x, message.pose.pose.position.y)


def test_odometry_in_another_frame_is_refused_naming_both_frames():
    with pytest.raises(MessageError, match="frame_id 'odom' is not 'map'"):
        conversions.pose_from_odometry(Odometry(header=Header(frame_id='odom')), FRAME)


def test_a_scan_whose_geometry_is_broken_is_refused_not_taken_for_free_space():
    from sensor_msgs.msg import LaserScan
    good = LaserScan(angle_min=-math.pi, angle_increment=0.01, range_min=0.1, range_max=10.0)
    good.header.frame_id = 'base_scan'
    assert conversions.scan_problem(good, 'base_scan') is None
    for field, value in (('range_max', math.nan), ('angle_increment', math.nan),
                         ('angle_increment', 0.0), ('range_min', 20.0)):
        bad = LaserScan(angle_min=-math.pi, angle_increment=0.01, range_min=0.1,
                        range_max=10.0)
        bad.header.frame_id = 'base_scan'
        setattr(bad, field, value)
        assert 'do not describe a scan' in conversions.scan_problem(bad, 'base_scan'), field


def test_the_scan_size_rule_keeps_every_scan_of_max_beams_and_refuses_one_more():
    from array import array

    from rclpy.serialization import serialize_message
    from sensor_msgs.msg import LaserScan
    full = LaserScan(ranges=array('f', bytes(4 * conversions.MAX_BEAMS)),
                     intensities=array('f', bytes(4 * conversions.MAX_BEAMS)))
    full.header.frame_id = 'f' * 3000
    assert conversions.scan_size_problem(len(serialize_message(full))) is None
    assert conversions.beams_problem(full) is None
    full.ranges.append(1.0)
    assert conversions.beams_problem(full) == (
        f'scan: {conversions.MAX_BEAMS + 1} beams, more than {conversions.MAX_BEAMS}: '
        'scan unused')
    assert 'refused before decoding' in conversions.scan_size_problem(
        conversions.MAX_SCAN_BYTES + 1)


def _map(width=4, height=3, resolution=0.5, frame='map', data=None, x=1.0, yaw_z=0.0):
    from nav_msgs.msg import OccupancyGrid as MapMessage
    message = MapMessage()
    message.header.frame_id = frame
    message.info.width, message.info.height, message.info.resolution = width, height, resolution
    message.info.origin.position.x = x
    message.info.origin.orientation.z = yaw_z
    message.info.origin.orientation.w = math.sqrt(1.0 - yaw_z * yaw_z)
    message.data = list(range(width * height)) if data is None else data
    return message


def test_a_good_map_becomes_the_core_grid_row_0_at_the_smallest_y():
    grid = conversions.grid_from_map(_map(), 'map', 100)
    assert grid.shape == (3, 4) and grid.resolution == 0.5 and grid.origin == (1.0, 0.0)
    assert grid.data[1, 0] == 4 and grid.data.dtype == np.int8


@pytest.mark.parametrize('changes, fault', [
    ({'frame': 'odom'}, "map: frame_id 'odom'"),
    ({'data': [0] * 5}, 'map: 5 cells of data for width x height = 4 x 3'),
    ({'resolution': 0.0}, 'map: resolution 0 is not a positive number'),
    ({'resolution': float('nan')}, 'map: resolution nan is not a positive number'),
    ({'x': float('inf')}, 'map origin: position (inf, 0.0) is not finite'),
    ({'yaw_z': 0.5}, 'map: origin yaw'),
    ({'width': 1, 'height': 1, 'data': [0]}, 'map: 1 x 1 cells'),
    ({'width': 20, 'height': 10, 'data': [0] * 200}, 'more than map.max_cells = 100'),
])
def test_a_bad_map_is_refused_naming_its_fault(changes, fault):
    with pytest.raises(conversions.MessageError, match=re.escape(fault)):
        conversions.grid_from_map(_map(**changes), 'map', 100)


def test_a_map_too_large_for_its_cell_budget_is_refused_from_its_length():
    assert conversions.map_size_problem(conversions.MAP_OTHER_BYTES + 100, 100) is None
    assert 'refused before decoding' in conversions.map_size_problem(
        conversions.MAP_OTHER_BYTES + 101, 100)
