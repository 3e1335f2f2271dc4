# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
Map files (a YAML file and its image) read into an OccupancyGrid as nav2_map_server reads them.

``load_map`` follows nav2_map_server's map_io (``loadMapYaml`` and ``loadMapFromFile``), so a
benchmark on a published map sees the cells the map server would publish:

* the YAML needs ``image``, ``resolution``, ``origin`` (3 numbers), ``free_thresh``,
  ``occupied_thresh`` and ``negate`` (an integer or a bool); ``mode`` is optional (trinary, any
  case);  a relative ``image`` is relative to the YAML file's directory;
* a pixel's ``shade`` in [0, 1] is the mean of its red, green and blue values; in trinary mode
  an image with an alpha channel averages in the alpha (opaque = 1) as a fourth channel;
* ``occ = shade`` with negate, else ``1 - shade``;
* trinary: occupied (100) if ``occupied_thresh < occ``, else free (0) if ``occ < free_thresh``,
  else unknown (-1): both comparisons are strict, as in map_io;
* scale: unknown if the pixel is not fully opaque, occupied / free as in trinary, else
  ``rint((occ - free_thresh) / (occupied_thresh - free_thresh) * 100)`` (ties to even);
* raw: ``round(shade * 255)`` (negate is ignored, as in map_io) if it lies in [0, 100], else
  unknown;
* image row 0 is the largest y (flipped into the grid's row order).

Beyond map_io, since OccupancyGrid has no yaw and needs a real cell size: a non-zero yaw and a
resolution that is not a positive finite number are refused.  PGM and PPM (P2, P3, P5, P6,
8 or 16 bits) are parsed here with numpy; other formats (PNG, BMP, ...) are read with Pillow if
it is installed, else refused.  Every error is a MapFileError naming the file and the reason.
"""

from __future__ import annotations

import math
import os
from typing import Mapping, Tuple

import numpy as np
import yaml

from .occupancy import FREE, OCCUPIED, OccupancyGrid, UNKNOWN

MODES = ('trinary', 'scale', 'raw')
REQUIRED_KEYS = ('image', 'resolution', 'origin', 'free_thresh', 'occupied_thresh', 'negate')
# PNM magic numbers read here, with their number of colour channels.
_PNM_CHANNELS = {b'P2': 1, b'P5': 1, b'P3': 3, b'P6': 3}
_PNM_WHITESPACE = b' \t\r\n\v\f'
# Pixel values are scaled to 16-bit quanta, as a Q16 GraphicsMagick (map_server's reader)
# holds them: an 8-bit value v is 257 v, so the shade v / 255 comes out bit for bit.
QUANTUM = 65535


class MapFileError(ValueError):
    """A map YAML or image that cannot be read; the message names the file and the reason."""


def load_map(yaml_path) -> OccupancyGrid:
    """Return the OccupancyGrid of the map YAML ``yaml_path`` (rules in the module docstring)."""
    yaml_path = os.fspath(yaml_path)
    if yaml_path.startswith('~/'):
        yaml_path = os.path.expanduser(yaml_path)  # as map_io expands a leading ~/
    params = read_map_yaml(yaml_path)
    pixels, alpha = read_image(params['image'])
    data = cells_from_pixels(pixels, alpha, params['mode'], params['negate'],
                             params['free_thresh'], params['occupied_thresh'])
    return OccupancyGrid(data=data, resolution=params['resolution'],
                         origin=(params['origin'][0], params['origin'][1]))


def read_map_yaml(yaml_path: str) -> dict:
    """Return the map YAML's parameters, checked and typed, with the image path resolved."""
    try:
        with open(yaml_path, encoding='utf-8') as stream:
            doc = yaml.safe_load(stream)
    except OSError as error:
        raise MapFileError(f'{yaml_path}: cannot read the map YAML: {error.strerror}') from None
    except yaml.YAMLError as error:
        raise MapFileError(f'{yaml_path}: not valid YAML: {error}') from None
    if not isinstance(doc, Mapping):
        raise MapFileError(f'{yaml_path}: the map YAML is not a mapping of keys')
    missing = [key for key in REQUIRED_KEYS if key not in doc]
    if missing:
        raise MapFileError(f'{yaml_path}: missing key(s) {", ".join(missing)}')
    image = doc['image']
    if not isinstance(image, str) or not image:
        raise MapFileError(f'{yaml_path}: the image tag is empty or not a file name')
    if not image.startswith('/'):
        image = os.path.join(os.path.dirname(yaml_path) or '.', image)
    resolution = _number(doc, 'resolution', yaml_path)
    if not (math.isfinite(resolution) and resolution > 0.0):
        raise MapFileError(f'{yaml_path}: resolution must be a positive number of metres per '
                           f'cell, got {doc["resolution"]!r}')
    origin = doc['origin']
    if not isinstance(origin, (list, tuple)) or len(origin) != 3:
        raise MapFileError(f'{yaml_path}: origin must be [x, y, yaw], got {origin!r}')
    origin = [_number({'origin': v}, 'origin', yaml_path) for v in origin]
    if origin[2] != 0.0:
        raise MapFileError(f'{yaml_path}: origin yaw {origin[2]} is not 0; a rotated map is '
                           f'not supported (the OccupancyGrid here has yaw 0)')
    mode = doc.get('mode', 'trinary')
    if not isinstance(mode, str) or mode.lower() not in MODES:
        raise MapFileError(f'{yaml_path}: mode must be one of {", ".join(MODES)}, got {mode!r}')
    negate = doc['negate']
    if not isinstance(negate, int):  # bool is an int too, as map_io reads int then bool
        raise MapFileError(f'{yaml_path}: negate must be an integer or a bool, got {negate!r}')
    return {'image': image, 'resolution': resolution, 'origin': origin, 'mode': mode.lower(),
            'negate': bool(negate), 'free_thresh': _number(doc, 'free_thresh', yaml_path),
            'occupied_thresh': _number(doc, 'occupied_thresh', yaml_path)}


def _number(doc: Mapping, key: str, yaml_path: str) -> float:
    """Return doc[key] as a float, as yaml-cpp's as<double> reads it (``1e3`` included)."""
    value = doc[key]
    if isinstance(value, bool) or not isinstance(value, (int, float, str)):
        raise MapFileError(f'{yaml_path}: {key} must be a number, got {value!r}')
    try:
        return float(value)
    except ValueError:
        raise MapFileError(f'{yaml_path}: {key} must be a number, got {value!r}') from None


def cells_from_pixels(pixels: np.ndarray, alpha, mode: str, negate: bool, free_thresh: float,
                      occupied_thresh: float) -> np.ndarray:
    """
    Return the int8 cells (row 0 at the smallest y) of an image's pixels.

    ``pixels`` is (H, W, 1) gray or (H, W, 3) red, green, blue, as 16-bit quanta (0 to
    ``QUANTUM``) with image row 0 at the top; ``alpha`` (H, W) quanta (``QUANTUM`` = opaque) or
    None.  A gray image without alpha goes through a table of its 65536 possible values.
    """
    if pixels.shape[2] == 1 and alpha is None:
        table = _cells(np.arange(QUANTUM + 1, dtype=np.float64), None, mode, negate,
                       free_thresh, occupied_thresh)
        return np.flipud(table[pixels[:, :, 0]])
    total = pixels.sum(axis=2, dtype=np.float64) * (3.0 if pixels.shape[2] == 1 else 1.0)
    return np.flipud(_cells(total / 3.0, alpha, mode, negate, free_thresh, occupied_thresh))


def _cells(mean: np.ndarray, alpha, mode: str, negate: bool, free_thresh: float,
           occupied_thresh: float) -> np.ndarray:
    """Return the cells of pixels whose red, green, blue mean (in quanta) is ``mean``."""
    shade = mean / QUANTUM
    if mode == 'trinary' and alpha is not None:
        shade = (3.0 * mean + alpha) / (4.0 * QUANTUM)
    occ = shade if negate else 1.0 - shade
    cells = np.full(shade.shape, UNKNOWN, dtype=np.int8)
    if mode == 'raw':
        percent = np.floor(shade * 255.0 + 0.5)  # std::round: halves away from zero (>= 0)
        known = (percent >= FREE) & (percent <= OCCUPIED)
        cells[known] = percent[known].astype(np.int8)
        return cells
    occupied = occupied_thresh < occ
    free = ~occupied & (occ < free_thresh)
    cells[occupied] = OCCUPIED
    cells[free] = FREE
    if mode == 'scale':
        between = ~occupied & ~free
        scaled = np.rint((occ - free_thresh) / (occupied_thresh - free_thresh) * 100.0)
        cells[between] = scaled[between].astype(np.int8)
        if alpha is not None:
            cells[alpha < QUANTUM] = UNKNOWN
    return cells


def read_image(path: str) -> Tuple[np.ndarray, object]:
    """Return an image's (H, W, 1 or 3) quanta and its alpha quanta (or None)."""
    try:
        with open(path, 'rb') as stream:
            raw = stream.read()
    except OSError as error:
        raise MapFileError(f'{path}: cannot read the map image: {error.strerror}') from None
    if raw[:2] in _PNM_CHANNELS:
        return read_pnm(raw, path), None
    return _read_with_pillow(path)


def read_pnm(raw: bytes, path: str = '<bytes>') -> np.ndarray:
    """Return the (H, W, 1 or 3) quanta of a PGM / PPM file's bytes."""
    magic = raw[:2]
    if magic not in _PNM_CHANNELS:
        raise MapFileError(f'{path}: not a PGM or PPM file (magic {magic!r})')
    channels = _PNM_CHANNELS[magic]
    tokens, end = _pnm_tokens(raw, 2, 3, path)
    try:
        width, height, maxval = (int(token) for token in tokens)
    except ValueError:
        raise MapFileError(f'{path}: bad PNM header {tokens!r}') from None
    if width <= 0 or height <= 0 or not 0 < maxval <= QUANTUM:
        raise MapFileError(f'{path}: bad PNM size {width} x {height} or maxval {maxval}')
    count = width * height * channels
    if magic in (b'P5', b'P6'):
        dtype = np.dtype('u1') if maxval < 256 else np.dtype('>u2')
        body = raw[end + 1:end + 1 + count * dtype.itemsize]  # one whitespace byte, then data
        if len(body) < count * dtype.itemsize:
            raise MapFileError(f'{path}: truncated image data ({len(body)} of '
                               f'{count * dtype.itemsize} bytes)')
        values = np.frombuffer(body, dtype=dtype).astype(np.int64)
    else:
        try:   # comments belong to the header only (Netpbm), the raster is numbers
            values = np.array(raw[end:].split()[:count], dtype=np.int64)
        except ValueError:
            raise MapFileError(f'{path}: a plain PNM sample is not an integer') from None
        if len(values) < count:
            raise MapFileError(f'{path}: truncated image data ({len(values)} of {count} '
                               f'samples)')
    if values.max(initial=0) > maxval:
        raise MapFileError(f'{path}: a sample exceeds maxval {maxval}')
    quanta = (values * QUANTUM + maxval // 2) // maxval  # as GraphicsMagick scales to 16 bits
    return quanta.reshape(height, width, channels)


def _pnm_tokens(raw: bytes, pos: int, count: int, path: str):
    """Return ``count`` header tokens after ``pos`` (comments skipped) and where they end."""
    tokens = []
    while len(tokens) < count:
        while pos < len(raw) and (raw[pos] in _PNM_WHITESPACE or raw[pos] == ord('#')):
            if raw[pos] == ord('#'):
                newline = raw.find(b'\n', pos)
                pos = len(raw) if newline < 0 else newline
            pos += 1
        start = pos
        while pos < len(raw) and raw[pos] not in _PNM_WHITESPACE and raw[pos] != ord('#'):
            pos += 1
        if start == pos:
            raise MapFileError(f'{path}: truncated PNM header')
        tokens.append(raw[start:pos].decode('ascii', 'replace'))
    return tokens, pos


def _read_with_pillow(path: str):
    """Return an image's quanta and alpha via Pillow (PNG, BMP, ...), or refuse."""
    try:
        from PIL import Image
    except ImportError:
        raise MapFileError(f'{path}: not a PGM / PPM file, and no reader for other formats '
                           f'(PNG, ...) is installed (Pillow)') from None
    try:
        with Image.open(path) as image:
            image.load()
            if image.mode in ('I;16', 'I;16B', 'I;16L'):  # 16-bit gray, kept whole
                return np.asarray(image, dtype=np.int64)[:, :, None], None
            has_alpha = image.mode in ('RGBA', 'LA', 'PA') or 'transparency' in image.info
            rgba = np.asarray(image.convert('RGBA' if has_alpha else 'RGB'), dtype=np.int64)
    except (OSError, ValueError, SyntaxError) as error:
        raise MapFileError(f'{path}: cannot read the map image: {error}') from None
    rgba = rgba * (QUANTUM // 255)  # 8-bit values to 16-bit quanta (257 v)
    return rgba[:, :, :3], (rgba[:, :, 3] if has_alpha else None)


#: The pixels map_saver writes in trinary mode: free, occupied and unknown.
SAVED_FREE, SAVED_OCCUPIED, SAVED_UNKNOWN = 254, 0, 205
#: The thresholds written with them: 205 reads as occ = 0.196, which is not below 0.196
#: (map_io's strict comparison), so it reads back unknown, as the TurtleBot3 maps have it.
SAVED_FREE_THRESH, SAVED_OCCUPIED_THRESH = 0.196, 0.65


def save_map(grid: OccupancyGrid, yaml_path) -> str:
    """
    Write ``grid`` as map_saver does in trinary mode (a YAML and a binary PGM beside it).

    Cells of at least 65 are occupied, UNKNOWN (-1) unknown, the rest free; load_map reads it
    back cell for cell.  Returns the YAML path.
    """
    yaml_path = os.fspath(yaml_path)
    image = os.path.splitext(yaml_path)[0] + '.pgm'
    data = np.asarray(grid.data)
    pixels = np.where(data < 0, SAVED_UNKNOWN,
                      np.where(data >= 65, SAVED_OCCUPIED, SAVED_FREE)).astype(np.uint8)
    height, width = data.shape
    with open(image, 'wb') as stream:
        stream.write(f'P5\n{width} {height}\n255\n'.encode('ascii'))
        stream.write(np.flipud(pixels).tobytes())
    doc = {'image': os.path.basename(image), 'mode': 'trinary',
           'resolution': float(grid.resolution),
           'origin': [float(grid.origin[0]), float(grid.origin[1]), 0.0], 'negate': 0,
           'occupied_thresh': SAVED_OCCUPIED_THRESH, 'free_thresh': SAVED_FREE_THRESH}
    with open(yaml_path, 'w', encoding='utf-8') as stream:
        yaml.safe_dump(doc, stream, default_flow_style=None, sort_keys=False)
    return yaml_path
