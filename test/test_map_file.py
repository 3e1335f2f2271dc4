# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""Map files read as nav2_map_server's map_io reads them: the shared maps and small ones."""

import os
import sys

import numpy as np
import pytest

from apf_planner.world.map_file import load_map, MapFileError, read_pnm, save_map
from apf_planner.world.occupancy import FREE, OCCUPIED, OccupancyGrid, UNKNOWN

MAPS = '/work/shared/maps'
shared = pytest.mark.skipif(not os.path.isdir(MAPS), reason='the shared maps are not here')


def write_map(folder, pixels, name='map', plain=False, maxval=255, **yaml_keys):
    """Write a PGM (PPM for (H, W, 3) pixels) and its YAML; return the YAML's path."""
    pixels = np.asarray(pixels)
    magic = {(2, False): 'P5', (2, True): 'P2', (3, False): 'P6', (3, True): 'P3'}[
        (pixels.ndim, plain)]
    header = f'{magic}\n# written by the test\n{pixels.shape[1]} {pixels.shape[0]}\n{maxval}\n'
    with open(os.path.join(folder, f'{name}.pgm'), 'wb') as stream:
        stream.write(header.encode())
        if plain:
            stream.write(' '.join(str(v) for v in pixels.ravel()).encode())
        else:
            stream.write(pixels.astype('>u2' if maxval > 255 else 'u1').tobytes())
    keys = {'image': f'{name}.pgm', 'resolution': 0.1, 'origin': [1.0, -2.0, 0.0],
            'negate': 0, 'occupied_thresh': 0.65, 'free_thresh': 0.196, **yaml_keys}
    path = os.path.join(folder, f'{name}.yaml')
    with open(path, 'w') as stream:
        for key, value in keys.items():
            if value is not None:
                stream.write(f'{key}: {value}\n')
    return path


@shared
def test_the_turtlebot3_world_reads_as_the_map_server_publishes_it():
    grid = load_map(f'{MAPS}/turtlebot3_world.yaml')
    assert grid.shape == (384, 384) and grid.resolution == 0.05
    assert grid.origin == (-10.0, -10.0)
    # The image holds 0 (walls), 254 (floor) and 205 (unknown: occ 0.19608, above 0.196).
    assert np.count_nonzero(grid.data == OCCUPIED) == 795
    assert np.count_nonzero(grid.data == FREE) == 7939
    assert np.count_nonzero(grid.data == UNKNOWN) == 138722


@shared
def test_the_turtlebot3_worlds_pillars_stand_where_gazebo_puts_them():
    # The 3 x 3 pillars at x, y in {-1.1, 0, 1.1}; read without the row flip they would stand
    # at y = -0.8 - y, so (0, 0.3) would hold the pillar at (0, -1.1).
    grid = load_map(f'{MAPS}/turtlebot3_world.yaml')
    occupied = grid.center_of(np.argwhere(grid.data == OCCUPIED))
    for x in (-1.1, 0.0, 1.1):
        for y in (-1.1, 0.0, 1.1):
            assert np.min(np.hypot(*(occupied - (x, y)).T)) < 0.15
    for point in ((0.0, 0.3), (0.0, -1.9), (0.55, 0.55)):
        row, col = grid.cell_of(point)[0]
        assert grid.data[row, col] == FREE


@shared
def test_the_warehouse_reads_as_the_map_server_publishes_it():
    grid = load_map(f'{MAPS}/warehouse.yaml')
    assert grid.shape == (1674, 1006) and grid.resolution == 0.03
    assert grid.origin == (-15.1, -25.0)
    assert np.count_nonzero(grid.data == OCCUPIED) == 30951          # pixels 0
    assert np.count_nonzero(grid.data == FREE) == 1318485 + 103807   # pixels 254 and 255
    assert np.count_nonzero(grid.data == UNKNOWN) == 230801          # pixels 205


@shared
def test_the_warehouse_files_first_pixels_are_its_top_row():
    # The image's first row starts with nine 205s, a 0 and a 254: the row at the largest y.
    grid = load_map(f'{MAPS}/warehouse.yaml')
    y = -25.0 + 1673.5 * 0.03
    expected = {-14.845: UNKNOWN, -14.815: OCCUPIED, -14.785: FREE}
    for x, value in expected.items():
        row, col = grid.cell_of((x, y))[0]
        assert (row, col) == (1673, round((x + 15.1) / 0.03 - 0.5))
        assert grid.data[row, col] == value


def test_the_row_flip_and_the_origin_place_image_row_0_at_the_largest_y(tmp_path):
    pixels = np.full((3, 4), 254)
    pixels[0, 1] = 0                      # the top row, second column
    grid = load_map(write_map(tmp_path, pixels))
    assert grid.shape == (3, 4) and grid.origin == (1.0, -2.0)
    row, col = grid.cell_of((1.0 + 1.5 * 0.1, -2.0 + 2.5 * 0.1))[0]
    assert (row, col) == (2, 1) and grid.data[row, col] == OCCUPIED
    assert np.count_nonzero(grid.data == OCCUPIED) == 1


def test_both_thresholds_are_strict_as_in_map_io(tmp_path):
    # occ = 1 - v / 255: v = 102 gives occ == 0.6 exactly, v = 153 gives occ == 0.4 exactly.
    pixels = np.array([[101, 102, 153, 154]])
    grid = load_map(write_map(tmp_path, pixels, occupied_thresh=0.6, free_thresh=0.4))
    assert grid.data[0].tolist() == [OCCUPIED, UNKNOWN, UNKNOWN, FREE]


def test_negate_makes_dark_pixels_free(tmp_path):
    pixels = np.array([[0, 255, 128]])
    assert load_map(write_map(tmp_path, pixels, negate=1)).data[0].tolist() == [
        FREE, OCCUPIED, UNKNOWN]
    assert load_map(write_map(tmp_path, pixels, negate='true')).data[0].tolist() == [
        FREE, OCCUPIED, UNKNOWN]
    assert load_map(write_map(tmp_path, pixels, negate=0)).data[0].tolist() == [
        OCCUPIED, FREE, UNKNOWN]


def test_the_mode_defaults_to_trinary_and_is_read_in_any_case(tmp_path):
    pixels = np.array([[0, 100, 255]])
    assert load_map(write_map(tmp_path, pixels)).data[0].tolist() == [OCCUPIED, UNKNOWN, FREE]
    scale = load_map(write_map(tmp_path, pixels, mode='Scale')).data[0].tolist()
    assert scale[1] not in (UNKNOWN, FREE, OCCUPIED)


def test_scale_mode_scales_occupancy_between_the_thresholds_to_0_100(tmp_path):
    # free 0.2, occupied 0.8: occ = 1 - v / 255; value rint((occ - 0.2) / 0.6 * 100).
    pixels = np.array([[0, 255, 128, 200, 51, 204]])
    grid = load_map(write_map(tmp_path, pixels, mode='scale', free_thresh=0.2,
                              occupied_thresh=0.8))
    occ = 1.0 - pixels[0] / 255.0
    between = np.rint((occ - 0.2) / 0.6 * 100.0).astype(int)
    assert grid.data[0].tolist() == [OCCUPIED, FREE, between[2], between[3], between[4],
                                     FREE]
    assert between[2:5].tolist() == [50, 3, 100]    # v = 51: occ == 0.8, scaled, not cut


def test_raw_mode_keeps_values_up_to_100_and_ignores_negate(tmp_path):
    pixels = np.array([[0, 37, 100, 101, 255]])
    for negate in (0, 1):
        grid = load_map(write_map(tmp_path, pixels, mode='raw', negate=negate))
        assert grid.data[0].tolist() == [0, 37, 100, UNKNOWN, UNKNOWN]


def test_plain_pgm_reads_as_the_binary_one_both_with_a_header_comment(tmp_path):
    pixels = np.array([[0, 205, 254], [254, 0, 205]])
    binary = load_map(write_map(tmp_path, pixels, name='binary')).data
    assert np.array_equal(load_map(write_map(tmp_path, pixels, name='plain', plain=True)).data,
                          binary)
    assert binary.tolist() == [[FREE, OCCUPIED, UNKNOWN], [OCCUPIED, UNKNOWN, FREE]]


def test_sixteen_bit_and_other_maxvals_scale_to_the_same_shade(tmp_path):
    pixels16 = np.array([[0, 65535, 13107 * 2, 13107 * 3]])   # occ 1, 0, 0.6, 0.4
    grid = load_map(write_map(tmp_path, pixels16, maxval=65535, occupied_thresh=0.55,
                              free_thresh=0.45))
    assert grid.data[0].tolist() == [OCCUPIED, FREE, OCCUPIED, FREE]
    pixels15 = np.array([[0, 15, 5, 7]])                       # occ 1, 0, 2/3, 8/15
    grid = load_map(write_map(tmp_path, pixels15, maxval=15, occupied_thresh=0.6,
                              free_thresh=0.5))
    assert grid.data[0].tolist() == [OCCUPIED, FREE, OCCUPIED, UNKNOWN]


def test_a_colour_pixel_reads_as_the_mean_of_its_channels(tmp_path):
    pixels = np.zeros((1, 2, 3), dtype=int)
    pixels[0, 0] = (255, 255, 0)          # shade 2/3: occ 1/3, between the thresholds
    pixels[0, 1] = (255, 255, 240)        # shade 0.98: free
    grid = load_map(write_map(tmp_path, pixels))
    assert grid.data[0].tolist() == [UNKNOWN, FREE]


def test_a_png_with_alpha_averages_it_in_trinary_and_is_unknown_in_scale(tmp_path):
    image = pytest.importorskip('PIL.Image')
    rgba = np.array([[[255, 255, 255, 255], [255, 255, 255, 0], [0, 0, 0, 0],
                      [255, 255, 255, 128]]], dtype=np.uint8)
    image.fromarray(rgba, 'RGBA').save(tmp_path / 'map.png')
    path = write_map(tmp_path, np.zeros((1, 1)), image='map.png')
    # trinary: shade (r + g + b + alpha) / 4: 1, 0.75 (occ 0.25), 0 (occupied), 0.875.
    assert load_map(path).data[0].tolist() == [FREE, UNKNOWN, OCCUPIED, FREE]
    scale = write_map(tmp_path, np.zeros((1, 1)), name='scale', image='map.png',
                      mode='scale')
    assert load_map(scale).data[0].tolist() == [FREE, UNKNOWN, UNKNOWN, UNKNOWN]


def test_a_png_without_a_reader_is_refused_clearly(tmp_path, monkeypatch):
    with open(tmp_path / 'map.png', 'wb') as stream:
        stream.write(b'\x89PNG\r\n\x1a\n')
    path = write_map(tmp_path, np.zeros((1, 1)), image='map.png')
    monkeypatch.setitem(sys.modules, 'PIL', None)
    with pytest.raises(MapFileError, match='no reader.*Pillow'):
        load_map(path)


def test_the_image_path_is_relative_to_the_yaml_or_absolute(tmp_path, monkeypatch):
    folder = tmp_path / 'maps'
    folder.mkdir()
    path = write_map(folder, np.array([[0, 254]]))
    monkeypatch.chdir(tmp_path)
    assert load_map(os.path.join('maps', 'map.yaml')).data[0].tolist() == [OCCUPIED, FREE]
    absolute = write_map(tmp_path, np.zeros((1, 1)), name='other',
                         image=str(folder / 'map.pgm'))
    assert load_map(absolute).data[0].tolist() == [OCCUPIED, FREE]
    assert load_map(path).shape == (1, 2)


@pytest.mark.parametrize('keys, reason', [
    ({'resolution': None}, 'missing key.*resolution'),
    ({'free_thresh': None, 'negate': None}, 'missing key.*free_thresh, negate'),
    ({'resolution': 0}, 'resolution must be a positive'),
    ({'resolution': -0.05}, 'resolution must be a positive'),
    ({'resolution': 'fine'}, 'resolution must be a number'),
    ({'origin': '[0.0, 0.0, 0.5]'}, 'yaw 0.5 is not 0'),
    ({'origin': '[0.0, 0.0]'}, r'origin must be \[x, y, yaw\]'),
    ({'mode': 'fuzzy'}, 'mode must be one of'),
    ({'negate': 'maybe'}, 'negate must be an integer or a bool'),
    ({'image': 'nowhere.pgm'}, 'nowhere.pgm: cannot read the map image'),
    ({'image': "''"}, 'image tag is empty'),
])
def test_a_bad_yaml_is_refused_with_its_reason(tmp_path, keys, reason):
    with pytest.raises(MapFileError, match=reason):
        load_map(write_map(tmp_path, np.zeros((2, 2)), **keys))


def test_bad_files_are_refused_with_their_reason(tmp_path):
    with pytest.raises(MapFileError, match='cannot read the map YAML'):
        load_map(tmp_path / 'absent.yaml')
    (tmp_path / 'list.yaml').write_text('- 1\n- 2\n')
    with pytest.raises(MapFileError, match='not a mapping'):
        load_map(tmp_path / 'list.yaml')
    (tmp_path / 'broken.yaml').write_text('image: [unclosed\n')
    with pytest.raises(MapFileError, match='not valid YAML'):
        load_map(tmp_path / 'broken.yaml')
    with pytest.raises(MapFileError, match='truncated image data'):
        read_pnm(b'P5\n4 4\n255\n' + bytes(10))
    with pytest.raises(MapFileError, match='truncated PNM header'):
        read_pnm(b'P5\n4 ')
    with pytest.raises(MapFileError, match='exceeds maxval'):
        read_pnm(b'P2\n2 1\n15\n3 16\n')
    with pytest.raises(MapFileError, match='bad PNM size'):
        read_pnm(b'P5\n0 4\n255\n')
    path = write_map(tmp_path, np.zeros((1, 1)), image='garbage.png')
    (tmp_path / 'garbage.png').write_bytes(b'not an image at all')
    with pytest.raises(MapFileError, match='garbage.png'):
        load_map(path)


def test_a_saved_map_reads_back_cell_for_cell(tmp_path):
    rng = np.random.default_rng(3)
    data = rng.choice(np.array([-1, 0, 100], dtype=np.int8), (7, 11))
    grid = OccupancyGrid(data, 0.05, (-1.25, 2.5))
    back = load_map(save_map(grid, tmp_path / 'saved.yaml'))
    assert np.array_equal(back.data, data)
    assert back.resolution == 0.05 and back.origin == (-1.25, 2.5)
