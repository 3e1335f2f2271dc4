# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""The grid kernel (fields/grid_kernel.py), make_kernel, and the hybrid on a grid world."""

import math

from finite_differences import central_gradient
from hypothesis import given, settings, strategies as st
import numpy as np
import pytest

from apf_planner.config.planner_config import PlannerConfig
from apf_planner.config.table import default_values
from apf_planner.fields.grid_kernel import GridKernel, navigation_field
from apf_planner.fields.kernels import FieldKernel, make_kernel
from apf_planner.fields.repulsive import MIN_RHO
from apf_planner.planner.grid_rules import GRID_KICK_SIDE
from apf_planner.planner.hybrid import HybridPlanner, Mode
from apf_planner.planner.stall import SADDLE_KICK_STEPS
from apf_planner.sim.map_worlds import long_corridor, rack_between, rooms_and_doorways, u_traps
from apf_planner.sim.u_traps import NODE_U
from apf_planner.world.grid_world import GridWorld
from apf_planner.world.occupancy import OccupancyGrid
from apf_planner.world.world import Pocket, World

CONFIG = PlannerConfig.from_parameters({**default_values(), 'robot_radius': 0.22})
ROOMS = GridWorld(rooms_and_doorways(3).grid, 0.22)
GENERATORS = {'rooms': rooms_and_doorways, 'corridor': long_corridor, 'racks': rack_between,
              'u': u_traps}


def potential(kernel):
    return lambda q: kernel.apf_potential(float(q[0]), float(q[1]))


@settings(derandomize=True, max_examples=200, deadline=None)
@given(st.floats(0.3, 11.0), st.floats(0.3, 11.0), st.booleans())
def test_the_repulsion_is_the_gradient_of_its_potential_inside_a_cell(x, y, traditional):
    kernel = GridKernel(ROOMS, (9.0, 9.5), CONFIG.gains, traditional)
    u, v = (x - ROOMS.origin[0]) / ROOMS.resolution - 0.5, (y - ROOMS.origin[1]) / 0.05 - 0.5
    rho = kernel.surface_distance(x, y)[0]
    smooth = min(abs(u - round(u)), abs(v - round(v))) > 1e-3   # off the interpolant's seams
    if not (smooth and MIN_RHO < rho < CONFIG.influence_distance - 1e-3):
        return
    ax, ay, rx, ry, _ = kernel.apf_gradient_parts(x, y)
    expected = central_gradient(potential(kernel), (x, y), h=1e-7)
    assert np.allclose([ax + rx, ay + ry], expected, rtol=1e-5,
                       atol=1e-6 * (1.0 + np.abs(expected).max()))
    assert (rx, ry) != (0.0, 0.0)


def test_rho_is_the_clearance_field_at_cell_centres_less_the_radius():
    kernel = GridKernel(ROOMS, (9.0, 9.5), CONFIG.gains, False)
    rows, cols = 70, 33
    x, y = (cols + 0.5) * 0.05 + ROOMS.origin[0], (rows + 0.5) * 0.05 + ROOMS.origin[1]
    assert kernel.surface_distance(x, y)[0] == pytest.approx(
        ROOMS.clearance_field[rows, cols] - 0.22)


def test_the_attraction_is_the_sphere_worlds_and_an_empty_grid_does_not_repel():
    grid = OccupancyGrid(np.zeros((50, 50), dtype=np.int8), 0.1, (-2.5, -2.5))
    empty = GridWorld(grid, 0.0, bounded=False)
    sphere = World([0.0, 0.0], 100.0, np.zeros((0, 2)), np.zeros(0))
    for traditional in (False, True):
        grid_kernel = make_kernel(empty, (1.0, -2.0), CONFIG.gains, traditional)
        field_kernel = make_kernel(sphere, (1.0, -2.0), CONFIG.gains, traditional)
        assert isinstance(grid_kernel, GridKernel) and isinstance(field_kernel, FieldKernel)
        for q in [(0.3, 0.2), (-2.0, 2.4), (1.0, -2.0)]:
            assert grid_kernel.apf_gradient(*q)[:2] == pytest.approx(
                field_kernel.apf_gradient(*q)[:2], abs=1e-15)
            assert grid_kernel.apf_gradient_parts(*q)[2:4] == (0.0, 0.0)


def test_the_navigation_descent_does_not_depend_on_k():
    kernel = GridKernel(ROOMS, (9.0, 9.5), CONFIG.gains, False, 0.05)
    for q in [(1.0, 1.0), (4.3, 2.2), (7.0, 8.0)]:
        assert kernel.navigation_descent(*q, 3.0) == kernel.navigation_descent(*q, 1e5)
        ux, uy, clearance = kernel.navigation_descent(*q, 3.0)
        assert math.hypot(ux, uy) == pytest.approx(1.0)
        assert clearance == ROOMS.clearance(q)


@settings(derandomize=True, max_examples=12, deadline=None)
@given(st.sampled_from(sorted(GENERATORS)), st.integers(10, 10 ** 4))
def test_the_navigation_function_has_one_minimum_at_the_goal_over_reachable_cells(
        kind, seed):
    generated = GENERATORS[kind](seed)
    world = GridWorld(generated.grid, 0.22)
    x0, y0, x1, y1 = generated.goal_region
    rows, cols = np.nonzero(world.free)
    centres = world.grid.center_of(np.stack([rows, cols], axis=1))
    inside = np.flatnonzero((centres[:, 0] > x0) & (centres[:, 0] < x1)
                            & (centres[:, 1] > y0) & (centres[:, 1] < y1))
    goal = centres[inside[len(inside) // 2]]
    value = GridKernel(world, goal, CONFIG.gains, False).navigation.cost_to_go
    finite = np.isfinite(value)
    padded = np.pad(np.where(finite, value, np.inf), 1, constant_values=np.inf)
    lowest = np.min([padded[1 + dr:padded.shape[0] - 1 + dr, 1 + dc:padded.shape[1] - 1 + dc]
                     for dr, dc in ((0, 1), (0, -1), (1, 0), (-1, 0))], axis=0)
    minima = np.argwhere(finite & (lowest >= value))
    assert minima.tolist() == [list(world.grid.cell_of(goal)[0])]


def hybrid(world, goal, pocket=None, **changes):
    config = PlannerConfig.from_parameters({**default_values(), 'robot_radius': 0.22,
                                            **changes})
    return HybridPlanner(config, world, goal, pocket)


def run(planner, start, steps=4000):
    q, events = np.asarray(start, dtype=float), []
    for _ in range(steps):
        result = planner.step(q)
        if result.event:
            events.append(result.event)
        if result.status.final:
            break
        q = q + result.step
    return result.status.value, events


def test_a_grid_world_has_no_pocket_exit_and_a_stall_kicks_to_the_fixed_side():
    pocket = Pocket(np.array([5.0, 5.0]), 1.0, np.array([6.5, 5.0]), np.array([0, 1]))
    planner = hybrid(ROOMS, (9.0, 9.5), pocket)
    assert planner._exit.pocket is None
    planner.mode = Mode.NAVIGATION_FUNCTION
    for _ in range(2):   # the grid tie rule: the same side at every stall
        event = planner._stall(1.0, 1.0, 'a test stall')
        assert 'kicked' in event
        assert (planner._kick.steps, planner._kick.sign) == (SADDLE_KICK_STEPS, GRID_KICK_SIDE)
    assert planner.exit is None
    # An exact saddle of the field (no descent at all): the kick is across the goal's line.
    planner._kernel.navigation_descent = lambda x, y, k: (0.0, 0.0, 1.0)
    direction, _ = planner._escape_direction(1.0, 1.0)
    goal = np.array([8.0, 8.5]) / math.hypot(8.0, 8.5)
    assert direction == pytest.approx((-goal[1], goal[0]))


def mirror_symmetric_u():
    """Return a walled 10 m room with the node test's U (mouth -x), its rows mirror images."""
    data = np.zeros((200, 200), dtype=np.int8)
    data[:2, :] = data[-2:, :] = data[:, :2] = data[:, -2:] = 100
    for box in NODE_U:
        (c0, r0), (c1, r1) = np.rint((box.min(0) + 5.0) / 0.05), np.rint((box.max(0) + 5.0) / 0.05)
        data[int(r0):int(r1), int(c0):int(c1)] = 100
    assert (data == data[::-1]).all()
    return GridWorld(OccupancyGrid(data, 0.05, (-5.0, -5.0)), 0.2)


@pytest.mark.parametrize('start', [(-3.0, 0.0), (0.0, 0.0)])
def test_the_grid_tie_rule_kicks_the_plan_off_the_ridge_of_a_symmetric_u(start):
    # The axis y = 0 of the U is a ridge of the field: two equal ways round.  The cost-to-go
    # is made exactly mirror-symmetric (Dijkstra's sums and the single goal cell otherwise
    # tip it by rounding), so the descent runs along the axis into the saddle at the mouth
    # and stalls there; without the kick the stalls repeat until k_max (stuck).
    world, goal = mirror_symmetric_u(), (3.0, 0.0)
    field = navigation_field(world, goal)
    field.cost_to_go = np.minimum(field.cost_to_go, field.cost_to_go[::-1])
    field._f = np.minimum(field._f, field._f[::-1])
    planner = hybrid(world, goal, robot_radius=0.2)
    status, events = run(planner, start, steps=6000)
    assert [e for e in events if 'grid navigation function stalled' in e], events
    assert status == 'reached', events[-1]


def test_the_grid_progress_rule_measures_the_descent_by_the_fields_value():
    # Round the rack's end and back: the straight-line distance to the goal grows for many
    # steps; the cost-to-go falls all the way, so the descent never stalls.
    generated = rack_between(4)
    world = GridWorld(generated.grid, 0.22)
    x0, y0, x1, y1 = generated.start_region
    start = ((x0 + x1) / 2.0, (y0 + y1) / 2.0)
    x0, y0, x1, y1 = generated.goal_region
    goal = ((x0 + x1) / 2.0, (y0 + y1) / 2.0)
    planner = hybrid(world, goal, **{'local_minimum.patience_steps': 40,
                                     'local_minimum.detour_ratio': 0.0})
    status, events = run(planner, start, steps=6000)
    assert status == 'reached'
    assert not [e for e in events if 'stalled' in e], events


def test_the_grid_latch_rule_keeps_the_first_escape_to_the_goal():
    generated = rooms_and_doorways(11)    # its doorways trap the APF again after a release
    world = GridWorld(generated.grid, 0.22)
    x0, y0, x1, y1 = generated.start_region
    start = ((x0 + x1) / 2.0, (y0 + y1) / 2.0)
    x0, y0, x1, y1 = generated.goal_region
    for goal in [(x0 + 0.5, y1 - 0.5), ((x0 + x1) / 2.0, (y0 + y1) / 2.0), (x1 - 0.5, y0 + 0.5)]:
        planner = hybrid(world, goal)
        status, events = run(planner, start, steps=8000)
        assert status == 'reached'
        assert planner.switches == 1 and planner.mode is Mode.NAVIGATION_FUNCTION, events


def test_a_goal_whose_cell_the_field_cannot_hold_is_stuck_at_once_with_the_reason():
    # The goal point clears the wall (x < 0.5) by 0.019 m; its cell's centre does not.
    data = np.zeros((20, 40), dtype=np.int8)
    data[:, :10] = 100
    world = GridWorld(OccupancyGrid(data, 0.05, (0.0, 0.0)), 0.12, bounded=False)
    goal = (0.649, 0.5)
    assert world.check_free('goal', goal) is not None
    planner = hybrid(world, goal, robot_radius=0.12)
    status, events = run(planner, (1.8, 0.5), steps=400)
    assert status == 'stuck'
    assert 'no way to the goal: the goal cell is not free' in events[-1]
    assert planner.k == CONFIG.navigation_k          # no stall was counted before
