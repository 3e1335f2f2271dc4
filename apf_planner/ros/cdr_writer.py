# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
Hand-written CDR, written: the node's Path and MarkerArrays as bytes (numpy; no rclpy).

Building a message of a thousand poses or hundreds of markers as Python objects and
converting them costs the control loop milliseconds; the layout of each element is fixed once
its start's alignment is known, so one template row per alignment is tiled with numpy and the
numbers are written in as columns.  rclpy publishes the bytes as they are.  Little-endian
plain CDR (XCDR1), alignment counted from the end of the 4-byte encapsulation header; every
writer is tested by reading its bytes back with rclpy's deserialize_message (test_cdr.py).
"""

from __future__ import annotations

import struct
from typing import Sequence, Tuple

import numpy as np


# ----------------------------------------------------------------- nav_msgs/Path
#: The CDR encapsulation header that serialized_path writes: plain CDR, little endian.
CDR_LITTLE_ENDIAN = b'\x00\x01\x00\x00'
#: Bytes of a geometry_msgs/Pose in CDR: position x, y, z and orientation x, y, z, w.
_POSE_BYTES = 7 * 8


def path_yaws(points: np.ndarray) -> np.ndarray:
    """Return the heading of each pose of a path: towards the next point (the last: as before)."""
    n = len(points)
    if n < 2:
        return np.zeros(n)
    step = np.diff(points, axis=0)
    yaws = np.arctan2(step[:, 1], step[:, 0])
    return np.append(yaws, yaws[-1])


def serialized_path(points, sec: int, nanosec: int, frame_id: str) -> bytes:
    """
    Return the CDR of a nav_msgs/Path through ``points`` (each pose headed along the path).

    Every pose has the path's header (stamp ``sec``/``nanosec``, ``frame_id``), z = 0 and the
    orientation of path_yaws.  Written with numpy: for a 1000-pose path a fraction of a
    millisecond, where building 1000 PoseStamped objects and converting them costs about
    10 ms of the control loop.  Layout: the header, uint32 pose count, then per pose its
    header (4-aligned) and 7 doubles (8-aligned).  A pose ends 8-aligned, so every pose after
    the first starts 8-aligned and all of them share one layout: one template row, tiled.
    """
    points = np.asarray(points, dtype=float).reshape(-1, 2)
    n = len(points)
    frame = frame_id.encode('utf-8') + b'\0'
    header = struct.pack('<iII', sec, nanosec, len(frame)) + frame
    out = bytearray(CDR_LITTLE_ENDIAN)

    def pad(size: int) -> None:
        out.extend(bytes(-(len(out) - len(CDR_LITTLE_ENDIAN)) % size))

    out += header
    pad(4)
    out += struct.pack('<I', n)
    if n == 0:
        return bytes(out)
    yaws = path_yaws(points)
    poses = np.zeros((n, 7), dtype='<f8')
    poses[:, 0:2] = points
    poses[:, 5], poses[:, 6] = np.sin(0.5 * yaws), np.cos(0.5 * yaws)
    out += header
    pad(8)
    out += poses[0].tobytes()
    if n > 1:
        start = len(out)
        out += header
        pad(8)
        at = len(out) - start
        rows = np.zeros((n - 1, at + _POSE_BYTES), dtype=np.uint8)
        rows[:, :at] = np.frombuffer(bytes(out[start:]), dtype=np.uint8)
        rows[:, at:] = poses[1:].view(np.uint8).reshape(n - 1, _POSE_BYTES)
        del out[start:]
        out += rows.tobytes()
    return bytes(out)


# ----------------------------------------------------------------- visualization_msgs/MarkerArray
class MarkerArrayWriter:
    """
    Write a visualization_msgs/MarkerArray as CDR, marker by marker or discs by the hundred.

    ``marker`` writes any marker (header, ns, id, type, action, pose, scale, colour, points);
    ``discs`` writes a group of CYLINDER markers that differ only in id, position and radius:
    one template row per alignment (a marker whose length is not a multiple of 8 shifts the
    alignment of the next, so two templates then alternate), tiled with numpy and the
    numbers written in as columns.  ``data()`` returns the message.  Little endian XCDR1.
    """

    def __init__(self) -> None:
        """Start an empty array."""
        self._out = bytearray(CDR_LITTLE_ENDIAN + b'\0\0\0\0')
        self._count = 0

    def marker(self, frame_id: str, ns: str, marker_id: int, marker_type: int,
               action: int, pose: Sequence[float] = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0),
               scale: Sequence[float] = (0.0, 0.0, 0.0),
               rgba: Sequence[float] = (0.0, 0.0, 0.0, 0.0), points: np.ndarray = None,
               stamp: Tuple[int, int] = (0, 0), text: str = '') -> None:
        """Append one marker; ``pose`` is x, y, z, qx, qy, qz, qw and ``points`` (K, 3)."""
        self._out += _marker_cdr(len(self._out), frame_id, ns, marker_id, marker_type, action,
                                 pose, scale, rgba, points, stamp, text)[0]
        self._count += 1

    def discs(self, frame_id: str, ns: str, ids: np.ndarray, x: np.ndarray, y: np.ndarray,
              radii: np.ndarray, height: float, rgba: Sequence[float]) -> None:
        """Append CYLINDERs (ns, ids[k]) of radius radii[k] at (x[k], y[k]), on z = 0."""
        n = int(np.size(ids))
        if n == 0:
            return
        pose = (0.0, 0.0, 0.5 * height, 0.0, 0.0, 0.0, 1.0)
        templates: dict = {}  # phase (offset modulo 8) -> (row bytes, field positions)

        def template(offset: int) -> int:
            phase = offset % 8
            if phase not in templates:
                row, fields = _marker_cdr(offset, frame_id, ns, 0, _CYLINDER, _ADD, pose,
                                          (0.0, 0.0, height), rgba, None, (0, 0))
                templates[phase] = (np.frombuffer(row, np.uint8), fields)
            return phase

        # A row's length is a multiple of 4, so there are two phases at most: constant,
        # alternating, or one first row and then constant.
        first = template(len(self._out))
        second = template(first + len(templates[first][0]))
        third = template(second + len(templates[second][0]))
        if second == first:
            phases = np.full(n, first)
        elif third == first:
            phases = np.where(np.arange(n) % 2 == 0, first, second)
        else:
            phases = np.full(n, second)
            phases[0] = first
        lengths = np.zeros(8, np.intp)
        for phase, (row, _) in templates.items():
            lengths[phase] = row.size
        starts = np.concatenate([[0], np.cumsum(lengths[phases])])
        block = np.zeros(int(starts[-1]), np.uint8)
        columns = (np.asarray(ids, '<i4').reshape(-1, 1).view(np.uint8),
                   np.stack([np.asarray(x, '<f8'), np.asarray(y, '<f8')], 1).view(np.uint8),
                   np.repeat(2.0 * np.asarray(radii, '<f8').reshape(-1, 1), 2, 1)
                   .view(np.uint8))
        for phase, (row, positions) in templates.items():
            members = np.flatnonzero(phases == phase)
            at = starts[members][:, None]
            block[at + np.arange(row.size)] = row
            for position, column in zip(positions, columns):
                block[at + position + np.arange(column.shape[1])] = column[members]
        self._out += block.tobytes()
        self._count += n

    def data(self) -> bytes:
        """Return the serialized MarkerArray."""
        struct.pack_into('<I', self._out, 4, self._count)
        return bytes(self._out)


_CYLINDER, _ADD = 3, 0  # visualization_msgs/Marker.CYLINDER, Marker.ADD


def _marker_cdr(offset: int, frame_id: str, ns: str, marker_id: int, marker_type: int,
                action: int, pose, scale, rgba, points, stamp, text: str = ''
                ) -> Tuple[bytes, tuple]:
    """
    Return (the CDR of one Marker starting at byte ``offset`` of the message, positions).

    ``positions``: where its id, pose.position.x and scale.x are, relative to its start.
    Alignment is counted from the end of the 4-byte encapsulation header, so the bytes
    depend on ``offset`` modulo 8.
    """
    origin = (offset - len(CDR_LITTLE_ENDIAN)) % 8
    out = bytearray(origin)  # stands for what comes before, modulo 8

    def pad(size: int) -> None:
        out.extend(bytes(-len(out) % size))

    def string(text: str) -> None:
        raw = text.encode('utf-8') + b'\0'
        pad(4)
        out.extend(struct.pack('<I', len(raw)) + raw)

    def u32(value: int) -> None:
        pad(4)
        out.extend(struct.pack('<I', value))

    pad(4)
    out.extend(struct.pack('<iI', *stamp))
    string(frame_id)
    string(ns)
    pad(4)
    id_at = len(out)
    out.extend(struct.pack('<iii', marker_id, marker_type, action))
    pad(8)
    x_at = len(out)
    out.extend(struct.pack('<7d', *pose))
    sx_at = len(out)
    out.extend(struct.pack('<3d4f', *scale, *rgba))
    out.extend(struct.pack('<iI?', 0, 0, False))        # lifetime, frame_locked
    points = np.zeros((0, 3)) if points is None else np.asarray(points, '<f8').reshape(-1, 3)
    u32(len(points))
    if len(points):
        pad(8)
        out.extend(points.tobytes())
    u32(0)                                              # colors
    string('')                                          # texture_resource
    pad(4)
    out.extend(struct.pack('<iI', 0, 0))                # texture.header.stamp
    string('')                                          # texture.header.frame_id
    string('')                                          # texture.format
    u32(0)                                              # texture.data
    u32(0)                                              # uv_coordinates
    string(text)
    string('')                                          # mesh_resource
    string('')                                          # mesh_file.filename
    u32(0)                                              # mesh_file.data
    out.extend(b'\0')                                   # mesh_use_embedded_materials
    pad(4)  # the next marker starts 4-aligned
    return bytes(out[origin:]), (id_at - origin, x_at - origin, sx_at - origin)
