# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
The Navigator with tracked markers (navigation/tracks.py), rule by rule, without ROS.

Markers come as the node hands them over: circles, their keys (ns, id) and the message's
newest stamp, once per control period (PERIOD).  A track is reported moving from about its
fifth message on (the tracker's confirmation and significance rules).
"""

import math

import numpy as np
import pytest

from apf_planner.config.enums import State
from apf_planner.navigation.tracks import MarkerTracks, REPREDICT_S
from apf_planner.perception.kalman import MAX_OBSTACLE_SPEED
from apf_planner.perception.tracking import CONFIRM_HITS, MAX_GAP_S
from apf_planner.world.world import InvalidWorldError
from test_navigator import navigator, PERIOD

ROBOT_RADIUS = 0.3
#: A wall: it never moves.
WALL = ((5.0, 5.0), 0.5, ('walls', 0))
#: Messages after which a track moving at about 1 m/s is reported moving (and margin).
SETTLE = 10
#: tracking.position_noise of the slowest walker below: 0.6 m/s is reported moving at 0.01 m
#: (the default), not at 0.03 m (the lidar tracker's default).
SLOW = (0.45, 0.45)


def empty_room(**changes):
    """Return a navigator of the robot at (-6, 0) in an empty room, no goal, tracking on."""
    values = dict(obstacles__x=[], obstacles__y=[], obstacles__radius=[], start=[-6.0, 0.0],
                  robot_radius=ROBOT_RADIUS, max_speed=1.0, tracking__enabled=True)
    values.update(changes)
    return navigator(goal=False, **values)


def send(nav, t, obstacles, stamp=None):
    """Hand ``nav`` one message of obstacles [((x, y), radius, key), ...] at time t."""
    centers = np.array([c for c, _, _ in obstacles], dtype=float).reshape(-1, 2)
    radii = np.array([r for _, r, _ in obstacles], dtype=float)
    nav.set_markers(centers, radii, t, [k for _, _, k in obstacles], t if stamp is None else stamp)


def walker(t, velocity=(0.0, 1.2), start=(0.0, -4.0), key=('people', 7), radius=0.4):
    """Return a walker's obstacle at t: start + t velocity."""
    return ((start[0] + t * velocity[0], start[1] + t * velocity[1]), radius, key)


def in_free_space(nav, point) -> bool:
    """Return whether ``point`` is free in the navigator's real free space (static part)."""
    return nav.free_space.clearance(point[0], point[1]) > 0.0


def test_markers_with_ids_moving_across_ticks_give_a_track_with_their_velocity():
    nav = empty_room()
    for i in range(3 * SETTLE):
        t = i * PERIOD
        send(nav, t, [walker(t, (0.9, -0.6)), WALL])
        nav.tick(t)
    now = (3 * SETTLE - 1) * PERIOD
    moving = nav.moving(now)
    assert len(moving) == 1  # the walker, not the wall
    np.testing.assert_allclose(moving.velocities[0], (0.9, -0.6), atol=0.05)
    np.testing.assert_allclose(moving.centers[0], walker(now, (0.9, -0.6))[0], atol=0.02)
    # the walker left the static world (the rollout sees it moving); the wall is there
    assert in_free_space(nav, walker(now, (0.9, -0.6))[0])
    assert not in_free_space(nav, WALL[0])
    assert nav.rollout is None or nav.rollout.moving is not None


def test_a_new_track_is_static_at_its_newest_position_until_it_is_confirmed_moving():
    nav = empty_room()
    for i in range(CONFIRM_HITS - 1):  # not yet confirmed
        t = i * PERIOD
        send(nav, t, [walker(t)])
        assert nav.moving(t) is None
        assert not in_free_space(nav, walker(t)[0])  # an ordinary obstacle where last seen


def test_a_teleporting_id_does_not_become_fast():
    nav = empty_room()
    for i in range(SETTLE):
        send(nav, i * PERIOD, [walker(i * PERIOD)])
    assert nav.moving(SETTLE * PERIOD) is not None
    speeds = []
    for i in range(SETTLE, 4 * SETTLE):  # the id jumps 5 m, then walks on from there
        t = i * PERIOD
        obstacle = walker(t, start=(5.0, -4.0))
        send(nav, t, [obstacle])
        moving = nav.moving(t)
        if i == SETTLE:
            assert moving is None, 'a jump is no motion: the track is reset, static'
            assert not in_free_space(nav, obstacle[0])
        if moving is not None:
            speeds.append(float(np.hypot(*moving.velocities[0])))
    assert speeds, 'the reset track is confirmed moving again'
    assert max(speeds) < 1.3  # the walker's 1.2 m/s, never the jump's 100 m/s


@pytest.mark.parametrize('stamp_offset', [0.0, -0.5], ids=['repeat', 'backwards'])
def test_a_stamp_that_repeats_or_goes_back_gives_no_motion(stamp_offset):
    nav = empty_room()
    for i in range(SETTLE):
        send(nav, i * PERIOD, [walker(i * PERIOD)])
    last = (SETTLE - 1) * PERIOD
    moved = ((3.0, 3.0), 0.4, ('people', 7))  # far away, stamped no later than the last
    send(nav, SETTLE * PERIOD, [moved], stamp=last + stamp_offset)
    assert nav.moving(SETTLE * PERIOD) is None
    assert not in_free_space(nav, moved[0])  # static where its newest message puts it
    send(nav, (SETTLE + 1) * PERIOD, [((3.0, 3.05), 0.4, ('people', 7))])
    moving = nav.moving((SETTLE + 1) * PERIOD)
    assert moving is None or np.hypot(*moving.velocities[0]) <= MAX_OBSTACLE_SPEED


def test_the_previous_message_sent_again_changes_nothing():
    nav = empty_room()
    for i in range(SETTLE):
        send(nav, i * PERIOD, [walker(i * PERIOD)])
    version = nav.world_version
    send(nav, SETTLE * PERIOD, [walker((SETTLE - 1) * PERIOD)], stamp=(SETTLE - 1) * PERIOD)
    assert nav.moving(SETTLE * PERIOD) is not None and nav.world_version == version


def test_unset_stamps_take_the_receipt_time():
    nav = empty_room()
    for i in range(SETTLE):
        send(nav, i * PERIOD, [walker(i * PERIOD)], stamp=0.0)
    np.testing.assert_allclose(nav.moving(SETTLE * PERIOD).velocities[0], (0.0, 1.2),
                               atol=0.05)


def test_moving_obstacles_whose_messages_stopped_are_static_where_last_seen():
    nav = empty_room()
    nav.set_goal((6.0, 0.0))
    for i in range(SETTLE):
        send(nav, i * PERIOD, [walker(i * PERIOD)])
    last = walker((SETTLE - 1) * PERIOD)[0]
    assert in_free_space(nav, last)
    nav.tick(SETTLE * PERIOD)
    assert nav.rollout.moving is not None
    nav.tick((SETTLE - 1) * PERIOD + MAX_GAP_S + 0.1)  # no message for longer than the gap
    assert not in_free_space(nav, last)
    assert nav.rollout.moving is None and nav.moving(100.0) is None


def test_tracking_off_keeps_every_marker_static():
    nav = empty_room(tracking__enabled=False)
    assert nav.tracks is None
    for i in range(SETTLE):
        send(nav, i * PERIOD, [walker(i * PERIOD)])
        assert not in_free_space(nav, walker(i * PERIOD)[0])
    assert nav.moving(SETTLE * PERIOD) is None


def cover_the_goal(nav, goal):
    """Send a walker that crosses ``goal`` (up the line x = goal x) until it covers it."""
    i = 0
    while True:
        t = i * PERIOD
        obstacle = walker(t, start=(goal[0], goal[1] - 2.0))
        send(nav, t, [obstacle, WALL])
        if i >= SETTLE and math.dist(obstacle[0], goal) < 0.2:
            return i
        i += 1


def test_a_goal_a_moving_obstacle_covers_is_accepted_and_waited_for():
    nav = empty_room(start=[-2.0, 0.0])
    goal = (1.0, 0.0)
    i = cover_the_goal(nav, goal)
    nav.set_goal(goal)  # accepted: the obstacle only passes
    states = []
    for j in range(i + 1, i + 200):
        t = j * PERIOD
        send(nav, t, [walker(t, start=(goal[0], goal[1] - 2.0)), WALL])
        out = nav.tick(t)
        states.append(out.state)
        if out.state is State.GOAL_COVERED:
            assert out.twist.linear_x == out.twist.linear_y == 0.0  # the robot holds
            assert "moving obstacle (ns 'people', id 7)" in out.reason
        if out.state is State.REACHED:
            break
    assert states[0] is State.GOAL_COVERED
    assert states[-1] is State.REACHED  # the plan resumed when the obstacle had passed
    first_move = states.index(State.MOVING)
    assert State.GOAL_COVERED not in states[first_move:]


def test_a_goal_under_a_moving_obstacle_is_refused_without_tracking():
    nav = empty_room(start=[-2.0, 0.0], tracking__enabled=False)
    cover_the_goal(nav, (1.0, 0.0))
    with pytest.raises(InvalidWorldError, match='inside obstacle'):
        nav.set_goal((1.0, 0.0))


def test_a_goal_inside_a_static_obstacle_is_still_refused_with_tracking():
    nav = empty_room(start=[-2.0, 0.0])
    cover_the_goal(nav, (1.0, 0.0))
    with pytest.raises(InvalidWorldError, match='inside obstacle'):
        nav.set_goal(WALL[0])


def crossing_run(tracking: bool, speed: float):
    """Drive (-6, 0) -> (6, 0) while a walker crosses x = 0; return (min clearance, state)."""
    nav = empty_room(tracking__enabled=tracking)
    nav.set_goal((6.0, 0.0))
    clearance, out = math.inf, None
    for i in range(800):
        t = i * PERIOD
        send(nav, t, [walker(t, (0.0, speed), (0.0, -6.0))])
        out = nav.tick(t)
        if out.state is State.REACHED:
            break
        # the pose after the tick is the robot's at t + PERIOD: where is the walker then?
        (x, y), radius, _ = walker(t + PERIOD, (0.0, speed), (0.0, -6.0))
        clearance = min(clearance, math.hypot(nav.pose.x - x, nav.pose.y - y) - radius
                        - ROBOT_RADIUS)
    return clearance, out.state


@pytest.mark.parametrize('speed', [1.0, 1.5])
def test_a_crossing_walker_is_avoided_with_its_track(speed):
    clearance, state = crossing_run(True, speed)
    assert state is State.REACHED
    assert clearance > 0.0


def test_a_static_marker_world_gives_the_same_path_with_tracking_on_and_off():
    paths = []
    for tracking in (False, True):
        nav = navigator(tracking__enabled=tracking, goal=False)
        centers, radii = nav.world.obstacle_centers, nav.world.obstacle_radii
        keys = [('obstacles', i) for i in range(len(radii))]
        nav.set_goal(nav.config.goal)
        for i in range(2000):
            t = i * PERIOD
            if i % 4 == 0:  # re-sent at 5 Hz, stamped
                nav.set_markers(centers, radii, t, keys, t)
            if nav.tick(t).state.final:
                break
        paths.append(np.array(nav.rollout.points))
    assert paths[1].shape == paths[0].shape and np.array_equal(paths[0], paths[1])


def test_the_split_is_by_key_whatever_the_order_of_the_markers():
    tracks = MarkerTracks()
    for i in range(SETTLE):
        t = i * PERIOD
        obstacles = [walker(t), WALL] if i % 2 else [WALL, walker(t)]
        centers = np.array([c for c, _, _ in obstacles])
        mask = tracks.update(centers, np.array([r for _, r, _ in obstacles]),
                             [k for _, _, k in obstacles], t, t)
    assert mask.tolist() == [True, False]  # i = SETTLE - 1 is odd: the walker first
    assert tracks.moving_keys() == [('people', 7)]


def test_a_moving_obstacle_is_predicted_to_the_time_asked_at_most_every_repredict_s():
    nav = empty_room()
    for i in range(SETTLE):
        send(nav, i * PERIOD, [walker(i * PERIOD)])
    last = (SETTLE - 1) * PERIOD
    later = nav.moving(last + 0.2)
    np.testing.assert_allclose(later.centers[0], walker(last + 0.2)[0], atol=0.02)
    assert nav.moving(last + 0.2 + 0.5 * REPREDICT_S) is later  # not predicted again yet
    again = nav.moving(last + 0.2 + REPREDICT_S)
    assert again is not later
    np.testing.assert_allclose(again.centers[0], walker(last + 0.2 + REPREDICT_S)[0],
                               atol=0.02)


@pytest.mark.parametrize('noise, moving', [(0.01, True), (0.03, False)])
def test_position_noise_sets_the_slowest_motion_reported_moving(noise, moving):
    nav = empty_room(tracking__position_noise=noise)
    for i in range(4 * SETTLE):
        send(nav, i * PERIOD, [walker(i * PERIOD, SLOW)])
    assert (nav.moving(4 * SETTLE * PERIOD) is not None) is moving


def test_a_robot_waiting_for_its_goal_gets_out_of_the_way_of_the_obstacle_covering_it():
    """The wait rule: goal_covered holds the robot, unless the obstacle runs into it."""
    nav = empty_room(start=[-0.5, 0.0])
    goal, velocity = (0.5, 0.0), (-1.2, 0.0)
    start = (goal[0] + 1.2 * (SETTLE + 2) * PERIOD, 0.0)  # on the goal after SETTLE messages
    i = 0
    while True:  # the walker comes along y = 0: over the goal, then at the robot
        t = i * PERIOD
        obstacle = walker(t, velocity, start)
        send(nav, t, [obstacle, WALL])
        if i >= SETTLE and math.dist(obstacle[0], goal) < 0.3:
            break
        i += 1
    nav.set_goal(goal)
    closest, moved = math.inf, False
    for j in range(i + 1, i + 60):
        t = j * PERIOD
        obstacle = walker(t, velocity, start)
        send(nav, t, [obstacle, WALL])
        out = nav.tick(t)
        closest = min(closest, math.dist(nav.pose.position, obstacle[0]))
        if out.state is State.GOAL_COVERED and (out.twist.linear_x or out.twist.linear_y):
            moved = True
    assert moved  # it left its place while it waited for the goal
    assert closest > 0.4 + ROBOT_RADIUS  # and the walker never reached it
