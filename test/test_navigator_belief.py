# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
The belief rule (navigation/scan_belief.py, world_model.py, navigator.py), without ROS.

A Navigator with the scan source only and navigation.function grid plans on a rolling
window of what its simulated scans saw (sim/grid_lidar.simulate_grid_scan on a generated
building, not one of the shared maps): it crosses a corridor with side rooms and doorways
to a goal beyond its window without touching, its window follows it, it holds in planning
until the first field is built beside the loop, and the field is recomputed only when the
goal changes, the window moves, the path is blocked or the plan stalls.
"""

import pickle

import numpy as np
import pytest

from apf_planner.config.enums import State
from apf_planner.config.table import default_values, ParameterError
from apf_planner.fields.grid_kernel import cached_navigation_field
from apf_planner.navigation import scan_belief
from apf_planner.navigation.navigator import Navigator
from apf_planner.navigation.planning_builds import build_planning_world
from apf_planner.ros.node_parameters import check_node_parameters
from apf_planner.sim.grid_clearance import true_clearance
from apf_planner.sim.grid_lidar import (LDS01_BEAMS, LDS01_RANGE_MAX, LDS01_RANGE_MIN,
                                        simulate_grid_scan)
from apf_planner.sim.map_worlds import long_corridor, rooms_and_doorways
from apf_planner.world.grid_world import GridWorld
from apf_planner.world.occupancy import FREE, OCCUPIED, OccupancyGrid

RADIUS = 0.2
PERIOD = 0.05
SCAN_EVERY = 2  # ticks: 10 Hz at 20 Hz
INCREMENT = 2.0 * np.pi / LDS01_BEAMS


def centre(box):
    x0, y0, x1, y1 = box
    return [(x0 + x1) / 2.0, (y0 + y1) / 2.0]


def belief_navigator(grid, start, background=False, **changes):
    """Return a scan-only Navigator on the grid function, its workspace around ``grid``."""
    width, height = grid.size
    values = default_values(include_node=True)
    values.update({'obstacle_sources': ['scan'], 'robot_radius': RADIUS, 'max_speed': 0.5,
                   'control_rate': 20.0, 'start': [float(v) for v in start], 'goal': [],
                   'obstacles.x': [], 'obstacles.y': [], 'obstacles.radius': [],
                   'navigation.function': 'grid', 'obstacle_timeout': 0.5,
                   'workspace.center': [width / 2.0, height / 2.0],
                   'workspace.radius': float(np.hypot(width, height)), **changes})
    nav = Navigator(*check_node_parameters(values))
    nav.background = background
    return nav


def scan(nav, truth, now, extra_disks=None):
    """Give the Navigator one simulated LDS-01 scan of ``truth`` from where it is."""
    pose = nav.pose
    ranges = simulate_grid_scan(truth, (pose.x, pose.y, pose.yaw), extra_disks=extra_disks)
    nav.take_scan(ranges, 0.0, INCREMENT, LDS01_RANGE_MIN, LDS01_RANGE_MAX, now, now)


def build_beside(nav):
    """Build and install the planning world asked for (the background rule), if any."""
    request = nav.build_request()
    if request is not None:
        nav.install_build(build_planning_world(request))


def drive(nav, truth, seconds, background=False, every=None):
    """Drive with scans at 10 Hz; return the last output, the poses and the window origins."""
    poses, origins, out = [], [], None
    for i in range(int(seconds / PERIOD)):
        now = i * PERIOD
        if i % SCAN_EVERY == 0:
            scan(nav, truth, now)
        if background:
            build_beside(nav)
        out = nav.tick(now)
        poses.append(tuple(nav.pose.position))
        origins.append(tuple(nav.model.belief.origin))
        if every is not None:
            every(nav)
        if out.state.final:
            break
    return out, np.array(poses), origins


def window_centre(window):
    height, width = window.shape
    return np.asarray(window.origin) + 0.5 * window.resolution * np.array([width, height])


def test_the_robot_crosses_a_corridor_seen_only_by_its_scans_to_a_goal_beyond_the_window():
    world = long_corridor(3, length=12.0)
    start, goal = centre(world.start_region), centre(world.goal_region)
    nav = belief_navigator(world.grid, start, True, **{'grid.window_size': 6.0})
    scan(nav, world.grid, 0.0)
    nav.set_goal(goal)
    first = nav.tick(0.0)
    # the planning rule: the first field is computed beside the loop, the robot holds
    assert first.state is State.PLANNING and first.twist.linear_x == 0.0
    assert 'lidar belief' in first.reason
    window = nav.model.belief
    assert np.hypot(*(np.array(goal) - window_centre(window))) > 6.0  # beyond the window

    centres = []
    out, poses, origins = drive(nav, world.grid, 90.0, True,
                                every=lambda n: centres.append(window_centre(n.model.belief)))
    assert out.state is State.REACHED, out.reason
    assert true_clearance(world.grid, RADIUS, poses).min() >= 0.0
    # the window followed the robot: it moved, and the robot stayed within its inner part
    assert len(set(origins)) > 2
    offsets = np.abs(poses - np.array(centres))
    assert offsets.max() <= scan_belief.SHIFT_FRACTION * 6.0 + 0.6  # a shift per build
    assert isinstance(nav.world, GridWorld) and nav.world.grid.shape == (120, 120)


@pytest.mark.slow  # 150 s simulated, about 30 s here
def test_the_robot_crosses_rooms_and_doorways_without_touching():
    world = rooms_and_doorways(5)
    nav = belief_navigator(world.grid, centre(world.start_region))
    scan(nav, world.grid, 0.0)
    nav.set_goal(centre(world.goal_region))
    out, poses, _ = drive(nav, world.grid, 150.0)
    assert out.state is State.REACHED, out.reason
    assert true_clearance(world.grid, RADIUS, poses).min() >= 0.0


def open_room(size=8.0):
    """Return an empty square room (walls 0.2 m) of ``size`` m at 0.05 m cells."""
    n = int(round(size / 0.05))
    data = np.full((n, n), FREE, dtype=np.int8)
    data[:4, :] = data[-4:, :] = data[:, :4] = data[:, -4:] = OCCUPIED
    return OccupancyGrid(data, 0.05, (0.0, 0.0))


def test_a_scan_that_changes_nothing_on_the_path_costs_no_field_one_that_blocks_it_does():
    room = open_room()
    nav = belief_navigator(room, (2.0, 4.0))
    scan(nav, room, 0.0)
    nav.set_goal((6.0, 4.0))
    assert nav.model.field_builds == 1
    field = cached_navigation_field(nav.world, nav.goal)
    scan(nav, room, 0.1)          # the same scan again: the belief's path is free
    assert nav.model.field_builds == 1
    assert cached_navigation_field(nav.world, nav.goal) is field
    aside = (np.array([[4.0, 6.5]]), np.array([0.3]))  # off the path
    scan(nav, room, 0.2, extra_disks=aside)
    assert nav.model.field_builds == 1
    across = (np.array([[4.0, 4.0]]), np.array([0.3]))  # on the straight path to the goal
    scan(nav, room, 0.3, extra_disks=across)
    assert nav.model.field_builds == 2
    new = cached_navigation_field(nav.world, nav.goal)
    assert new is not field and not new.reachable(np.array([[3.72, 4.0]]))[0]  # its face


def test_a_stalled_plan_recomputes_the_field_at_the_next_build():
    room = open_room()
    nav = belief_navigator(room, (2.0, 4.0))
    scan(nav, room, 0.0)
    nav.set_goal((6.0, 4.0))
    nav.model.stalled = True      # as the tick sets it on a 'stalled' event
    scan(nav, room, 0.1)
    assert nav.model.field_builds == 2 and not nav.model.stalled


def test_a_new_goal_recomputes_the_field_and_the_belief_is_kept():
    room = open_room()
    nav = belief_navigator(room, (2.0, 4.0))
    scan(nav, room, 0.0)
    nav.set_goal((6.0, 4.0))
    belief = nav.model.belief
    nav.set_goal((6.0, 2.0))
    assert nav.model.field_builds == 2
    assert np.array_equal(nav.model.belief.data, belief.data)


def test_the_window_moves_when_the_robot_leaves_its_inner_part_keeping_what_it_saw():
    window = scan_belief.advance(None, 6.0, 0.05, (0.0, 0.0))
    data = window.data.copy()
    data[60, 70] = OCCUPIED                      # a wall cell seen at (0.5, 0.0)
    window = OccupancyGrid(data, window.resolution, window.origin)
    same = scan_belief.advance(window, 6.0, 0.05, (1.4, 0.0))
    assert same.origin == window.origin         # within a quarter side: not moved
    moved = scan_belief.advance(window, 6.0, 0.05, (1.6, 0.0))
    assert moved.origin != window.origin
    assert np.allclose(window_centre(moved), (1.6, 0.0), atol=0.05)
    (row, col), = moved.cell_of([[0.52, 0.02]])
    assert moved.data[row, col] == OCCUPIED      # the cells it shares are kept


def test_the_planning_grid_keeps_the_robot_free_and_the_workspace_closed():
    window = scan_belief.advance(None, 4.0, 0.05, (0.0, 0.0))
    data = window.data.copy()
    data[:] = OCCUPIED
    full = OccupancyGrid(data, 0.05, window.origin)
    grid = scan_belief.planning_grid(full, RADIUS, (0.0, 0.0), 10.0, np.zeros((0, 2)),
                                     np.zeros(0), [(0.0, 0.0)])
    assert GridWorld(grid, RADIUS, bounded=False).is_free((0.0, 0.0))
    empty = scan_belief.advance(None, 4.0, 0.05, (0.0, 0.0))
    grid = scan_belief.planning_grid(empty, RADIUS, (0.0, 0.0), 1.5, np.array([[0.5, 0.5]]),
                                     np.array([0.2]))
    (row, col), = grid.cell_of([[0.5, 0.5]])
    assert grid.data[row, col] == OCCUPIED          # a marker on the belief
    (row, col), = grid.cell_of([[1.9, 0.0]])
    assert grid.data[row, col] == OCCUPIED          # beyond the workspace disk
    (row, col), = grid.cell_of([[1.0, 0.0]])
    assert grid.data[row, col] != OCCUPIED


def test_a_window_beyond_the_cell_budget_is_refused():
    values = default_values(include_node=True)
    values.update({'obstacle_sources': ['scan'], 'grid.window_size': 60.0})
    with pytest.raises(ParameterError, match='grid.window_size: 60 m .* 1440000 cells'):
        check_node_parameters(values)


def test_auto_plans_a_lidar_only_robot_on_the_belief_and_paper_mode_on_the_sphere_world():
    room = open_room()
    nav = belief_navigator(room, (2.0, 4.0), **{'navigation.function': 'auto'})
    scan(nav, room, 0.0)
    nav.set_goal((6.0, 4.0))
    assert nav.model.uses_belief() and isinstance(nav.world, GridWorld)
    assert nav.model.belief is not None
    assert default_values()['navigation.function'] == 'auto'
    paper = belief_navigator(room, (2.0, 4.0), **{'navigation.function': 'auto',
                                                  'obstacle_sources': ['markers']})
    paper.set_goal((6.0, 4.0))     # markers only (paper mode): the sphere world
    assert not paper.model.uses_belief() and not isinstance(paper.world, GridWorld)


def test_a_build_dropped_by_the_freshness_rule_still_gives_its_belief():
    room = open_room()
    nav = belief_navigator(room, (2.0, 4.0), background=True)
    nav.set_goal((6.0, 4.0))
    scan(nav, room, 0.0)
    request = nav.build_request()
    nav.set_goal((6.0, 2.0))      # a new goal epoch while the build runs
    assert not nav.install_build(build_planning_world(request))  # the world is dropped
    window = nav.model.belief
    assert window is not None and (window.data == OCCUPIED).any()  # what the scan saw is kept


def test_the_belief_build_runs_on_a_pickled_snapshot_as_in_another_process():
    room = open_room()
    nav = belief_navigator(room, (2.0, 4.0), background=True)
    scan(nav, room, 0.0)
    nav.set_goal((6.0, 4.0))
    scan(nav, room, 0.1)
    request = pickle.loads(pickle.dumps(nav.build_request()))
    built = pickle.loads(pickle.dumps(build_planning_world(request)))
    assert nav.install_build(built)
    assert cached_navigation_field(nav.world, nav.goal) is not None
    assert (nav.model.belief.data == OCCUPIED).any()
