# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
Test-session set-up: keep DDS on this machine, in a ROS domain of this session's own.

ament_python tests get no domain isolation for free, so the session reserves one with
domain_coordinator (held until the session ends) before anything imports rclpy; the node
subprocesses inherit it.
"""

import contextlib
import os

import domain_coordinator
import pytest

_DOMAIN = contextlib.ExitStack()
os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
os.environ['ROS_DOMAIN_ID'] = str(_DOMAIN.enter_context(domain_coordinator.domain_id()))


def pytest_unconfigure(config):
    """Release the ROS domain."""
    _DOMAIN.close()


@pytest.fixture(scope='module')
def ros_context():
    """Initialise rclpy for a module of topic-level tests (pytestmark usefixtures)."""
    import rclpy  # after the domain is set above
    rclpy.init()
    yield
    rclpy.try_shutdown()
