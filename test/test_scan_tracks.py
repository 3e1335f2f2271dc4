# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
The scan's compact objects tracked from scan to scan (navigation/tracks.py, ScanTracks).

A pillar that crosses the robot's view is tracked with its velocity and reaches the rollout's
predictive check; walls, boxes and pillars that stand still never move, while the robot
drives past them with a noisy lidar; a track the scans stopped seeing expires.  No ROS.
"""

import math

import numpy as np
import pytest

from apf_planner.config.enums import State
from apf_planner.config.params_file import load_params_file
from apf_planner.navigation.navigator import Navigator
from apf_planner.perception.compact_objects import compact_objects, MAX_TRACKED_RADIUS
from apf_planner.perception.scan_obstacles import scan_to_obstacles
from apf_planner.ros.node_parameters import check_node_parameters
from apf_planner.sim import u_traps
from apf_planner.sim.scan_simulation import simulate_scan
from scenarios import CONFIG_DIR, u_trap_navigator

PERIOD = 0.1  # s: a 10 Hz lidar
BEAMS = 360


def navigator(goal=None, **changes) -> Navigator:
    values = load_params_file(str(CONFIG_DIR / 'lidar.yaml'))
    values.update({'control_rate': 10.0, 'max_speed': 0.5, **changes})
    nav = Navigator(*check_node_parameters(values))
    if goal is not None:
        nav.set_goal(goal)
    return nav


def scan(nav: Navigator, now: float, circles, boxes=(), seed: int = 0) -> None:
    pose = nav.pose
    ranges = simulate_scan((pose.x, pose.y, pose.yaw), circles, boxes, 5.0, BEAMS, 0.1, 12.0,
                           noise=0.01, seed=seed)
    assert nav.take_scan(ranges, -math.pi, 2 * math.pi / BEAMS, 0.1, 12.0, now, now) is None


def test_a_pillar_crossing_the_view_is_tracked_with_its_velocity_and_reaches_the_rollout():
    nav = navigator(start=[-3.5, -2.0], goal=[-3.5, 2.0])
    seen = []
    for i in range(30):
        now = i * PERIOD
        scan(nav, now, [(-2.0 + 1.0 * now, 1.0, 0.3), (2.0, -2.0, 0.3)], seed=i)
        nav.tick(now)
        moving = nav.moving(now)
        if moving is not None:
            assert len(moving) == 1  # the crossing pillar, never the standing one
            seen.append(moving.velocities[0])
            assert nav.rollout.moving is moving  # the predictive check has it
    assert len(seen) >= 20  # reported from the 4th scan on (the tracker's confirmation)
    np.testing.assert_allclose(np.mean(seen, axis=0), (1.0, 0.0), atol=0.1)


def test_standing_walls_boxes_and_pillars_never_move_while_the_robot_drives_past():
    nav = navigator(start=[-3.5, -3.5], goal=[3.5, 3.0])
    circles = [(-1.0, -1.5, 0.3), (1.0, 1.0, 0.4), (2.5, -1.0, 0.2)]
    boxes = [(-2.6, 0.8, -1.4, 1.2), (-0.7, -3.2, 1.8, -2.9)]  # a box, a long one
    ticks = 0
    for i in range(400):
        now = i * PERIOD
        scan(nav, now, circles, boxes, seed=i)
        out = nav.tick(now)
        assert nav.moving(now) is None, (i, nav.pose)
        ticks += 1
        if out.state.final:
            break
    assert out.state is State.REACHED and ticks > 50


def test_only_compact_objects_are_tracked():
    pose = (0.0, 0.0, 0.0)
    ranges = simulate_scan(pose, [(1.5, 0.0, 0.3)], [(-2.0, 2.4, 2.0, 2.6)], 5.0, BEAMS,
                           0.1, 12.0)
    obstacles = scan_to_obstacles(ranges, -math.pi, 2 * math.pi / BEAMS, 0.1, 12.0, pose,
                                  (0.0, 0.0), 6.0, 0.2, 0.3)
    centers, radii = compact_objects(obstacles, pose[:2])
    assert len(obstacles.radii) > 3  # the room and the wall are many circles
    assert len(radii) == 1 and radii[0] <= MAX_TRACKED_RADIUS  # only the pillar is compact
    np.testing.assert_allclose(centers[0], (1.5, 0.0), atol=0.05)


def compact(circles, fov: float = 2 * math.pi):
    pose, beams = (0.0, 0.0, 0.0), int(BEAMS * fov / (2 * math.pi))
    increment = 2 * math.pi / BEAMS
    ranges = simulate_scan(pose, circles, (), None, beams, 0.1, 12.0, -fov / 2,
                           angle_increment=increment)
    obstacles = scan_to_obstacles(ranges, -fov / 2, increment, 0.1, 12.0, pose, (0.0, 0.0),
                                  6.0, 0.2, 0.3)
    return compact_objects(obstacles, pose[:2])


def test_an_object_wider_than_a_person_or_a_cart_is_not_tracked():
    assert len(compact([(2.5, 0.0, 0.9)])[1]) == 0  # a round table: one fitted circle
    assert len(compact([(2.5, 0.0, 0.3)])[1]) == 1


def test_a_pillar_is_tracked_at_its_centre_unless_too_little_of_it_is_in_view():
    fov = math.radians(180.0)
    centers, radii = compact([(2.0, 0.0, 0.3)], fov)  # wholly in view
    assert len(radii) == 1
    np.testing.assert_allclose(centers[0], (2.0, 0.0), atol=0.02)
    assert len(compact([(0.0, 2.0, 0.3)], fov)[1]) == 0  # half, at its edge: an arc < 60 deg


def test_boxes_standing_in_the_open_never_move_while_the_robot_drives_past():
    nav = navigator(start=[-3.5, 0.0], goal=[3.5, 0.2])
    boxes = [(-2.0, 0.7, -1.5, 1.2), (-0.5, -1.4, 0.1, -0.8), (1.0, 0.6, 1.4, 1.0),
             (2.0, -1.0, 2.7, -0.4)]
    for i in range(300):
        now = i * PERIOD
        scan(nav, now, (), boxes, seed=i)
        out = nav.tick(now)
        assert nav.moving(now) is None, (i, nav.pose)
        if out.state.final:
            break
    assert out.state is State.REACHED


def test_a_track_the_scans_no_longer_see_expires():
    nav = navigator(start=[-3.5, -2.0])
    for i in range(10):
        now = i * PERIOD
        scan(nav, now, [(-2.0 + 1.0 * now, 1.0, 0.3)], seed=i)
    last = 9 * PERIOD
    assert nav.moving(last) is not None
    assert nav.moving(last + nav.scan_tracks.config.max_gap_s + 0.01) is None


def test_with_tracking_scan_off_the_scan_is_static():
    nav = navigator(start=[-3.5, -2.0], **{'tracking.scan': False})
    for i in range(10):
        scan(nav, i * PERIOD, [(-2.0 + 1.0 * i * PERIOD, 1.0, 0.3)], seed=i)
    assert nav.scan_tracks is None and nav.moving(0.9) is None


def test_two_people_side_by_side_are_split_at_their_junction_and_both_tracked():
    # 0.05 m apart, closer than the cluster tolerance: one scan object of two arcs
    people = [(2.0, 0.33, 0.3), (2.0, -0.32, 0.3)]
    centers, radii = compact(people)
    assert len(radii) == 2  # without the junction rule: none (the pair is not round)
    for person in people:
        assert np.min(np.hypot(*(centers - person[:2]).T)) < 0.05
    # one round object's outline has no junction: still one detection, at its centre
    centers, radii = compact([(2.0, 0.0, 0.3)])
    assert len(radii) == 1
    # nor do the inside of a room's corner and a wall make round parts
    pose = (0.0, 0.0, 0.0)
    ranges = simulate_scan(pose, (), [(-2.0, 2.4, 2.0, 2.6)], 3.0, BEAMS, 0.1, 12.0,
                           noise=0.01, seed=3)
    obstacles = scan_to_obstacles(ranges, -math.pi, 2 * math.pi / BEAMS, 0.1, 12.0, pose,
                                  (0.0, 0.0), 6.0, 0.2, 0.3)
    assert len(compact_objects(obstacles, pose[:2])[1]) == 0


def test_a_person_walking_at_0_6_m_s_is_reported_moving():
    # at 10 Hz with the scan's centre noise, the markers' 99.99 % test reports motion only
    # from about 0.73 m/s: people slowing down in a crowd were static to the planner
    nav = navigator(start=[-3.5, -2.0])
    for i in range(20):
        now = i * PERIOD
        scan(nav, now, [(-2.0 + 0.6 * now, 1.0, 0.3)], seed=i)
    moving = nav.moving(19 * PERIOD)
    assert moving is not None and len(moving) == 1
    np.testing.assert_allclose(moving.velocities[0], (0.6, 0.0), atol=0.15)


def test_a_moving_track_is_not_written_into_the_lidar_belief():
    # the mover rule: a person crossing in front of a lidar-only robot leaves no wall behind
    nav = navigator(start=[-3.5, -2.0], goal=[3.5, -2.0],
                    **{'navigation.function': 'grid'})
    person = None
    for i in range(25):
        now = i * PERIOD
        person = (-2.0 + 1.0 * now, 0.0, 0.3)
        scan(nav, now, [person], seed=i)
        nav.tick(now)
    assert nav.moving(24 * PERIOD) is not None
    belief = nav.model.belief
    # the cells about the person's newest place: its newest scans' hits, left out
    ys, xs = np.mgrid[0:belief.shape[0], 0:belief.shape[1]]
    centres = np.column_stack([xs.ravel(), ys.ravel()]) * belief.resolution \
        + np.asarray(belief.origin) + 0.5 * belief.resolution
    near = np.hypot(*(centres - person[:2]).T) < person[2] + 0.15
    assert near.any() and not np.any(belief.data.ravel()[near] >= 50)


@pytest.mark.parametrize('k', [0, 3])
def test_the_corner_pieces_of_a_u_never_move_while_a_real_base_drives_into_it(k):
    # the junction rule splits the U's walls at their inner corners; a short piece about an
    # arm's end fits a small circle that moves as the robot does: taken alone (start 0) or
    # with a junction as shallow as 0.05 m (start 3) it was a phantom 0.55-0.65 m/s
    # (benchmarks/pockets.py, node_u, differential, the real base's seed k)
    nav, case, goal = u_trap_navigator('node_u', k, 'differential', held=True)
    tick = nav.tick

    def checked(now):
        out = tick(now)
        assert nav.moving(now) is None, (now, nav.pose)
        return out

    nav.tick = checked
    assert u_traps.drive(nav, case, goal, held=k)['state'] == 'reached'
