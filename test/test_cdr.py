# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""The hand-written CDR (cdr.py, cdr_writer.py): it reads and writes as rclpy does."""

import math

from builtin_interfaces.msg import Time
from geometry_msgs.msg import Point, PoseStamped
from hypothesis import given, settings, strategies as st
from nav_msgs.msg import Path
import numpy as np
import pytest
from rclpy.serialization import deserialize_message, serialize_message
from std_msgs.msg import ColorRGBA, Header
from visualization_msgs.msg import Marker, MarkerArray, UVCoordinate

from apf_planner.ros import cdr_reader as cdr
from apf_planner.ros import cdr_writer


def marker(x=0.0, y=0.0, sx=1.0, sy=1.0, ns='obstacles', marker_id=0, frame='map',
           marker_type=Marker.CYLINDER, action=Marker.ADD) -> Marker:
    m = Marker(ns=ns, id=marker_id, type=marker_type, action=action)
    m.header.frame_id = frame
    m.pose.position.x, m.pose.position.y = float(x), float(y)
    m.pose.orientation.w = 1.0
    m.scale.x, m.scale.y, m.scale.z = float(sx), float(sy), 1.0
    return m


def decoded_rows(serialized: bytes) -> list:
    """The FIELDS of every marker as rclpy decodes them."""
    return [(m.header.frame_id, m.ns, m.id, m.type, m.action, m.pose.position.x,
             m.pose.position.y, m.scale.x, m.scale.y)
            for m in deserialize_message(serialized, MarkerArray).markers]


def test_markers_of_every_layout_are_read_as_rclpy_decodes_them():
    markers = []
    for i in range(40):
        m = marker(0.1 * i, -0.2 * i, 0.3 + i, 0.1 * i, ns='n' * (i % 7), marker_id=i - 20,
                   frame='f' * (i % 5), marker_type=i % 12, action=i % 4)
        m.points = [Point(x=float(k)) for k in range(i % 3)]
        m.colors = [ColorRGBA(r=1.0)] * (i % 2)
        m.texture_resource, m.texture.format = 't' * (i % 3), 'png'[:i % 4]
        m.texture.header.frame_id = 'h' * (i % 6)
        m.texture.data = bytes(i % 5)
        m.uv_coordinates = [UVCoordinate(u=0.5)] * (i % 3)
        m.text, m.mesh_resource = 'é' * (i % 4), 'm' * (i % 2)
        m.mesh_file.filename, m.mesh_file.data = 'x' * (i % 3), bytes(i % 7)
        m.frame_locked = m.mesh_use_embedded_materials = bool(i % 2)
        markers.append(m)
    serialized = serialize_message(MarkerArray(markers=markers))
    assert cdr.marker_rows(serialized) == decoded_rows(serialized)
    assert cdr.marker_columns(serialized).rows() == decoded_rows(serialized)


# Namespace lengths that make a marker's CDR a multiple of 8 bytes long and one that does not
# (then two layouts alternate): both read as columns.
@pytest.mark.parametrize('ns', ['obstacles', 'obstacle', 'ob', 'o'])
def test_markers_built_alike_are_read_at_once_as_columns(ns, monkeypatch):
    markers = [marker(0.5 * i, -0.25 * i, 0.2 + 0.01 * i, 0.0, ns=ns, marker_id=i)
               for i in range(50)]
    serialized = serialize_message(MarkerArray(markers=markers))

    def walked(data):
        raise AssertionError('markers built alike must not be walked one by one')

    monkeypatch.setattr(cdr, 'marker_rows', walked)
    assert cdr.marker_columns(serialized).rows() == decoded_rows(serialized)


def test_markers_alike_keep_their_namespaces_and_frames_apart(monkeypatch):
    markers = [marker(i, -i, ns=('left', 'rite', 'back')[i % 3], marker_id=i % 4,
                      frame=('map', 'odo')[i % 2]) for i in range(30)]
    serialized = serialize_message(MarkerArray(markers=markers))
    monkeypatch.setattr(cdr, 'marker_rows', lambda data: pytest.fail('walked'))
    assert cdr.marker_columns(serialized).rows() == decoded_rows(serialized)


def stamped(markers: list) -> list:
    """Give every marker its own header stamp (sec may be negative, nanosec < 10^9)."""
    for i, m in enumerate(markers):
        m.header.stamp.sec, m.header.stamp.nanosec = 1000 * i - 3, 123456789 * (i % 8)
    return markers


def decoded_stamps(serialized: bytes) -> list:
    """The header stamps (s) of every marker as rclpy decodes them."""
    return [m.header.stamp.sec + 1e-9 * m.header.stamp.nanosec
            for m in deserialize_message(serialized, MarkerArray).markers]


@pytest.mark.parametrize('ns, count', [('obstacles', 20), ('ob', 20), ('o', 3)],
                         ids=['columns', 'alternating columns', 'walked'])
def test_the_header_stamps_are_read_as_rclpy_decodes_them(ns, count):
    markers = stamped([marker(i, -i, ns=ns, marker_id=i) for i in range(count)])
    serialized = serialize_message(MarkerArray(markers=markers))
    assert cdr.marker_columns(serialized).stamps.tolist() == pytest.approx(
        decoded_stamps(serialized), abs=1e-9)


def test_the_header_stamps_of_markers_walked_one_by_one_are_read(monkeypatch):
    markers = stamped([marker(i, -i, ns='n' * (i % 3), marker_id=i) for i in range(12)])
    serialized = serialize_message(MarkerArray(markers=markers))
    monkeypatch.setattr(cdr, '_read_columns', lambda *args: None)
    assert cdr.marker_columns(serialized).stamps.tolist() == pytest.approx(
        decoded_stamps(serialized), abs=1e-9)


def unterminate(serialized: bytes, text: bytes, index: int) -> bytes:
    """Overwrite the NUL after the ``index``-th occurrence of ``text`` + NUL with an X."""
    data, at = bytearray(serialized), -1
    for _ in range(index + 1):
        at = data.index(text + b'\0', at + 1)
    data[at + len(text)] = ord('X')
    return bytes(data)


@pytest.mark.parametrize('field, text', [('frame', b'map'), ('ns', b'ab')])
@pytest.mark.parametrize('index', [0, 3])
def test_a_string_without_its_nul_among_markers_alike_is_read_as_rclpy_reads_it(
        field, text, index):
    markers = [marker(i, -i, ns='ab', marker_id=i) for i in range(10)]
    occurrence = 2 * index + (0 if field == 'frame' else 1)  # frame, ns, frame, ns, ...
    serialized = unterminate(serialize_message(MarkerArray(markers=markers)),
                             text, occurrence if field == 'frame' else index)
    assert cdr.marker_columns(serialized).rows() == decoded_rows(serialized)


def test_an_array_cut_inside_its_last_marker_is_truncated_for_both_readers():
    markers = [marker(marker_id=i) for i in range(10)]
    for m in markers:
        m.mesh_file.data = [1, 2, 3]
    serialized = serialize_message(MarkerArray(markers=markers))
    for cut in (1, 2, 3):
        for read in (cdr.marker_rows, cdr.marker_columns):
            with pytest.raises(cdr.MessageError, match='^obstacles: truncated'):
                read(serialized[:-cut])


def test_markers_alike_with_long_strings_are_walked_not_gathered(monkeypatch):
    markers = [marker(i, i, ns='n' * (cdr.MAX_COLUMN_STRING + 1), marker_id=i)
               for i in range(10)]
    serialized = serialize_message(MarkerArray(markers=markers))
    gathered, read_columns = [], cdr._read_columns
    monkeypatch.setattr(cdr, '_read_columns',
                        lambda *args: gathered.append(read_columns(*args)) or gathered[-1])
    assert cdr.marker_columns(serialized).rows() == decoded_rows(serialized)
    assert gathered == [None]


TEMPLATES = st.sampled_from([
    dict(ns='obstacles'), dict(ns='ob', frame='odom'), dict(ns='', marker_type=Marker.SPHERE),
    dict(ns='abc', action=Marker.DELETE), dict(ns='abcd', action=Marker.DELETEALL)])


@settings(max_examples=60, deadline=None)
@given(st.lists(st.tuples(TEMPLATES, st.floats(-1e3, 1e3), st.integers(-5, 5),
                          st.booleans()), max_size=30))
def test_any_mix_of_markers_is_read_as_rclpy_decodes_it(parts):
    markers = []
    for template, value, marker_id, with_text in parts:
        m = marker(value, -value, abs(value) + 0.1, 0.0, marker_id=marker_id, **template)
        m.text = 'label' if with_text else ''
        markers.append(m)
    serialized = serialize_message(MarkerArray(markers=markers))
    assert cdr.marker_columns(serialized).rows() == decoded_rows(serialized)


def test_a_truncated_uniform_array_is_a_message_error():
    serialized = serialize_message(MarkerArray(markers=[marker(marker_id=i)
                                                        for i in range(20)]))
    for end in (len(serialized) - 1, len(serialized) // 2, 9):
        with pytest.raises(cdr.MessageError, match='^obstacles: truncated'):
            cdr.marker_columns(serialized[:end])


# ----------------------------------------------------------------- nav_msgs/Path, written
def path_message(points, sec, nanosec, frame_id) -> Path:
    """The Path that serialized_path stands for, built from message objects."""
    header = Header(frame_id=frame_id, stamp=Time(sec=sec, nanosec=nanosec))
    poses = []
    for (x, y), yaw in zip(points, cdr_writer.path_yaws(np.asarray(points).reshape(-1, 2))):
        pose = PoseStamped(header=header)
        pose.pose.position.x, pose.pose.position.y = float(x), float(y)
        pose.pose.orientation.z, pose.pose.orientation.w = math.sin(yaw / 2), math.cos(yaw / 2)
        poses.append(pose)
    return Path(header=header, poses=poses)


@settings(max_examples=60, deadline=None)
@given(st.lists(st.tuples(st.floats(-1e3, 1e3), st.floats(-1e3, 1e3)), max_size=12),
       st.integers(-2 ** 31, 2 ** 31 - 1), st.integers(0, 2 ** 32 - 1),
       st.text(st.characters(blacklist_characters='\0'), max_size=9))
def test_the_path_written_as_cdr_decodes_to_the_path_of_message_objects(
        points, sec, nanosec, frame_id):
    data = cdr_writer.serialized_path(points, sec, nanosec, frame_id)
    assert deserialize_message(data, Path) == path_message(points, sec, nanosec, frame_id)


def test_the_poses_of_a_path_head_towards_the_next_point():
    yaws = cdr_writer.path_yaws(np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 2.0]]))
    np.testing.assert_allclose(yaws, [0.0, math.pi / 2, math.pi / 2])


# ----------------------------------------------------------------- MarkerArray, written
def normalized(markers) -> MarkerArray:
    """A MarkerArray as it comes back from the wire (colours rounded to float32)."""
    return deserialize_message(serialize_message(MarkerArray(markers=markers)), MarkerArray)


def disc_marker(frame, ns, marker_id, x, y, radius, height, rgba) -> Marker:
    m = marker(x, y, 2.0 * radius, 2.0 * radius, ns=ns, marker_id=marker_id, frame=frame)
    m.pose.position.z, m.scale.z = 0.5 * height, height
    m.color = ColorRGBA(r=rgba[0], g=rgba[1], b=rgba[2], a=rgba[3])
    return m


def strip_marker(frame, k) -> Marker:
    m = Marker(ns='p' * k, id=k, type=Marker.LINE_STRIP, action=Marker.ADD)
    m.header.frame_id = frame
    m.pose.orientation.w = 1.0
    m.scale.x = 0.05
    m.color = ColorRGBA(r=0.1, g=0.1, b=0.1, a=1.0)
    m.points = [Point(x=float(k), y=float(k), z=float(k))] * k
    return m


# Frames, namespaces and markers before the discs that put them at every alignment, and
# group sizes that show a constant, an alternating and a first-then-constant layout.
@pytest.mark.parametrize('frame', ['', 'map', 'odom', 'world12'])
@pytest.mark.parametrize('ns', ['obstacles', 'influence', 'o', 'scan_obstacles'])
@pytest.mark.parametrize('before', [0, 1, 2, 3])
def test_discs_written_as_cdr_decode_to_the_markers_they_stand_for(frame, ns, before):
    rng = np.random.default_rng(before)
    writer, expected = cdr_writer.MarkerArrayWriter(), []
    for k in range(before):
        writer.marker(frame, 'p' * k, k, Marker.LINE_STRIP, Marker.ADD, scale=(0.05, 0, 0),
                      rgba=(0.1, 0.1, 0.1, 1.0), points=np.full((k, 3), float(k)))
        expected.append(strip_marker(frame, k))
    for n in (1, 2, 3, 7):
        x, y, r = rng.uniform(-5, 5, n), rng.uniform(-5, 5, n), rng.uniform(0.1, 1.0, n)
        writer.discs(frame, ns, np.arange(n) + 3, x, y, r, 0.5, (0.45, 0.45, 0.45, 1.0))
        expected += [disc_marker(frame, ns, i + 3, *xyr, 0.5, (0.45, 0.45, 0.45, 1.0))
                     for i, xyr in enumerate(zip(x, y, r))]
    assert deserialize_message(writer.data(), MarkerArray) == normalized(expected)


def with_nul(serialized: bytes, text: bytes) -> bytes:
    """Return ``serialized`` with the 4th byte of every ``text`` made a NUL."""
    data = bytearray(serialized)
    start = data.find(text)
    while start >= 0:
        data[start + 3] = 0
        start = data.find(text, start + 1)
    return bytes(data)


@pytest.mark.parametrize('count', [3, 40])  # walked marker by marker, and read as columns
def test_a_string_is_cut_at_an_embedded_nul_as_rclpy_cuts_it(count):
    markers = [marker(i, -i, ns=('obsXjunk', 'obsXmore')[i % 2], marker_id=i % 3,
                      frame=('mapXtail', 'mapYtail')[i % 2]) for i in range(count)]
    serialized = serialize_message(MarkerArray(markers=markers))
    for text in (b'obsXjunk', b'obsXmore', b'mapXtail'):
        serialized = with_nul(serialized, text)
    expected = decoded_rows(serialized)
    assert {row[0] for row in expected} == {'map', 'mapYtail'}
    assert {row[1] for row in expected} == {'obs'}
    assert cdr.marker_rows(serialized) == expected
    assert cdr.marker_columns(serialized).rows() == expected


@settings(max_examples=60, deadline=None)
@given(sec=st.integers(-2 ** 31, 2 ** 31 - 1), nanosec=st.integers(0, 10 ** 9 - 1),
       frame=st.text(max_size=40), beams=st.integers(0, 50))
def test_a_scan_header_is_read_as_rclpy_decodes_it(sec, nanosec, frame, beams):
    """cdr_reader.header_of: the stamp and frame_id the scan intake places the scan with."""
    from sensor_msgs.msg import LaserScan
    message = LaserScan(header=Header(stamp=Time(sec=sec, nanosec=nanosec), frame_id=frame),
                        ranges=[1.0] * beams)
    serialized = serialize_message(message)
    decoded = deserialize_message(serialized, LaserScan).header
    stamp, frame_id = cdr.header_of(serialized, 'scan')
    assert frame_id == decoded.frame_id
    assert stamp == decoded.stamp.sec + 1e-9 * decoded.stamp.nanosec


def test_a_scan_header_cut_short_is_a_truncated_message():
    from sensor_msgs.msg import LaserScan
    serialized = serialize_message(LaserScan(header=Header(frame_id='base_scan')))
    for end in (3, 15, 20):
        with pytest.raises(cdr.MessageError, match='scan: truncated message'):
            cdr.header_of(serialized[:end], 'scan')
    with pytest.raises(cdr.UnsupportedEncoding):
        cdr.header_of(b'\x00\x03' + serialized[2:], 'scan')
