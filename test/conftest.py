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


@pytest.fixture
def fast_params(tmp_path):
    """Return a params file that makes the simulated node fast (ros_harness.FAST)."""
    from ros_harness import FAST, write_params
    return write_params(tmp_path, 'fast.yaml', **FAST)


@pytest.fixture
def start_node(request):
    """
    Start planner_node processes (each with a probe); at the end stop them all.

    ``start(*ros_args, namespace='', topics=None, probe=True, **probe_options)`` returns
    (NodeProcess, Probe or None).  A node whose output shows a traceback fails the test.
    """
    from ros_harness import NodeProcess, Probe  # after the domain is set above
    started = []

    def start(*ros_args, namespace='', topics=None, probe=True, **probe_options):
        node = NodeProcess(ros_args)
        started.append(node)
        if not probe:
            return node, None
        watcher = Probe(namespace, topics=topics, **probe_options)
        request.addfinalizer(watcher.destroy)
        return node, watcher

    yield start
    for node in started:
        node.stop()
    for node in started:
        assert 'Traceback' not in node.final_output, node.final_output
