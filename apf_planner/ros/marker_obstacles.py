# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
The obstacles of a MarkerArray, judged marker by marker (the marker rules).

CYLINDER and SPHERE markers with action ADD are obstacles: centre = pose.position.x/y,
radius = max(scale.x, scale.y) / 2 (an ellipse is covered by its enclosing circle).  A
DELETEALL marker clears the markers before it; DELETE markers are ignored (each message is
the complete set).  A repeated (ns, id) replaces the earlier marker (as RViz does).  A marker
with another action or type, another frame, a position that is not finite or a scale that is
not a positive finite diameter is dropped alone and named; the rest is used.  Every marker is
judged at once with numpy; only a dropped one costs Python work (the sentence naming it).
Each kept obstacle keeps its key (ns, id) and the message its newest header stamp, for the
tracker (navigation/tracks.py): the same obstacle across messages, and when it was there.
"""

from __future__ import annotations

from dataclasses import dataclass, field
import math

import numpy as np
from visualization_msgs.msg import Marker, MarkerArray

from .cdr_reader import marker_columns, MarkerColumns, MessageError, UnsupportedEncoding

#: Marker types accepted as obstacles.
OBSTACLE_TYPES = {Marker.CYLINDER: 'CYLINDER', Marker.SPHERE: 'SPHERE'}


def _message_columns(message: MarkerArray) -> MarkerColumns:
    """Return the MarkerColumns of a MarkerArray message."""
    return MarkerColumns.from_rows([
        (m.header.frame_id, m.ns, m.id, m.type, m.action, m.pose.position.x,
         m.pose.position.y, m.scale.x, m.scale.y) for m in message.markers],
        [m.header.stamp.sec + 1e-9 * m.header.stamp.nanosec for m in message.markers])


@dataclass
class MarkerObstacles:
    """
    The obstacles of one MarkerArray: the circles and what was dropped, marker by marker.

    ``keys`` are the kept markers' (ns, id), row by row; ``stamp`` the newest header stamp
    (s) of the kept markers, 0.0 when none is set.
    """

    centers: np.ndarray
    radii: np.ndarray
    problems: list = field(default_factory=list)
    duplicates: int = 0
    keys: list = field(default_factory=list)
    stamp: float = 0.0


def obstacles_from_markers(message: MarkerArray, frame_id: str) -> MarkerObstacles:
    """
    Return the circles of a complete obstacle set, judged marker by marker.

    CYLINDER and SPHERE markers with action ADD are obstacles: centre = pose.position.x/y,
    radius = max(scale.x, scale.y) / 2 (an ellipse is covered by its enclosing circle).  A
    DELETEALL marker clears the markers before it; DELETE markers are ignored (each message is
    the complete set).  A repeated (ns, id) replaces the earlier marker (as RViz does).  A
    marker with another action or type, another frame, a position that is not finite or a
    scale that is not a positive finite diameter is dropped and named in ``problems``.
    """
    return obstacles_from_columns(_message_columns(message), frame_id)


def obstacles_from_serialized(serialized: bytes, frame_id: str,
                              deserialize) -> MarkerObstacles:
    """
    Return obstacles_from_markers of a serialized MarkerArray, read by cdr.marker_columns.

    ``deserialize(serialized)`` (rclpy's deserialize_message) decodes the encodings that
    the CDR reader does not read.
    """
    try:
        columns = marker_columns(serialized)
    except UnsupportedEncoding:
        try:
            columns = _message_columns(deserialize(serialized))
        except Exception as error:  # noqa: B902 - rmw's errors on a corrupt message
            raise MessageError(f'obstacles: message cannot be decoded ({error})') from error
    return obstacles_from_columns(columns, frame_id)


def obstacles_from_columns(columns: MarkerColumns, frame_id: str) -> MarkerObstacles:
    """
    Judge every marker at once by the rules of obstacles_from_markers (numpy, no loop).

    Segments: a DELETEALL starts a new one; only the last segment's obstacles are kept.  A
    repeat is an obstacle whose (ns, id) came before in its own segment; of each (ns, id) the
    last one is kept, in the order of the last ones.  Only a dropped marker costs Python work
    (the sentence that names it).
    """
    actions, types = columns.actions, columns.types
    x, y, sx, sy = columns.x, columns.y, columns.scale_x, columns.scale_y
    frame = columns.frame_names.index(frame_id) if frame_id in columns.frame_names else -1
    with np.errstate(invalid='ignore'):
        good = ((actions == Marker.ADD) & ((types == Marker.CYLINDER) | (types == Marker.SPHERE))
                & (columns.frame_codes == frame) & np.isfinite(x) & np.isfinite(y)
                & np.isfinite(sx) & (sx > 0.0) & np.isfinite(sy) & (sy >= 0.0))
    delete_all = actions == Marker.DELETEALL
    problems = []
    if not good.all():
        for index in np.flatnonzero(~good & ~delete_all & (actions != Marker.DELETE)):
            try:  # only the bad markers cost Python work
                _circle(columns.frame_names[columns.frame_codes[index]], int(types[index]),
                        int(actions[index]), float(x[index]), float(y[index]),
                        float(sx[index]), float(sy[index]), frame_id,
                        f"marker {index} (ns '{columns.ns_names[columns.ns_codes[index]]}', "
                        f'id {columns.ids[index]})')
            except MessageError as error:
                problems.append(str(error))
    obstacles = np.flatnonzero(good)
    segment = np.cumsum(delete_all)[obstacles]
    ns, ids = columns.ns_codes[obstacles], columns.ids[obstacles]
    # Sort by (segment, ns, id, position); the last of each run of equal keys is kept.
    order = np.lexsort((obstacles, ids, ns, segment))
    key_changes = ((segment[order][1:] != segment[order][:-1]) | (ns[order][1:] != ns[order][:-1])
                   | (ids[order][1:] != ids[order][:-1]))
    last = order[np.append(key_changes, True)] if order.size else order
    duplicates = obstacles.size - last.size
    kept = np.sort(obstacles[last[segment[last] == delete_all.sum()]])
    names = columns.ns_names
    keys = list(zip([names[code] for code in columns.ns_codes[kept].tolist()],
                    columns.ids[kept].tolist()))
    stamps = columns.stamps
    stamp = float(stamps[kept].max()) if stamps is not None and kept.size else 0.0
    return MarkerObstacles(np.stack([x[kept], y[kept]], axis=1).astype(float).reshape(-1, 2),
                           0.5 * np.maximum(sx[kept], sy[kept]).astype(float), problems,
                           int(duplicates), keys, stamp)


def _circle(frame: str, marker_type: int, action: int, x: float, y: float, sx: float,
            sy: float, frame_id: str, label: str) -> tuple:
    """Return (x, y, radius) of one obstacle marker, or raise MessageError naming it."""
    if action != Marker.ADD:
        raise MessageError(f'{label}: unsupported action {action}')
    if marker_type not in OBSTACLE_TYPES:
        raise MessageError(f'{label}: unsupported marker type {marker_type} (use CYLINDER '
                           f'{Marker.CYLINDER} or SPHERE {Marker.SPHERE})')
    if frame != frame_id:
        raise MessageError(f"{label}: frame_id '{frame}' is not '{frame_id}' (transforms "
                           'are not supported: publish in the planning frame)')
    if not (math.isfinite(x) and math.isfinite(y)):
        raise MessageError(f'{label}: position ({x}, {y}) is not finite')
    if not (math.isfinite(sx) and sx > 0.0):
        raise MessageError(f'{label}: scale.x {sx} must be a positive finite diameter')
    if not (math.isfinite(sy) and sy >= 0.0):
        raise MessageError(f'{label}: scale.y {sy} must be a finite diameter (or 0)')
    return float(x), float(y), 0.5 * max(sx, sy)
