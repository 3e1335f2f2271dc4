# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
Hand-written CDR, read: what an obstacle needs of a MarkerArray (numpy; no rclpy, no types).

* Of a serialized ``visualization_msgs/MarkerArray``, only what an obstacle needs,
  as one array per field (``marker_columns``).  rclpy's deserialize_message builds every
  nested message object (half a second for 10^4 markers); a reader that walks the CDR
  marker by marker is ten times faster, and one that reads every marker at once, faster
  again.  Markers built the same way (the same string lengths, the same empty sequences) have
  the same layout, so the first one or two are walked, their layout is checked on every
  marker with numpy, and the fields are read as columns.  Any other message is walked marker
  by marker (``marker_rows``): the same fields, the same errors.

Strings are read as rclpy reads them (the string rule): up to the first NUL (rclpy builds a
C string), UTF-8 with invalid bytes replaced; so the frame check and the (ns, id) rule see the
keys that deserialize_message gives.

Plain CDR (XCDR1), either byte order; alignment is counted from the end of the 4-byte
encapsulation header, as the ROS 2 middlewares do.  The writing side is cdr_writer.py.
"""

from __future__ import annotations

from dataclasses import dataclass
import struct
from typing import List, Optional, Sequence, Tuple

import numpy as np


class MessageError(ValueError):
    """A message that is rejected; the text says why."""


class UnsupportedEncoding(Exception):
    """A CDR encapsulation this module does not read (the caller deserializes instead)."""


#: The fields of a marker that the obstacles use, as read from a message or its CDR (and its
#: header stamp, MarkerColumns.stamps, for the tracker).
FIELDS = ('frame_id', 'ns', 'id', 'type', 'action', 'x', 'y', 'scale_x', 'scale_y')
#: At least this many markers before the columns are read at once (fewer: walked).
COLUMNS_FROM = 8
#: A marker takes at least this many bytes of CDR (a bound on the count a message can hold).
MIN_MARKER_BYTES = 100
#: Markers with a longer frame_id or ns are walked one by one (the columns' gather would take
#: memory many times the message's).
MAX_COLUMN_STRING = 256


def _text(raw: bytes) -> str:
    """Return a CDR string's bytes as rclpy reads them (the string rule of the module)."""
    return raw.split(b'\0', 1)[0].decode('utf-8', 'replace')


def marker_count(serialized: bytes) -> int:
    """
    Return the number of markers of a serialized MarkerArray without reading them.

    CDR: a 4-byte encapsulation header (byte 1: 0 big-endian, 1 little-endian), then the
    sequence length of ``markers`` as a uint32.
    """
    if len(serialized) < 8:
        raise MessageError('obstacles: truncated message')
    order = '<' if serialized[1] & 1 else '>'
    return struct.unpack_from(f'{order}I', serialized, 4)[0]


def header_of(serialized: bytes, topic: str) -> Tuple[float, str]:
    """
    Return (stamp in s, frame_id) of a serialized message that starts with a std_msgs/Header.

    CDR: the 4-byte encapsulation header, stamp.sec (int32), stamp.nanosec (uint32), then
    frame_id as a uint32 length (its NUL included) and the bytes; the string is read as
    rclpy reads it (_text).  Raise MessageError for a message too short to hold them, or
    UnsupportedEncoding for another encapsulation.
    """
    if len(serialized) < 16:
        raise MessageError(f'{topic}: truncated message')
    if serialized[0] != 0 or serialized[1] not in (0, 1):
        raise UnsupportedEncoding(f'encapsulation {serialized[0]:#04x}{serialized[1]:02x}')
    sec, nanosec, length = struct.unpack_from('<iII' if serialized[1] else '>iII',
                                              serialized, 4)
    if length > len(serialized) - 16:
        raise MessageError(f'{topic}: truncated message')
    return sec + 1e-9 * nanosec, _text(serialized[16:16 + length])


@dataclass(frozen=True)
class MarkerColumns:
    """
    The FIELDS of every marker of an array, one array per field (index: the marker's).

    Strings are coded: ``frame_codes[k]`` indexes ``frame_names`` (the same for ``ns``), so
    that comparing and grouping them is integer work.
    """

    frame_codes: np.ndarray
    frame_names: List[str]
    ns_codes: np.ndarray
    ns_names: List[str]
    ids: np.ndarray
    types: np.ndarray
    actions: np.ndarray
    x: np.ndarray
    y: np.ndarray
    scale_x: np.ndarray
    scale_y: np.ndarray
    #: header.stamp of every marker (s: sec + 1e-9 nanosec); None: not read (all 0).
    stamps: Optional[np.ndarray] = None

    def __len__(self) -> int:
        """Return the number of markers."""
        return int(self.ids.size)

    @staticmethod
    def from_rows(rows: Sequence[tuple], stamps: Optional[Sequence[float]] = None
                  ) -> 'MarkerColumns':
        """Return the columns of one tuple of FIELDS per marker (and their stamps, s)."""
        if not rows:
            empty_i, empty_f = np.zeros(0, np.int64), np.zeros(0)
            return MarkerColumns(empty_i, [], empty_i, [], empty_i, empty_i, empty_i,
                                 empty_f, empty_f, empty_f, empty_f, empty_f)
        frames, ns, ids, types, actions, x, y, sx, sy = zip(*rows)
        frame_names, frame_codes = np.unique(np.array(frames, dtype=object),
                                             return_inverse=True)
        ns_names, ns_codes = np.unique(np.array(ns, dtype=object), return_inverse=True)
        return MarkerColumns(frame_codes, list(frame_names), ns_codes, list(ns_names),
                             np.array(ids, np.int64), np.array(types, np.int64),
                             np.array(actions, np.int64), np.array(x, float),
                             np.array(y, float), np.array(sx, float), np.array(sy, float),
                             None if stamps is None else np.array(stamps, float))

    def rows(self) -> List[tuple]:
        """Return one tuple of FIELDS per marker (for tests and the per-marker reader)."""
        return [(self.frame_names[f], self.ns_names[n], int(i), int(t), int(a), float(px),
                 float(py), float(ax), float(ay))
                for f, n, i, t, a, px, py, ax, ay in zip(
                    self.frame_codes, self.ns_codes, self.ids, self.types, self.actions,
                    self.x, self.y, self.scale_x, self.scale_y)]


@dataclass(frozen=True)
class _Layout:
    """Where one walked marker keeps its fields, relative to its start (bytes)."""

    frame: Tuple[int, int, int]  # start, characters (no NUL) and bytes of the frame_id
    ns: Tuple[int, int, int]
    ints: int                # id, type, action (3 int32)
    doubles: int             # pose (7 doubles) and scale (3 doubles)
    lengths: Tuple[Tuple[int, int], ...]  # (offset, value) of every string/sequence length
    used: int                # from its start to its last byte
    stride: int              # from its start to the next marker's start (4-aligned end)


class _Walker:
    """Read markers one at a time from plain CDR of one byte order."""

    def __init__(self, data: bytes) -> None:
        """Check the encapsulation of ``data``; raise UnsupportedEncoding for another."""
        if len(data) < 8:
            raise MessageError('obstacles: truncated message')
        if data[0] != 0 or data[1] not in (0, 1):
            raise UnsupportedEncoding(f'encapsulation {data[0]:#04x}{data[1]:02x}')
        self.order = '<' if data[1] else '>'
        self.data = data
        self.u32 = struct.Struct(f'{self.order}I').unpack_from
        self.ints3 = struct.Struct(f'{self.order}iii').unpack_from
        self.doubles = struct.Struct(f'{self.order}10d').unpack_from
        self.stamp = struct.Struct(f'{self.order}iI').unpack_from
        self.last_stamp = 0.0  # header.stamp (s) of the marker walked last
        self._strings: dict = {}

    def marker(self, start: int) -> Tuple[tuple, _Layout]:
        """Return (FIELDS, layout) of the marker at ``start`` (raise IndexError past the end)."""
        data, u32 = self.data, self.u32
        lengths = []

        def length(pos: int) -> Tuple[int, int]:
            pos = (pos + 3) & ~3
            value, = u32(data, pos)
            lengths.append((pos - start, value))
            return value, pos + 4

        def string(pos: int) -> Tuple[str, Tuple[int, int, int], int]:
            size, pos = length(pos)
            raw = data[pos:pos + size]
            chars = size - 1 if size and raw[-1:] == b'\0' else size
            text = self._strings.get(raw[:chars])
            if text is None:
                text = self._strings[raw[:chars]] = _text(raw[:chars])
            return text, (pos - start, chars, size), pos + size

        def skip_string(pos: int) -> int:
            size, pos = length(pos)
            return pos + size

        def skip_sequence(pos: int, size: int, align8: bool = False) -> int:
            count, pos = length(pos)
            if count and align8:
                pos = ((pos + 3) & ~7) + 4
            return pos + count * size

        pos = (start + 3) & ~3                               # header.stamp
        sec, nanosec = self.stamp(data, pos)
        self.last_stamp = sec + 1e-9 * nanosec
        pos += 8
        frame_id, frame, pos = string(pos)                   # header.frame_id
        ns, ns_at, pos = string(pos)
        pos = (pos + 3) & ~3
        ints = pos
        marker_id, marker_type, action = self.ints3(data, pos)
        pos = ((pos + 12 + 3) & ~7) + 4                      # pose: doubles, 8-aligned
        doubles = pos
        x, y, _, _, _, _, _, sx, sy, _ = self.doubles(data, pos)  # pose, scale
        pos += 80 + 16 + 8 + 1                               # color, lifetime, frame_locked
        pos = skip_sequence(pos, 24, True)                   # points
        pos = skip_sequence(pos, 16)                         # colors
        pos = skip_string(pos)                               # texture_resource
        pos = ((pos + 3) & ~3) + 8                           # texture.header.stamp
        pos = skip_string(skip_string(pos))                  # texture frame_id, format
        pos = skip_sequence(pos, 1)                          # texture.data
        pos = skip_sequence(pos, 8)                          # uv_coordinates
        pos = skip_string(skip_string(pos))                  # text, mesh_resource
        pos = skip_sequence(skip_string(pos), 1)             # mesh_file filename, data
        pos += 1                                             # mesh_use_embedded_materials
        if pos > len(data):
            raise IndexError
        fields = (frame_id, ns, marker_id, marker_type, action, x, y, sx, sy)
        return fields, _Layout(frame, ns_at, ints - start, doubles - start, tuple(lengths),
                               pos - start, ((pos + 3) & ~3) - start)


def _announced(data: bytes, u32) -> int:
    count, = u32(data, 4)
    if count > (len(data) - 8) // MIN_MARKER_BYTES:
        raise MessageError(f'obstacles: truncated message ({count} markers announced in '
                           f'{len(data)} bytes)')
    return count


def marker_rows(serialized: bytes) -> List[tuple]:
    """
    Return one tuple of FIELDS per marker of a serialized MarkerArray, walking its CDR.

    Raise MessageError for a truncated or malformed message and UnsupportedEncoding for
    another encapsulation.
    """
    return _walk(serialized)[0]


def _walk(serialized: bytes) -> Tuple[List[tuple], List[float]]:
    """Return (marker_rows, the header stamp (s) of every marker), walking the CDR."""
    walker = _Walker(bytes(serialized))
    try:
        rows, stamps, pos = [], [], 8
        for _ in range(_announced(walker.data, walker.u32)):
            fields, layout = walker.marker(pos)
            rows.append(fields)
            stamps.append(walker.last_stamp)
            pos += layout.stride
    except (struct.error, IndexError) as error:
        raise MessageError('obstacles: truncated or malformed message') from error
    return rows, stamps


def _walked_columns(serialized: bytes) -> MarkerColumns:
    """Return the MarkerColumns of a serialized MarkerArray walked marker by marker."""
    return MarkerColumns.from_rows(*_walk(serialized))


def marker_columns(serialized: bytes) -> MarkerColumns:
    """
    Return the MarkerColumns of a serialized MarkerArray (the fields of marker_rows).

    Markers that share the layout of the first (or, when a marker's length is not a
    multiple of 8, of the first two alternately) are read at once: the layout is checked on
    every marker (each of its string and sequence lengths; equal lengths put every later
    field at the same place), then every field is one numpy gather.  A message that does
    not follow the layout is walked marker by marker.  Errors as marker_rows.
    """
    walker = _Walker(bytes(serialized))
    data = walker.data
    try:
        count = _announced(data, walker.u32)
        if count < COLUMNS_FROM:
            return _walked_columns(data)
        _, first = walker.marker(8)
        layouts = [first]
        if first.stride % 8:
            layouts.append(walker.marker(8 + first.stride)[1])
        columns = _read_columns(data, walker.order, count, layouts)
    except (struct.error, IndexError) as error:
        raise MessageError('obstacles: truncated or malformed message') from error
    return columns if columns is not None else _walked_columns(data)


def _read_columns(data: bytes, order: str, count: int, layouts: list):
    """Return the MarkerColumns if every marker follows ``layouts`` (cyclically), else None."""
    period = sum(layout.stride for layout in layouts)
    if period % 8 or any(max(layout.frame[2], layout.ns[2]) > MAX_COLUMN_STRING
                         for layout in layouts):
        return None
    buffer = np.frombuffer(data, dtype=np.uint8)
    index = np.arange(count)
    group = index % len(layouts)
    offsets = np.cumsum([0] + [layout.stride for layout in layouts])
    starts = 8 + (index // len(layouts)) * period + offsets[group]
    if starts[-1] + layouts[group[-1]].used > len(data):
        return None  # truncated: the walk says where

    u32, i32, f64 = (np.dtype(order + kind) for kind in ('u4', 'i4', 'f8'))
    fields = {name: np.empty(count, dtype) for name, dtype in (
        ('ids', np.int64), ('types', np.int64), ('actions', np.int64), ('x', float),
        ('y', float), ('scale_x', float), ('scale_y', float))}
    frames, namespaces = [None] * len(layouts), [None] * len(layouts)
    for g, layout in enumerate(layouts):
        members = group == g
        # One gather per group: every length field, the ints, the doubles, the two strings.
        lengths = np.array([offset for offset, _ in layout.lengths], dtype=np.intp)
        # The last byte of each string: a NUL where the first marker has one, and only there
        # (a string of the same length without its NUL would read one character short).
        strings = [string for string in (layout.frame, layout.ns) if string[2]]
        spans = [(lengths[:, None] + np.arange(4)).reshape(-1),
                 layout.ints + np.arange(12), layout.doubles + np.arange(80),
                 layout.frame[0] + np.arange(layout.frame[1]),
                 layout.ns[0] + np.arange(layout.ns[1]),
                 np.array([at + size - 1 for at, _, size in strings], dtype=np.intp)]
        cut = np.cumsum([span.size for span in spans])
        block = buffer[starts[members][:, None] + np.concatenate(spans)[None, :]]
        found = block[:, :cut[0]].copy().view(u32)
        if np.any(found != np.array([value for _, value in layout.lengths], dtype=u32)):
            return None
        nul = np.array([chars < size for _, chars, size in strings], dtype=bool)
        if np.any((block[:, cut[4]:cut[5]] == 0) != nul):
            return None
        ints = block[:, cut[0]:cut[1]].copy().view(i32)
        doubles = block[:, cut[1]:cut[2]].copy().view(f64)
        for name, column in (('ids', ints[:, 0]), ('types', ints[:, 1]),
                             ('actions', ints[:, 2]), ('x', doubles[:, 0]),
                             ('y', doubles[:, 1]), ('scale_x', doubles[:, 7]),
                             ('scale_y', doubles[:, 8])):
            fields[name][members] = column
        frames[g] = np.ascontiguousarray(block[:, cut[2]:cut[3]])
        namespaces[g] = np.ascontiguousarray(block[:, cut[3]:cut[4]])
    frame_codes, frame_names = _codes(frames, group)
    ns_codes, ns_names = _codes(namespaces, group)
    # header.stamp: the first 8 bytes of every marker (starts are 4-aligned), int32 + uint32
    stamp = buffer[starts[:, None] + np.arange(8)[None, :]].copy()
    stamps = stamp[:, :4].copy().view(i32)[:, 0] + 1e-9 * stamp[:, 4:].copy().view(u32)[:, 0]
    return MarkerColumns(frame_codes, frame_names, ns_codes, ns_names, **fields,
                         stamps=stamps.astype(float))


def _codes(rows: list, group: np.ndarray) -> Tuple[np.ndarray, List[str]]:
    """Code the strings of every marker (rows of bytes, one array per layout group)."""
    texts: dict = {}
    codes = np.empty(group.size, np.int64)
    for g, block in enumerate(rows):
        width = block.shape[1]
        if not width or np.array_equal(block, np.broadcast_to(block[0], block.shape)):
            # the usual case: one namespace, one frame
            text = _text(bytes(block[0]))
            codes[group == g] = texts.setdefault(text, len(texts))
            continue
        unique, inverse = np.unique(block.view(f'V{width}').reshape(-1), return_inverse=True)
        names = [_text(bytes(u)[:width]) for u in unique]
        lookup = np.array([texts.setdefault(name, len(texts)) for name in names], np.int64)
        codes[group == g] = lookup[inverse.reshape(-1)]
    return codes, list(texts)
