# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
Topic-level test harness: the installed planner_node as a subprocess, and a probe node.

The subprocess inherits ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST and the session's
ROS_DOMAIN_ID (conftest.py).  Every wait has a deadline; nothing sleeps a fixed time.
"""

from __future__ import annotations

import math
import os
from pathlib import Path
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import time

from geometry_msgs.msg import PoseStamped, PoseWithCovarianceStamped, Twist
from lifecycle_msgs.msg import Transition
from lifecycle_msgs.srv import ChangeState, GetState
from nav_msgs.msg import Odometry, Path as PathMsg
import numpy as np
from rcl_interfaces.srv import GetParameters, SetParameters, SetParametersAtomically
import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.parameter import Parameter, parameter_value_to_python
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from std_msgs.msg import String
from visualization_msgs.msg import Marker, MarkerArray

from apf_planner.ros.cdr_writer import MarkerArrayWriter

LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)
#: markers has two latched writers (world, moving parts): a reader keeps one sample of each.
LATCHED_QUEUE = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE,
                           durability=DurabilityPolicy.TRANSIENT_LOCAL)
DEADLINE = 15.0
#: A fast simulated node for the topic-level tests (parameter values as params-file text).
FAST = {'control_rate': '400.0', 'max_speed': '20.0', 'visualization_rate': '50.0'}
#: The height (m) and colour (rgba) of marker_array_bytes' CYLINDERs: the node reads neither.
OBSTACLE_HEIGHT, NO_COLOUR = 1.0, (0.0, 0.0, 0.0, 0.0)
#: An idempotent service request is sent again after this long without a response (s).
RESEND = 2.0

# setup.cfg installs the scripts where ros2 run looks: <prefix>/lib/apf_planner (also in .venv).
_PREFIX = Path(sys.executable).parent.parent
_EXECUTABLE = shutil.which('planner_node', path=os.pathsep.join(
    [str(_PREFIX / 'lib' / 'apf_planner'), str(_PREFIX / 'bin')]))
NODE_COMMAND = [_EXECUTABLE] if _EXECUTABLE else [sys.executable, '-m',
                                                  'apf_planner.ros.planner_node']


def write_params(directory: Path, name: str = 'params.yaml', node_key: str = 'apf_planner',
                 **values) -> Path:
    """Write a params file for apf_planner (values: name -> YAML text, '__' = '.')."""
    lines = [f'{node_key}:', '  ros__parameters:']
    lines += [f"    {key.replace('__', '.')}: {text}" for key, text in values.items()]
    path = Path(directory) / name
    path.write_text('\n'.join(lines) + '\n')
    return path


class NodeProcess:
    """The planner_node executable in a subprocess, its output in a file."""

    def __init__(self, ros_args=(), env=None):
        """Start the node with ``--ros-args`` followed by ``ros_args``."""
        self._log = tempfile.NamedTemporaryFile('w+', prefix='planner_node_', suffix='.log',
                                                delete=False)
        command = NODE_COMMAND + ['--ros-args', *map(str, ros_args)]
        self.process = subprocess.Popen(command, stdout=self._log, stderr=subprocess.STDOUT,
                                        env=env or dict(os.environ), text=True)

    def output(self) -> str:
        """Return everything the node printed so far."""
        return Path(self._log.name).read_text()

    def wait_for_output(self, pattern: str, timeout: float = DEADLINE) -> re.Match:
        """Wait until the output matches ``pattern``; return the match."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            match = re.search(pattern, self.output())
            if match:
                return match
            if self.process.poll() is not None:
                match = re.search(pattern, self.output())
                if match:
                    return match
                raise AssertionError(f'node exited ({self.process.returncode}) before '
                                     f'{pattern!r}:\n{self.output()}')
            time.sleep(0.02)
        raise AssertionError(f'no {pattern!r} within {timeout} s:\n{self.output()}')

    def wait_exit(self, timeout: float = DEADLINE) -> int:
        """Wait for the process to end; return its exit status."""
        return self.process.wait(timeout=timeout)

    def interrupt(self) -> None:
        """Send SIGINT (Ctrl-C)."""
        self.process.send_signal(signal.SIGINT)

    #: Everything the process printed, to its exit (set by stop()).
    final_output = ''

    def stop(self) -> None:
        """End the process (SIGINT, then SIGKILL), keep its output and remove the log."""
        if self.process.poll() is None:
            self.process.send_signal(signal.SIGINT)
            try:
                self.process.wait(timeout=10)
            except subprocess.TimeoutExpired:
                self.process.kill()
                self.process.wait()
        self.final_output = self.output()
        self._log.close()
        os.unlink(self._log.name)


class Probe:
    """A test node that drives the planner over its topics and records what it publishes."""

    def __init__(self, namespace: str = '', node_name: str = 'apf_planner', topics=None,
                 cmd_vel_type=Twist):
        """Create the probe for the planner at ``namespace``/``node_name``."""
        topics = topics or {}
        self.node = rclpy.create_node(f"probe_{namespace.strip('/').replace('/', '_')}"
                                      f'_{os.getpid()}_{id(self)}')
        self.executor = SingleThreadedExecutor()
        self.executor.add_node(self.node)
        prefix = namespace.rstrip('/') + '/'
        self.prefix = prefix
        self.node_path = f'{prefix}{node_name}'

        def topic(name):
            return topics.get(name, prefix + name)

        self.cmd_vel, self.paths, self.markers, self.odom, self.states = [], [], [], [], []
        sub = self.node.create_subscription
        self.cmd_vel_sub = sub(cmd_vel_type, topic('cmd_vel'), self.cmd_vel.append, 50)
        sub(PathMsg, topic('path'), self.paths.append, LATCHED)
        sub(MarkerArray, topic('markers'), self.markers.append, LATCHED_QUEUE)
        sub(Odometry, topic('odom'), self.odom.append, 50)
        sub(String, f'{self.node_path}/state', lambda m: self.states.append(m.data), LATCHED)
        self.goal_pub = self.node.create_publisher(PoseStamped, topic('goal_pose'), 10)
        self.obstacles_pub = self.node.create_publisher(MarkerArray, topic('obstacles'),
                                                        LATCHED)
        self.initialpose_pub = self.node.create_publisher(PoseWithCovarianceStamped,
                                                          topic('initialpose'), 10)

    def destroy(self) -> None:
        """Destroy the probe node."""
        self.executor.remove_node(self.node)
        self.node.destroy_node()

    def spin_until(self, predicate, timeout: float = DEADLINE, what: str = 'condition'):
        """Spin until ``predicate()`` is truthy; return its value."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            value = predicate()
            if value:
                return value
            self.executor.spin_once(timeout_sec=0.02)
        raise AssertionError(f'{what() if callable(what) else what} not met within {timeout} s')

    def wait_state(self, state: str, timeout: float = DEADLINE) -> None:
        """Wait until the planner's latest ~/state is ``state``."""
        self.spin_until(lambda: self.states and self.states[-1] == state, timeout,
                        lambda: f'state {state!r} (states so far: {self.states})')

    def _wait_subscriber(self, publisher) -> None:
        self.spin_until(lambda: publisher.get_subscription_count() > 0,
                        what=f'a subscriber on {publisher.topic_name}')

    def send_goal(self, x: float, y: float, frame_id: str = 'map') -> None:
        """Publish a goal_pose (after the planner subscribed and its cmd_vel matched)."""
        self._wait_subscriber(self.goal_pub)
        self.spin_until(lambda: self.cmd_vel_sub.get_publisher_count() > 0,
                        what='the planner\'s cmd_vel publisher')
        message = PoseStamped()
        message.header.frame_id = frame_id
        message.pose.position.x, message.pose.position.y = float(x), float(y)
        message.pose.orientation.w = 1.0
        self.goal_pub.publish(message)

    def send_obstacles(self, obstacles, frame_id: str = 'map',
                       marker_type: int = Marker.CYLINDER, delete_all_first: bool = False,
                       bad_index=None, stamp=None):
        """Publish a latched obstacle set [(x, y, radius), ...].

        ``frame_id`` and ``marker_type`` apply to every marker, or only to the marker
        ``bad_index`` when it is given.  ``stamp`` (s) stamps every marker's header (else 0).
        """
        markers = [Marker(action=Marker.DELETEALL)] if delete_all_first else []
        for i, (x, y, radius) in enumerate(obstacles):
            odd = bad_index is None or i == bad_index
            marker = Marker(ns='obstacles', id=i, type=marker_type if odd else Marker.CYLINDER,
                            action=Marker.ADD)
            marker.header.frame_id = frame_id if odd else 'map'
            if stamp is not None:
                nanoseconds = int(round(stamp * 1e9))
                marker.header.stamp.sec, marker.header.stamp.nanosec = divmod(nanoseconds,
                                                                              10 ** 9)
            marker.pose.position.x, marker.pose.position.y = float(x), float(y)
            marker.pose.orientation.w = 1.0
            marker.scale.x = marker.scale.y = 2.0 * float(radius)
            marker.scale.z = 1.0
            markers.append(marker)
        self.obstacles_pub.publish(MarkerArray(markers=markers))

    def teleport(self, x: float, y: float, frame_id: str = 'map') -> None:
        """Publish an initialpose (after the planner subscribed)."""
        self._wait_subscriber(self.initialpose_pub)
        message = PoseWithCovarianceStamped()
        message.header.frame_id = frame_id
        message.pose.pose.position.x, message.pose.pose.position.y = float(x), float(y)
        message.pose.pose.orientation.w = 1.0
        self.initialpose_pub.publish(message)

    def _call(self, service_type, name: str, request, idempotent: bool = False):
        """
        Call a service and return its response.

        A fresh client can be ready before the server has matched its response reader, and
        the response is then lost (DDS discovery): an ``idempotent`` request (parameters,
        states) is sent again every RESEND s until the deadline.
        """
        client = self.node.create_client(service_type, name)
        try:
            self.spin_until(lambda: client.service_is_ready(), what=f'service {name}')
            deadline = time.monotonic() + DEADLINE
            while True:
                future = client.call_async(request)
                wait = RESEND if idempotent else DEADLINE
                try:
                    self.spin_until(future.done, timeout=min(wait, deadline - time.monotonic()),
                                    what=f'response of {name}')
                    return future.result()
                except AssertionError:
                    client.remove_pending_request(future)
                    if not idempotent or time.monotonic() >= deadline:
                        raise
        finally:
            self.node.destroy_client(client)

    def set_parameters(self, **values):
        """Set parameters over the graph ('__' = '.'); return the SetParametersResults."""
        request = SetParameters.Request(parameters=[
            Parameter(name.replace('__', '.'), value=value).to_parameter_msg()
            for name, value in values.items()])
        return self._call(SetParameters, f'{self.node_path}/set_parameters', request,
                          idempotent=True).results

    def set_parameters_atomically(self, **values):
        """Set parameters all at once over the graph; return the SetParametersResult."""
        request = SetParametersAtomically.Request(parameters=[
            Parameter(name.replace('__', '.'), value=value).to_parameter_msg()
            for name, value in values.items()])
        return self._call(SetParametersAtomically,
                          f'{self.node_path}/set_parameters_atomically', request,
                          idempotent=True).result

    def get_parameters(self, *names):
        """Get parameter values over the graph ('__' = '.')."""
        request = GetParameters.Request(names=[n.replace('__', '.') for n in names])
        response = self._call(GetParameters, f'{self.node_path}/get_parameters', request,
                              idempotent=True)
        return [parameter_value_to_python(value) for value in response.values]

    def lifecycle(self, transition_id: int) -> bool:
        """Request a lifecycle transition; return whether it succeeded."""
        request = ChangeState.Request(transition=Transition(id=transition_id))
        return self._call(ChangeState, f'{self.node_path}/change_state', request).success

    def lifecycle_state(self) -> str:
        """Return the label of the node's lifecycle state."""
        return self._call(GetState, f'{self.node_path}/get_state', GetState.Request(),
                          idempotent=True).current_state.label


class RobotPlayer:
    """
    A test robot: integrates the planner's cmd_vel (holonomic or unicycle) and publishes odom.

    It runs in the probe's executor: a timer at ``rate`` Hz integrates the last cmd_vel over
    the real time since the previous tick and publishes the pose; ``paused`` stops odom (an
    outage) while the robot keeps integrating, ``bad`` publishes a broken message instead.
    """

    def __init__(self, probe: 'Probe', x: float, y: float, yaw: float = 0.0,
                 frame_id: str = 'map', rate: float = 50.0):
        """Start at (x, y, yaw), publishing odom in ``frame_id``."""
        from apf_planner.robot.plant import Pose2D
        self.pose = Pose2D(x, y, yaw)
        self.frame_id = frame_id
        self.twist = Twist()
        self.paused = False
        self.bad: str = ''
        self.poses = [self.pose]
        node = probe.node
        self.odom_pub = node.create_publisher(Odometry, probe.prefix + 'odom', 10)
        node.create_subscription(Twist, probe.prefix + 'cmd_vel', self._on_cmd_vel, 10)
        self._last = time.monotonic()
        self.timer = node.create_timer(1.0 / rate, self._tick)

    def _on_cmd_vel(self, message: Twist) -> None:
        self.twist = message

    def _tick(self) -> None:
        from apf_planner.robot.plant import BodyTwist, predict
        now = time.monotonic()
        dt, self._last = now - self._last, now
        t = self.twist
        self.pose = predict(self.pose, BodyTwist(t.linear.x, t.linear.y, t.angular.z), dt)
        self.poses.append(self.pose)
        if self.paused:
            return
        message = Odometry()
        message.header.frame_id = 'other' if self.bad == 'frame' else self.frame_id
        message.child_frame_id = 'base_link'
        message.pose.pose.position.x = float('nan') if self.bad == 'nan' else self.pose.x
        message.pose.pose.position.y = self.pose.y
        message.pose.pose.orientation.z = math.sin(0.5 * self.pose.yaw)
        message.pose.pose.orientation.w = math.cos(0.5 * self.pose.yaw)
        self.odom_pub.publish(message)


class ObstaclePlayer:
    """
    Moving obstacles: a timer in the probe's executor publishes ``trajectory(t)`` at ``rate``.

    ``trajectory(t)`` returns [(x, y, radius), ...] (the same ns and ids in every message) for
    t seconds after ``start()`` (t = 0 until then).  Each message is recorded with the time of
    the probe's clock when it was published, so that a test can interpolate where every
    obstacle really was at any stamp (``position_at``).  ``stamped``: every marker's header
    carries that time (else its stamp is 0, unset).
    """

    def __init__(self, probe: 'Probe', trajectory, rate: float = 25.0, stamped: bool = False):
        """Publish the obstacles at t = 0 at once, then every 1 / ``rate`` s."""
        self.probe = probe
        self.trajectory = trajectory
        self.stamped = stamped
        self.samples = []  # (clock time s, [(x, y, radius), ...])
        self._started = None
        self._publish()
        self.timer = probe.node.create_timer(1.0 / rate, self._publish)

    def now(self) -> float:
        """Return the probe's clock (s); the node stamps odom with the same system clock."""
        return self.probe.node.get_clock().now().nanoseconds * 1e-9

    def start(self) -> None:
        """Start the motion (t counts from now)."""
        self._started = self.now()

    def stop(self) -> None:
        """Stop publishing."""
        self.probe.node.destroy_timer(self.timer)

    def _publish(self) -> None:
        now = self.now()
        obstacles = [tuple(map(float, o)) for o in
                     self.trajectory(0.0 if self._started is None else now - self._started)]
        self.samples.append((now, obstacles))
        self.probe.send_obstacles(obstacles, stamp=now if self.stamped else None)

    def position_at(self, index: int, times):
        """Return the (N, 2) positions of obstacle ``index`` at ``times`` (interpolated)."""
        stamps = np.array([s[0] for s in self.samples])
        xy = np.array([s[1][index][:2] for s in self.samples])
        times = np.asarray(times, dtype=float)
        return np.column_stack([np.interp(times, stamps, xy[:, 0]),
                                np.interp(times, stamps, xy[:, 1])])


# ----------------------------------------------------------------- helpers of test_node_edges.py

def first_zero_after(probe: 'Probe', start: int, timeout: float = DEADLINE) -> int:
    """
    Return the index of the first zero cmd_vel the probe received from index ``start`` on.

    A stop's state and its zero cmd_vel travel on two topics: a moving command published a
    tick before the stop may arrive after the state that names the stop.  Waits for it.
    """
    def found():
        return next((i + 1 for i in range(start, len(probe.cmd_vel))
                     if norm(probe.cmd_vel[i]) == 0.0), None)
    return probe.spin_until(found, timeout, what='a zero cmd_vel') - 1


def norm(twist) -> float:
    """Return the planar speed of a Twist (m/s)."""
    return math.hypot(twist.linear.x, twist.linear.y)


def log_lines(text: str, severity: str = 'INFO') -> list:
    """Return the lines of a node's output logged at ``severity`` (INFO, WARN, FATAL...)."""
    return [line for line in text.splitlines() if line.startswith(f'[{severity}]')]


def marker_array_bytes(circles, frame_id: str = 'map', ns: str = 'obstacles') -> bytes:
    """
    Return a serialized MarkerArray of CYLINDERs of circles [(x, y, radius), ...] (ids 0, 1, ...).

    Written by the package's MarkerArrayWriter (numpy: 10^5 markers in a second or two, where
    building the message objects takes far longer); rclpy publishes the bytes as they are.
    """
    circles = np.asarray(circles, dtype=float).reshape(-1, 3)
    writer = MarkerArrayWriter()
    writer.discs(frame_id, ns, np.arange(len(circles)), circles[:, 0], circles[:, 1],
                 circles[:, 2], OBSTACLE_HEIGHT, NO_COLOUR)
    return writer.data()


class StampRecorder:
    """Record the header stamps (s) of every odom message of the planner (a deep queue)."""

    def __init__(self, probe: 'Probe') -> None:
        """Subscribe to the probe's odom topic with room for minutes of messages."""
        self.stamps: list = []
        queue = QoSProfile(depth=10000, reliability=ReliabilityPolicy.RELIABLE)
        probe.node.create_subscription(Odometry, probe.prefix + 'odom', self._record, queue)

    def _record(self, message: Odometry) -> None:
        self.stamps.append(message.header.stamp.sec + 1e-9 * message.header.stamp.nanosec)

    def largest_gap(self, since: float = 0.0) -> float:
        """Return the largest interval (s) between consecutive stamps from ``since`` on."""
        stamps = [s for s in self.stamps if s >= since]
        return max((b - a for a, b in zip(stamps, stamps[1:])), default=0.0)


class ParameterClient:
    """One set_parameters client kept for a burst of changes (no discovery per call)."""

    def __init__(self, probe: 'Probe') -> None:
        """Create the client of the planner's set_parameters service and wait for it."""
        self.probe = probe
        self.client = probe.node.create_client(SetParameters,
                                               f'{probe.node_path}/set_parameters')
        probe.spin_until(self.client.service_is_ready, what='the set_parameters service')

    def set(self, *messages) -> list:
        """Set rcl_interfaces/Parameter messages; return the SetParametersResults."""
        future = self.client.call_async(SetParameters.Request(parameters=list(messages)))
        self.probe.spin_until(future.done, what='the set_parameters response')
        return future.result().results


def parameter_message(name: str, value=None, kind=None):
    """Return an rcl_interfaces/Parameter; ``kind`` (a ParameterType) for an empty array."""
    from rcl_interfaces.msg import Parameter as ParameterMsg, ParameterType, ParameterValue
    if kind is None:
        return Parameter(name, value=value).to_parameter_msg()
    field = {ParameterType.PARAMETER_DOUBLE_ARRAY: 'double_array_value',
             ParameterType.PARAMETER_INTEGER_ARRAY: 'integer_array_value',
             ParameterType.PARAMETER_STRING_ARRAY: 'string_array_value',
             ParameterType.PARAMETER_BOOL_ARRAY: 'bool_array_value',
             ParameterType.PARAMETER_BYTE_ARRAY: 'byte_array_value'}.get(kind)
    message = ParameterValue(type=kind)
    if field:
        setattr(message, field, list(value or []))
    return ParameterMsg(name=name, value=message)


_SUBSCRIBER = '''
import sys
import rclpy
from geometry_msgs.msg import Twist
rclpy.init()
node = rclpy.create_node('frozen_cmd_vel_reader')
received = []
sub = node.create_subscription(Twist, sys.argv[1], received.append, 10)
try:
    while rclpy.ok():
        rclpy.spin_once(node, timeout_sec=0.05)
        if len(received) == 1:  # the writer has matched this reader
            print('matched', flush=True)
            received.append(None)
except Exception:  # the context shut down by SIGTERM while waiting
    pass
'''


class FrozenSubscriber:
    """A cmd_vel reader in its own process, SIGSTOPped: it never acknowledges anything."""

    def __init__(self, topic: str = '/cmd_vel') -> None:
        """Start the reader; wait until it got a cmd_vel (the planner's writer matched it)."""
        self.process = subprocess.Popen([sys.executable, '-c', _SUBSCRIBER, topic],
                                        stdout=subprocess.PIPE, text=True)
        import select
        ready, _, _ = select.select([self.process.stdout], [], [], DEADLINE)
        line = self.process.stdout.readline() if ready else ''
        assert line.strip() == 'matched', f'the cmd_vel reader said {line!r}'

    def freeze(self) -> None:
        """Stop the reader process (SIGSTOP): it keeps its DDS endpoints but reads nothing."""
        self.process.send_signal(signal.SIGSTOP)

    def end(self) -> None:
        """Resume and end the reader."""
        self.process.send_signal(signal.SIGCONT)
        self.process.terminate()
        try:
            self.process.wait(timeout=10)
        except subprocess.TimeoutExpired:
            self.process.kill()
            self.process.wait()
        self.process.stdout.close()
