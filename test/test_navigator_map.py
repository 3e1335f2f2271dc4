# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
The map rule (navigation/world_model.py, navigator.py), without ROS.

A Navigator given a map (obstacle_sources map) plans on the map's grid and checks every step
against its cells: across a generated building of rooms and doorways (not one of the shared
maps), with the worlds built at once or beside the loop (the background rule, its builds
installed as they come); a robot waits for the first map and for the goal's field; a map
that covers the robot stops it; a refused map leaves the last good one in force.
"""

import numpy as np
import pytest

from apf_planner.config.enums import State
from apf_planner.config.table import default_values
from apf_planner.navigation.navigator import Navigator
from apf_planner.fields.grid_kernel import has_navigation_field
from apf_planner.navigation.planning_builds import build_planning_world, planning_grid
from apf_planner.ros.node_parameters import check_node_parameters
from apf_planner.config.table import ParameterError
from apf_planner.sim.grid_clearance import true_clearance
from apf_planner.sim.map_worlds import rooms_and_doorways
from apf_planner.world.occupancy import OCCUPIED

RADIUS = 0.22
PERIOD = 0.05


def centre(box):
    x0, y0, x1, y1 = box
    return [(x0 + x1) / 2.0, (y0 + y1) / 2.0]


def map_navigator(building, background=False, **changes):
    values = default_values()
    values.update({'obstacle_sources': ['map'], 'robot_radius': RADIUS, 'max_speed': 0.5,
                   'control_rate': 20.0, 'start': centre(building.start_region), 'goal': [],
                   'obstacles.x': [], 'obstacles.y': [], 'obstacles.radius': [], **changes})
    config, values, world = check_node_parameters(values)
    nav = Navigator(config, values, world)
    nav.background = background
    return nav, config


def give_map(nav, config, grid, now=0.0):
    nav.set_map(grid, config.grid_world(grid).free_space, now)


def drive(nav, seconds, background=False):
    poses, out = [], None
    for i in range(int(seconds / PERIOD)):
        if background:
            request = nav.build_request()
            if request is not None:
                nav.install_build(build_planning_world(request))
        out = nav.tick(i * PERIOD)
        poses.append(tuple(nav.pose.position))
        if out.state.final:
            break
    return out, np.array(poses)


@pytest.mark.parametrize('seed, background', [(5, False), (11, True)])
def test_the_robot_crosses_a_building_on_its_map_without_touching(seed, background):
    building = rooms_and_doorways(seed)
    nav, config = map_navigator(building, background)
    assert nav.tick(0.0).reason == 'no goal'
    give_map(nav, config, building.grid)
    nav.set_goal(centre(building.goal_region))
    first = nav.tick(0.0)
    if background:  # the goal's field is computed beside the loop: the robot waits
        assert first.state is State.PLANNING and first.twist.linear_x == 0.0
    out, poses = drive(nav, 120.0, background)
    assert out.state is State.REACHED, out.reason
    assert true_clearance(building.grid, RADIUS, poses).min() >= 0.0


def test_the_robot_waits_for_the_first_map_and_a_refused_one_says_why():
    building = rooms_and_doorways(5)
    nav, config = map_navigator(building)
    nav.set_goal(centre(building.goal_region))
    out = nav.tick(0.0)
    assert (out.state, out.reason) == (State.OBSTACLES_STALE, 'waiting for the first map')
    nav.refuse_map('map: resolution 0 is not a positive number: map unused')
    out = nav.tick(0.05)
    assert out.state is State.OBSTACLES_STALE and 'resolution 0' in out.reason


def test_a_refused_map_after_a_good_one_keeps_the_good_one_and_the_reason_says_so():
    building = rooms_and_doorways(5)
    nav, config = map_navigator(building)
    give_map(nav, config, building.grid)
    nav.set_goal(centre(building.goal_region))
    assert nav.tick(0.0).state is State.MOVING
    nav.refuse_map('map: 10 cells of data for width x height = 4 x 4: map unused')
    out = nav.tick(0.05)
    assert out.state is State.MOVING
    assert out.reason.endswith('(map: 10 cells of data for width x height = 4 x 4: map '
                               'unused; the last good map is used)')
    assert nav.model.map is building.grid


def test_a_new_map_that_covers_the_robot_stops_it():
    building = rooms_and_doorways(5)
    nav, config = map_navigator(building)
    give_map(nav, config, building.grid)
    nav.set_goal(centre(building.goal_region))
    assert nav.tick(0.0).state is State.MOVING
    covered = building.grid.data.copy()
    (row, col), = building.grid.cell_of([nav.pose.position])
    covered[row - 2:row + 3, col - 2:col + 3] = OCCUPIED
    grid = building.grid
    give_map(nav, config, type(grid)(covered, grid.resolution, grid.origin))
    out = nav.tick(0.05)
    assert out.state is State.ROBOT_COVERED and out.twist.linear_x == 0.0
    assert 'occupied cell of the map' in out.reason


def test_the_sphere_world_function_cannot_plan_on_a_map():
    building = rooms_and_doorways(5)
    with pytest.raises(ParameterError, match='sphere_world cannot plan on a map'):
        map_navigator(building, **{'navigation.function': 'sphere_world'})


def build_now(nav):
    request = nav.build_request()
    assert request is not None
    return request, build_planning_world(request)


def test_a_change_that_leaves_the_planning_grid_as_it_was_keeps_the_world_and_its_field():
    building = rooms_and_doorways(5)
    nav, config = map_navigator(building, background=True)
    give_map(nav, config, building.grid)
    goal = centre(building.goal_region)
    nav.set_goal(goal)
    assert nav.install_build(build_now(nav)[1])
    first = nav.world
    assert has_navigation_field(first, goal)
    # a circle on the map, away from the robot and the goal: a new planning grid, a new field
    free = [tuple(p) for p in building.grid.center_of(np.argwhere(first.free)[::997])
            if min(np.hypot(p[0] - goal[0], p[1] - goal[1]),
                   np.hypot(p[0] - nav.pose.x, p[1] - nav.pose.y)) > 1.5]
    spot = free[len(free) // 2]
    nav.set_markers([spot], [0.2], 0.0)
    request, built = build_now(nav)
    assert built.world is not first and nav.install_build(built)
    second = nav.world
    assert has_navigation_field(second, goal)
    # the same circle re-sent a micrometre off: the same cells, so the same world and field
    nav.set_markers([(spot[0] + 1e-6, spot[1])], [0.2], 0.05)
    request, built = build_now(nav)
    assert np.array_equal(planning_grid(request).data, second.grid.data)
    assert built.world is second and nav.install_build(built)
    assert nav.world is second and nav.world_version > 0
    # moved by a few cells: another planning grid, another world with the goal's field
    nav.set_markers([(spot[0] + 5 * building.grid.resolution, spot[1])], [0.2], 0.1)
    request, built = build_now(nav)
    assert built.world is not second and has_navigation_field(built.world, goal)
    assert not np.array_equal(built.world.grid.data, second.grid.data)


def test_a_new_goal_on_the_same_grid_gets_its_own_field():
    building = rooms_and_doorways(5)
    nav, config = map_navigator(building, background=True)
    give_map(nav, config, building.grid)
    nav.set_goal(centre(building.goal_region))
    assert nav.install_build(build_now(nav)[1])
    first = nav.world
    start = centre(building.start_region)
    other = [start[0] + 0.3, start[1]]
    nav.set_goal(other)
    assert nav.tick(0.0).state is State.PLANNING  # holds until the new goal's field is in
    request, built = build_now(nav)
    assert built.world is not first and has_navigation_field(built.world, other)
    assert nav.install_build(built) and nav.tick(0.05).state is not State.PLANNING
