# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
Test-session set-up: DDS on this machine in a domain of its own, and the markers of each test.

ament_python tests get no domain isolation for free, so the session reserves one with
domain_coordinator (held until the session ends) before anything imports rclpy; the node
subprocesses inherit it.  The markers (registered in setup.cfg) come from what a test uses,
not from each file: ``ros`` for a test that uses ros_context or start_node (a module's
``pytestmark = usefixtures('ros_context')`` counts) or whose module starts NodeProcess itself;
``slow`` for the linters and the modules of SLOW_MODULES; ``property`` for hypothesis tests
(generated examples by the hundred).  ``make test-core`` runs the rest.
"""

import contextlib
import os
import sys

import domain_coordinator
import hypothesis
import pytest

_DOMAIN = contextlib.ExitStack()
os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
os.environ['ROS_DOMAIN_ID'] = str(_DOMAIN.enter_context(domain_coordinator.domain_id()))


#: Fixtures that start rclpy or a planner_node: their tests are topic-level (marker ``ros``).
ROS_FIXTURES = frozenset({'ros_context', 'start_node'})
#: Modules whose every test takes long, and why (marker ``slow``; linters are slow too).
SLOW_MODULES = {'test_colcon_layout': 'builds the package with colcon into a workspace'}


def starts_nodes(module) -> bool:
    """Whether a test module holds ros_harness.NodeProcess (it starts planner_node itself)."""
    harness = sys.modules.get('ros_harness')
    node_process = getattr(harness, 'NodeProcess', None)
    return node_process is not None and any(
        value is node_process for value in vars(module).values())


def is_property_test(item) -> bool:
    """Whether a test is a hypothesis test: @given, or a RuleBasedStateMachine's TestCase."""
    if getattr(getattr(item, 'obj', None), 'is_hypothesis_test', False):
        return True
    return isinstance(getattr(getattr(item, 'cls', None), 'settings', None),
                      hypothesis.settings)


def pytest_collection_modifyitems(config, items):
    """Mark every test ros, slow or property from what it uses (module docstring)."""
    for item in items:
        module = getattr(item, 'module', None)
        if ROS_FIXTURES.intersection(getattr(item, 'fixturenames', ())) \
                or (module is not None and starts_nodes(module)):
            item.add_marker(pytest.mark.ros)
        if item.get_closest_marker('linter') is not None \
                or (module is not None and module.__name__ in SLOW_MODULES):
            item.add_marker(pytest.mark.slow)
        if is_property_test(item):
            item.add_marker(pytest.mark.property)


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
