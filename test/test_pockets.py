# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
U traps seen by a lidar, without ROS: pockets, their exits, walls and the planner's memory.

The rules (sphere_world.py 2d-2e, hybrid.py 4b and 6, scan_memory.py and what the
newest scan makes it forget) one by one, then closed loops, six cases of
benchmarks/pockets.py: a Navigator on simulated scans (10 Hz, 360 beams) of U traps inside
square room walls, as the node sees them, must reach the goal behind the U without the
robot's body touching a real shape.
"""

import math

import numpy as np
import pytest

from apf_planner.planner.hybrid import HybridPlanner, Mode
from apf_planner.navigation.navigator import Navigator
from apf_planner.ros.node_parameters import check_node_parameters
from apf_planner.config.params_file import load_params_file
from apf_planner.sim.scan_simulation import box_edges, room_edges, simulate_scan
from apf_planner.perception.scan_memory import ScanMemory
from apf_planner.world.builder import build_sphere_world, COVER_DEPTH
from apf_planner.world.world import Pocket
from apf_planner.sim import u_traps as pockets
from scenarios import config_from, DEFAULTS, u_trap_run

ROBOT_RADIUS = 0.2
ROOM = 5.0
BEAMS, RANGE_MIN, RANGE_MAX = 360, 0.1, 12.0


def u_of_circles(width=2.6, depth=1.8, spacing=0.3, radius=0.2):
    """A U of touching circles, mouth towards -x: base at x = depth / 2, arms at y = +-w/2."""
    base = [(depth / 2, y) for y in np.arange(-width / 2, width / 2 + 1e-9, spacing)]
    arms = [(x, s * width / 2) for x in np.arange(-depth / 2, depth / 2, spacing)
            for s in (-1.0, 1.0)]
    centers = np.array(base + arms)
    return centers, np.full(len(centers), radius)


def build(centers, radii, robot, goal):
    return build_sphere_world([0.0, 0.0], 6.0, centers, radii, ROBOT_RADIUS,
                              keep_free=[robot, goal], clear_keep_free=True,
                              route=(robot, goal))


# --- rule 2d: the pocket and its exit ---------------------------------------------------

def test_a_robot_inside_a_u_is_in_a_pocket_whose_exit_is_its_mouth():
    centers, radii = u_of_circles()
    robot, goal = np.array([0.3, 0.0]), np.array([3.0, 0.0])
    pocket = build(centers, radii, robot, goal).pocket
    assert pocket is not None
    assert np.hypot(*(robot - pocket.center)) < pocket.radius + ROBOT_RADIUS - COVER_DEPTH
    # on the circle of radius R + 2 rho, through the mouth (towards -x), in straight sight
    assert np.hypot(*(pocket.exit - pocket.center)) == pytest.approx(
        pocket.radius + 2 * ROBOT_RADIUS)
    assert pocket.exit[0] < -0.9 - ROBOT_RADIUS and abs(pocket.exit[1]) < 0.5
    t = np.linspace(0.0, 1.0, 200)[:, None]
    line = robot + t * (pocket.exit - robot)
    gaps = np.hypot(line[:, None, 0] - centers[:, 0], line[:, None, 1] - centers[:, 1])
    assert (gaps - radii - ROBOT_RADIUS).min() > 0.0


def test_the_exit_follows_the_mouth_of_a_turned_u():
    centers, radii = u_of_circles()
    turn = np.array([[0.0, -1.0], [1.0, 0.0]])          # mouth towards -y
    robot, goal = np.array([0.0, 0.3]), np.array([0.0, 3.0])
    pocket = build(centers @ turn.T, radii, robot, goal).pocket
    assert pocket is not None and pocket.exit[1] < -0.9 - ROBOT_RADIUS


def test_in_front_of_a_wall_there_is_no_pocket():
    # a straight wall closes less than half the directions around the robot: beside, not in
    centers = np.column_stack([np.full(13, 1.0), np.linspace(-1.8, 1.8, 13)])
    radii = np.full(13, 0.2)
    built = build_sphere_world([0.0, 0.0], 6.0, centers, radii, ROBOT_RADIUS,
                               keep_free=[[0.0, 0.0], [3.0, 0.0]], clear_keep_free=True,
                               route=([0.0, 0.0], [3.0, 0.0]))
    assert built.pocket is None


def test_a_goal_inside_the_same_enclosing_circle_makes_no_pocket():
    centers, radii = u_of_circles()
    assert build(centers, radii, np.array([0.3, 0.0]), np.array([-0.5, 0.0])).pocket is None


def test_without_a_route_no_pocket_is_looked_for():
    centers, radii = u_of_circles()
    built = build_sphere_world([0.0, 0.0], 6.0, centers, radii, ROBOT_RADIUS,
                               keep_free=[[0.3, 0.0], [3.0, 0.0]], clear_keep_free=True)
    assert built.pocket is None


# --- rule 2e: walls ---------------------------------------------------------------------

def wall(x=-5.1, half_length=3.2, radius=0.38):
    """A wall as the lidar gives it: circles of 0.8 m pieces whose grown disks overlap."""
    n = int(round(2 * half_length / 0.8)) + 1
    y = np.linspace(-half_length, half_length, n)
    return np.column_stack([np.full(n, x), y]), np.full(n, radius)


def test_a_wall_with_the_robot_and_the_goal_on_one_side_is_not_merged():
    centers, radii = wall()
    built = build(centers, radii, np.array([-3.0, 0.0]), np.array([3.0, 0.0]))
    assert built.world.num_obstacles == len(radii)     # shrunk apart, not one huge circle
    assert built.world.obstacle_radii.max() < 0.25


def test_a_wall_between_the_robot_and_the_goal_is_still_merged():
    centers, radii = wall(x=0.0, half_length=2.0)
    built = build(centers, radii, np.array([-3.0, 0.0]), np.array([3.0, 0.0]))
    assert built.world.num_obstacles == 1


# --- rule 4b: the hybrid leaves a pocket by its exit ------------------------------------

def test_the_navigation_function_heads_for_the_exit_and_keeps_it_until_reached():
    centers, radii = u_of_circles()
    robot, goal = np.array([0.3, 0.0]), np.array([3.0, 0.0])
    built = build(centers, radii, robot, goal)
    config = config_from(DEFAULTS, robot_radius=ROBOT_RADIUS, start=robot.tolist(),
                         goal=goal.tolist())
    planner = HybridPlanner(config, built.world, goal, built.pocket)
    planner.mode = Mode.NAVIGATION_FUNCTION
    step = planner.step(robot).step
    assert step[0] < 0.0                          # out through the mouth, off the goal
    np.testing.assert_array_equal(planner.exit, built.pocket.exit)
    # the pocket is no longer reported (say, the robot left it by COVER_DEPTH): the exit
    # is kept until the robot is within a moving step of it, then the goal is descended to
    planner.reconfigure(config, built.world, None)
    near = built.pocket.exit + np.array([0.5, 0.0])
    planner.step(near)
    np.testing.assert_array_equal(planner.exit, built.pocket.exit)
    planner.step(built.pocket.exit + np.array([0.5 * config.step_length, 0.0]))
    assert planner.exit is None                     # on to the goal (rules 4-5 again)


def test_no_release_to_the_apf_while_heading_for_an_exit():
    centers, radii = u_of_circles()
    robot, goal = np.array([0.3, 0.0]), np.array([3.0, 0.0])
    built = build(centers, radii, robot, goal)
    config = config_from(DEFAULTS, robot_radius=ROBOT_RADIUS, start=robot.tolist(),
                         goal=goal.tolist(), navigation__release_distance=0.0,
                         navigation__release_alignment=-1.0)
    planner = HybridPlanner(config, built.world, goal, built.pocket)
    planner.mode = Mode.NAVIGATION_FUNCTION
    planner._trap_distance = math.inf               # every release condition but 4b holds
    for _ in range(5):
        planner.step(robot)
    assert planner.mode is Mode.NAVIGATION_FUNCTION


# --- the Navigator's memory and closed loops on simulated scans --------------------------

def rect(x0, y0, x1, y1):
    return np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]], float)


def u_trap(opening, inner_width=2.6, inner_depth=1.8, thickness=0.3):
    """Three boxes (polygons) forming a U about the origin whose mouth faces ``opening``."""
    w, d, t = inner_width, inner_depth, thickness
    parts = [rect(d / 2, -w / 2 - t, d / 2 + t, w / 2 + t),
             rect(-d / 2, w / 2, d / 2 + t, w / 2 + t),
             rect(-d / 2, -w / 2 - t, d / 2 + t, -w / 2)]
    a = opening - math.pi
    turn = np.array([[math.cos(a), -math.sin(a)], [math.sin(a), math.cos(a)]])
    return [p @ turn.T for p in parts]


def true_clearance(point, boxes) -> float:
    edges = np.concatenate([box_edges(boxes), room_edges(ROOM)])
    a, b = edges[:, 0], edges[:, 1]
    t = np.clip(np.sum((point - a) * (b - a), -1) / np.sum((b - a) ** 2, -1), 0.0, 1.0)
    return float(np.linalg.norm(point - (a + t[:, None] * (b - a)), axis=-1).min()) \
        - ROBOT_RADIUS


def lidar_navigator(start, kinematics='holonomic') -> Navigator:
    """Return a lidar-only Navigator in the sphere world (scan groups, their memory)."""
    values = load_params_file(str(DEFAULTS))
    values['navigation.function'] = 'sphere_world'   # auto plans a lidar-only robot on a grid
    values.update({'obstacle_sources': ['scan'], 'robot_radius': ROBOT_RADIUS,
                   'workspace.radius': 6.0, 'obstacles.x': [], 'obstacles.y': [],
                   'obstacles.radius': [], 'start': list(start), 'control_rate': 50.0,
                   'max_speed': 1.5, 'obstacle_timeout': 0.5,
                   'robot.kinematics': kinematics})
    config, values, world = check_node_parameters(values)
    return Navigator(config, values, world)


def drive(nav: Navigator, boxes, goal, seconds=60.0) -> tuple:
    """Scan at 10 Hz, tick at 50 Hz until the plan ends; return (output, smallest clearance)."""
    def scan(now):
        pose = nav.pose
        ranges = simulate_scan((pose.x, pose.y, pose.yaw), (), boxes, ROOM, BEAMS, RANGE_MIN,
                               RANGE_MAX)
        nav.take_scan(ranges, -math.pi, 2 * math.pi / BEAMS, RANGE_MIN, RANGE_MAX, now, now)

    scan(0.0)
    nav.set_goal(goal)
    worst = math.inf
    for i in range(int(seconds * 50)):
        now = i / 50.0
        if i % 5 == 0:
            scan(now)
        out = nav.tick(now)
        worst = min(worst, true_clearance(np.array(nav.pose.position), boxes))
        if out.state.final:
            break
    return out, worst


def beams_of(ranges, position):
    angles = -math.pi + 2 * math.pi / BEAMS * np.arange(BEAMS)
    return np.array(position, float), angles, np.where(np.isfinite(ranges), ranges, np.inf)


def take(nav: Navigator, boxes, now: float) -> None:
    pose = nav.pose
    ranges = simulate_scan((pose.x, pose.y, pose.yaw), (), boxes, ROOM, BEAMS, RANGE_MIN,
                           RANGE_MAX)
    nav.take_scan(ranges, -math.pi, 2 * math.pi / BEAMS, RANGE_MIN, RANGE_MAX, now, now)


def test_a_group_seen_whole_stays_one_obstacle_when_seen_in_parts():
    # Seen from in front of its mouth the U is one merged obstacle; then only its base is
    # seen (as from beside an arm seen edge-on): the remembered circle still closes it.
    boxes = u_trap(math.pi)
    nav = lidar_navigator((-3.0, 0.0))
    drive(nav, boxes, (3.0, 0.0), seconds=0.02)
    assert len(nav.memory) and nav.memory.radii.max() > 1.5
    base = boxes[:1]
    ranges = simulate_scan((-3.0, 0.0, 0.0), (), base, ROOM, BEAMS, RANGE_MIN, RANGE_MAX)
    nav.take_scan(ranges, -math.pi, 2 * math.pi / BEAMS, RANGE_MIN, RANGE_MAX, 0.1, 0.1)
    arm_tip = np.array([-0.9, 1.45])
    assert nav.world.clearance(arm_tip) < 0.0          # still inside a planning obstacle


def test_a_new_goal_forgets_the_remembered_groups():
    nav = lidar_navigator((-3.0, 0.0))
    drive(nav, u_trap(math.pi), (3.0, 0.0), seconds=0.02)
    assert len(nav.memory)
    nav.set_goal((-3.0, 2.0))
    assert len(nav.memory) == 0


# --- memory: the newest data wins ---------------------------------------------------------

def test_marker_obstacles_that_touched_for_one_message_leave_no_merged_circle():
    nav = lidar_navigator((-3.0, 0.0))
    drive(nav, [], (3.0, 0.0), seconds=0.02)
    nav.set_markers([[0.0, 1.0], [0.0, 1.5]], [0.3, 0.3], 0.1)       # touching: merged
    assert nav.world.obstacle_radii.max() > 0.5
    nav.set_markers([[0.0, 1.0], [0.0, 3.0]], [0.3, 0.3], 0.2)       # apart again
    assert len(nav.memory) == 0
    np.testing.assert_allclose(np.sort(nav.world.obstacle_radii)[-2:], 0.3)


def test_a_remembered_u_is_forgotten_at_once_when_the_scan_sees_nothing_there():
    nav = lidar_navigator((-3.0, 0.0))
    drive(nav, u_trap(math.pi), (3.0, 0.0), seconds=0.02)
    assert len(nav.memory) and nav.memory.radii.max() > 1.5
    take(nav, [], 0.1)                                               # the U is gone
    assert len(nav.memory) == 0
    assert nav.world.clearance(np.array([0.0, 0.0])) > 0.0


def test_a_remembered_u_is_forgotten_when_the_scan_sees_through_it():
    # only the arm tips are left (points inside the circle), the robot sees through the
    # middle of the U's circle to the room wall behind: free space wider than the robot
    nav = lidar_navigator((-3.0, 0.0))
    drive(nav, u_trap(math.pi), (3.0, 0.0), seconds=0.02)
    tips = [rect(-0.9, 1.3, -0.6, 1.6), rect(-0.9, -1.6, -0.6, -1.3)]
    take(nav, tips, 0.1)
    assert not (nav.memory.radii > 1.5).any()


def test_a_gap_narrower_than_the_robot_does_not_make_a_remembered_u_forgotten():
    # seen through a 0.2 m gap in its base (too narrow for the robot) the U is kept
    nav = lidar_navigator((-3.0, 0.0))
    boxes = u_trap(math.pi)
    drive(nav, boxes, (3.0, 0.0), seconds=0.02)
    remembered = nav.memory.radii.copy()
    base, arms = boxes[0], boxes[1:]
    x0, x1 = base[:, 0].min(), base[:, 0].max()
    gappy = [rect(x0, -1.9, x1, -0.1), rect(x0, 0.1, x1, 1.9), *arms]
    ranges = simulate_scan((-3.0, 0.0, 0.0), (), gappy, ROOM, BEAMS, RANGE_MIN, RANGE_MAX)
    assert np.isfinite(ranges).all() and ranges.max() > 7.0          # seen through the gap
    nav.memory.forget_unseen(nav.scan.points, beams_of(ranges, (-3.0, 0.0)), ROBOT_RADIUS)
    np.testing.assert_array_equal(nav.memory.radii, remembered)


def test_a_merged_group_with_a_remembered_circle_is_not_remembered_again():
    # memory never feeds itself: a remembered circle merged with a box seen now makes one
    # planning obstacle, which is not remembered (else it would grow scan after scan)
    nav = lidar_navigator((-3.0, 0.0))
    drive(nav, [], (3.0, 0.0), seconds=0.02)
    nav.memory.centers, nav.memory.radii = np.array([[0.0, 0.0]]), np.array([1.2])
    take(nav, [rect(1.1, -0.7, 1.4, 0.7)], 0.1)
    merged = nav.world.obstacle_radii.max()
    assert merged > 1.3                                               # merged with it
    assert 1.2 in nav.memory.radii and nav.memory.radii.max() < merged


# --- rule 6: the stall kick goes on around the nearest obstacle -------------------------------

def test_the_stall_kick_goes_to_the_robots_side_of_the_line_from_the_obstacle_to_the_goal():
    built = build_sphere_world([0.0, 0.0], 6.0, np.array([[0.0, 0.0]]), np.array([1.0]),
                               ROBOT_RADIUS)
    config = config_from(DEFAULTS, robot_radius=ROBOT_RADIUS, start=[-3.0, 0.1],
                         goal=[3.0, 0.0])
    planner = HybridPlanner(config, built.world, np.array([3.0, 0.0]))
    planner.mode = Mode.NAVIGATION_FUNCTION

    def kick(x, y):
        """The kick's y direction: +1 up, -1 down."""
        ux, uy, _ = planner._kernel.navigation_descent(x, y, planner.k)
        side = planner._kick_side(x, y)
        return np.sign(side * ux)

    assert kick(-1.5, 0.2) == 1.0 and kick(-1.5, -0.2) == -1.0
    # on the line through the centre and the goal (a saddle) the last side is kept,
    # whichever way the descent direction points there
    assert kick(-1.5, 0.0) == -1.0 and kick(-3.0, 0.0) == -1.0
    kick(-1.5, 0.3)
    assert kick(-1.5, 0.0) == 1.0


# --- closed loops: the benchmark's cases (benchmarks/pockets.py) -----------------------------

@pytest.mark.parametrize('name, k, kinematics, function', [
    ('node_u', 0, 'holonomic', 'sphere_world'),      # the node test's U
    ('turned_30', 0, 'holonomic', 'sphere_world'),   # on the U's axis: the saddle (rule 6)
    ('gappy', 1, 'holonomic', 'sphere_world'),       # a U of seven boxes with narrow gaps
    ('by_wall', 0, 'holonomic', 'sphere_world'),     # one way round: the pocket exit (2d, 4b)
    ('inside', 0, 'holonomic', 'sphere_world'),      # starting in the pocket (rules 2d, 4b)
    ('node_u', 0, 'differential', 'sphere_world'),   # the plan's head kept free
    # auto, lidar only: the belief's grid.  The nominal starts are mirror-symmetric: the
    # field's two ways round tie on the U's axis (hybrid.py, the grid tie rule).
    ('node_u', 0, 'holonomic', 'auto'),
    ('mouth_down', 0, 'holonomic', 'auto'),
    ('gappy', 0, 'differential', 'auto'),
])
def test_the_hybrid_escapes_u_traps_seen_by_a_simulated_lidar(name, k, kinematics, function):
    case = next(c for c in pockets.CASES if c.name == name)
    start, goal = pockets.starts(case)[k]
    result = u_trap_run(case, start, goal, kinematics, seconds=60.0, function=function)
    assert result['state'] == 'reached', result['reason']
    assert result['clearance'] > 0.0


def test_the_pocket_type_is_what_the_planner_gets():
    centers, radii = u_of_circles()
    pocket = build(centers, radii, np.array([0.3, 0.0]), np.array([3.0, 0.0])).pocket
    assert isinstance(pocket, Pocket) and pocket.members.size == len(radii)


# --- the newest scan wins, beam by beam (ScanMemory.forget_unseen) -------------------------
FULL_SCAN = np.linspace(-math.pi, math.pi, 360, endpoint=False)


def remembered(center, radius) -> ScanMemory:
    memory = ScanMemory()
    memory.centers, memory.radii = np.array([center], dtype=float), np.array([radius])
    return memory


def test_a_point_robot_keeps_a_remembered_circle_that_no_beam_crosses():
    memory = remembered((2.0, 0.0), 1.0)
    ranges = np.where(np.abs(FULL_SCAN) < 0.5, 1.5, np.inf)  # the beams at it end inside it
    memory.forget_unseen(np.array([[1.5, 0.0]]), (np.zeros(2), FULL_SCAN, ranges), 0.0)
    assert len(memory) == 1


def test_a_point_robot_forgets_a_remembered_circle_that_one_beam_crosses():
    memory = remembered((2.0, 0.0), 1.0)
    ranges = np.where(np.abs(FULL_SCAN) < 0.5, 1.5, np.inf)
    ranges[180] = np.inf  # straight through the centre
    memory.forget_unseen(np.array([[1.5, 0.1]]), (np.zeros(2), FULL_SCAN, ranges), 0.0)
    assert len(memory) == 0


def test_a_way_through_across_the_seam_of_a_full_scan_is_as_wide_as_both_halves():
    # behind the sensor (angle +-pi): 15 crossing beams at the start of the scan and 14 at
    # its end, 0.52 and 0.49 m wide at 2 m, together 1.01 m: wider than the robot's 0.8 m
    memory = remembered((-2.0, 0.0), 1.0)
    memory.forget_unseen(np.array([[-2.5, 0.5]]),
                         (np.zeros(2), FULL_SCAN, np.full(360, np.inf)), 0.4)
    assert len(memory) == 0


def test_the_held_out_worlds_are_reachable_and_a_closed_box_is_not():
    """benchmarks.pockets --random keeps only worlds a disc of the robot's radius can cross."""
    for case in pockets.random_cases(3, 7):
        assert case.radius in (0.2, 0.3)
        edges = np.concatenate([box_edges(case.boxes), room_edges(ROOM)])
        ends = np.array([case.start, case.goal])
        assert (pockets.distances(ends, edges, case.circles) > case.radius).all()
        assert pockets.connected(case)
    closed = pockets.Case('closed', tuple(pockets.u_parts(2.0, 2.0, 0.3))
                          + (pockets.rect(-1.3, -1.3, -1.0, 1.3),), (0.0, 0.0), (3.0, 0.0))
    assert not pockets.connected(closed)
    assert pockets.connected(closed.__class__('open', closed.boxes[:3], (0.0, 0.0), (3.0, 0.0)))


def test_a_new_goal_plans_at_once_without_the_last_goals_remembered_groups():
    nav = lidar_navigator((-3.0, 0.0))
    drive(nav, u_trap(math.pi), (3.0, 0.0), seconds=0.02)
    # a remembered circle in free space, in the planning world since the last rebuild
    nav.memory.centers, nav.memory.radii = np.array([[-2.0, 3.5]]), np.array([0.437])
    nav._rebuild()
    assert 0.437 in nav.world.obstacle_radii
    nav.set_goal((-3.0, 2.0))
    assert 0.437 not in nav.world.obstacle_radii
