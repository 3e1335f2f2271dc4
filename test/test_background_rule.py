# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
The background rule and the freshness rule (navigation/navigator.py, world_model.py).

With ``background`` set, a scan reaches the real free space (the safety check) at once and
the planning world only when a world built from build_request's snapshot is installed;
a world of an earlier goal or older than the one in use is dropped; without a scan every
build is made at once.  No ROS: the node's worker is replaced by calling the pure build.
"""

import math

import numpy as np

from apf_planner.config.enums import State
from apf_planner.config.params_file import load_params_file
from apf_planner.navigation.navigator import Navigator
from apf_planner.navigation.planning_builds import build_planning_world
from apf_planner.robot.plant import Pose2D
from apf_planner.ros.node_parameters import check_node_parameters
from apf_planner.sim.scan_simulation import simulate_scan
from scenarios import CONFIG_DIR

LIDAR = CONFIG_DIR / 'lidar.yaml'
PILLAR = (0.0, 0.0, 0.4)
PERIOD = 0.05


def lidar_navigator(background: bool, **changes) -> Navigator:
    values = load_params_file(str(LIDAR))
    values.update({'start': [-3.5, -0.2], 'control_rate': 20.0, 'max_speed': 1.0,
                   'navigation.function': 'sphere_world', **changes})  # auto: the grid belief
    config, values, world = check_node_parameters(values)
    nav = Navigator(config, values, world)
    nav.background = background
    nav.set_goal([3.5, 0.2])
    return nav


def scan(nav: Navigator, now: float, pillar=PILLAR):
    pose = nav.pose
    ranges = simulate_scan((pose.x, pose.y, pose.yaw), [pillar], (), 5.0, 360, 0.1, 12.0)
    assert nav.take_scan(ranges, -math.pi, 2 * math.pi / 360, 0.1, 12.0, now, now) is None


def build(nav: Navigator):
    request = nav.build_request()
    return None if request is None else build_planning_world(request)


def test_a_scan_is_in_the_safety_check_at_once_and_in_the_plan_when_its_world_is_installed():
    nav = lidar_navigator(True)
    nav.tick(0.0)
    version = nav.world_version
    surface = (PILLAR[0] - PILLAR[2] - 0.05, PILLAR[1])  # just off the pillar's surface
    scan(nav, 0.05)
    assert nav.free_space.clearance(*surface) <= 0.0  # the safety check has the scan now
    assert nav.world_version == version and nav.world.num_obstacles == 0  # not the plan yet
    built = build(nav)
    assert built is not None and build(nav) is None  # one request per change
    assert nav.install_build(built)
    assert nav.world_version == version + 1 and nav.world.clearance(np.array(surface)) <= 0.0


def test_without_a_scan_every_build_is_made_at_once():
    nav = lidar_navigator(True, obstacle_sources=['markers'])
    version = nav.world_version
    nav.set_markers([[0.0, 0.0]], [0.4], 0.0)
    assert nav.world_version == version + 1 and nav.build_request() is None


def test_a_world_built_for_an_earlier_goal_is_dropped():
    nav = lidar_navigator(True)
    nav.tick(0.0)
    scan(nav, 0.05)
    built = build(nav)
    nav.set_goal([3.5, -0.5])
    version = nav.world_version
    assert not nav.install_build(built) and nav.world_version == version


def test_a_world_older_than_the_one_in_use_is_dropped():
    nav = lidar_navigator(True)
    nav.tick(0.0)
    scan(nav, 0.05)
    older = build(nav)
    scan(nav, 0.1, pillar=(0.5, 0.0, 0.4))
    newer = build(nav)
    assert nav.install_build(newer)
    assert not nav.install_build(older)
    assert nav.world.clearance(np.array([0.5, 0.0])) <= 0.0  # still the newer pillar


def drive(background: bool, seconds: float = 12.0) -> list:
    """Drive past the pillar; with ``background`` each asked-for world installed at once."""
    nav = lidar_navigator(background)
    path = []
    for i in range(int(seconds / PERIOD)):
        now = 1000.0 + i * PERIOD
        if i % 2 == 0:
            scan(nav, now)
        built = build(nav) if background else None
        if built is not None:
            assert nav.install_build(built)
        out = nav.tick(now)
        path.append(tuple(nav.pose.position))
        if out.state.final:
            break
    assert out.state.value == 'reached' and len(path) > 50
    return path


def test_worlds_installed_at_once_give_the_decisions_of_builds_made_at_once():
    assert drive(True) == drive(False)


def test_the_enclosed_rule_rebuilds_at_once_under_the_background_rule():
    """A world built for where the robot was must not stop it where it is (robot_covered)."""
    nav = lidar_navigator(False, obstacle_sources=['scan', 'markers'])
    nav.tick(0.0)
    nav.set_markers([[0.0, 0.3], [0.0, -0.3]], [0.4, 0.4], 0.0)  # merged: one circle of 0.7
    scan(nav, 0.05, pillar=(3.0, -3.0, 0.2))                      # a scan: the background rule
    here = np.array([0.68, 0.0])  # inside the merge's circle, off both real markers
    assert nav.world.clearance(here) <= 0.0 < nav.free_space.clearance(*here)
    nav.background = True
    nav.teleport(Pose2D(float(here[0]), float(here[1]), 0.0))
    out = nav.tick(0.1)
    assert out.state is State.MOVING, out.reason
    assert nav.world.clearance(here) > 0.0  # the merge was given up for the robot, at once
