# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
The ROS 2 node ``apf_planner`` (executable ``planner_node``): a thin shell over the core.

It converts messages, owns the parameters, the timer and the publishers, and each tick calls
the same ``HybridPlanner.step`` that ``plan_path`` runs, then integrates the simulated point
robot by one control period (simulated time: a late tick does not change the path).  The
node is a managed (lifecycle) node; with ``autostart`` (default) it configures and activates
itself.  See README.md for the topics, QoS and parameters.
"""

from __future__ import annotations

import math
import signal
import time
from typing import Optional

from geometry_msgs.msg import PoseStamped, PoseWithCovarianceStamped, Twist, TwistStamped
from nav_msgs.msg import Odometry, Path
import numpy as np
from rcl_interfaces.msg import (FloatingPointRange, IntegerRange, ParameterDescriptor,
                                ParameterType, SetParametersResult)
import rclpy
from rclpy.duration import Duration
from rclpy.exceptions import (InvalidParameterTypeException, InvalidParameterValueException,
                              ParameterException, ParameterUninitializedException)
from rclpy.executors import ExternalShutdownException
from rclpy.lifecycle import LifecycleNode, LifecycleState, TransitionCallbackReturn
from rclpy.parameter import Parameter
from rclpy.qos import (DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy)
from rclpy.qos_overriding_options import QoSOverridingOptions
from rclpy.signals import SignalHandlerOptions
from rclpy.task import Future
from std_msgs.msg import Header, String
from visualization_msgs.msg import MarkerArray

from . import conversions
from .conversions import MessageError
from .hybrid import HybridPlanner, Status
from .parameters import (BOOL, check_value, DOUBLE, DOUBLE_ARRAY, INTEGER, NODE_NAME,
                         ParameterError, PlannerConfig, SPEC_BY_NAME, SPECS, STRING,
                         STRING_ARRAY)
from .robot import PointRobot
from .world import InvalidWorldError, World

#: Latched: the last message reaches subscribers that join later (obstacles, state, path).
LATCHED = QoSProfile(depth=1, history=HistoryPolicy.KEEP_LAST,
                     reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)
#: Commands and goals: reliable, volatile, a short queue (RViz and Nav2 defaults).
COMMANDS = QoSProfile(depth=10, history=HistoryPolicy.KEEP_LAST,
                      reliability=ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.VOLATILE)

ROS_TYPES = {DOUBLE: ParameterType.PARAMETER_DOUBLE, INTEGER: ParameterType.PARAMETER_INTEGER,
             STRING: ParameterType.PARAMETER_STRING, BOOL: ParameterType.PARAMETER_BOOL,
             DOUBLE_ARRAY: ParameterType.PARAMETER_DOUBLE_ARRAY,
             STRING_ARRAY: ParameterType.PARAMETER_STRING_ARRAY}
#: Parameters whose change rebuilds the world.
WORLD_PARAMETERS = {'workspace.center', 'workspace.radius', 'robot_radius', 'obstacles.x',
                    'obstacles.y', 'obstacles.radius'}
OBSTACLE_PARAMETERS = {'obstacles.x', 'obstacles.y', 'obstacles.radius'}
#: Parameters declared by rclpy itself, accepted in params files.
ROS_OWN_PARAMETERS = ('use_sim_time', 'start_type_description_service')

IDLE, INVALID = 'idle', 'invalid'
BASE_FRAME = 'base_link'


class StartupError(RuntimeError):
    """The node refuses to start: a parameter is wrong (the message names the key)."""


def descriptor(spec) -> ParameterDescriptor:
    """Return the ROS parameter descriptor of a ParameterSpec (continuous ranges: step 0)."""
    result = ParameterDescriptor(name=spec.name, type=ROS_TYPES[spec.kind],
                                 description=spec.description, read_only=spec.read_only)
    if spec.kind == DOUBLE and spec.low is not None:
        result.floating_point_range = [FloatingPointRange(
            from_value=float(spec.low), to_value=float(spec.high), step=0.0)]
    elif spec.kind == INTEGER and spec.low is not None:
        result.integer_range = [IntegerRange(from_value=int(spec.low), to_value=int(spec.high),
                                             step=1)]
    if spec.low_exclusive:
        result.additional_constraints = f'{spec.range_text}: the lower bound is excluded'
    if spec.choices:
        result.additional_constraints = f"one of: {', '.join(spec.choices)}"
    return result


def plain(value):
    """Return a parameter value as plain Python (arrays as lists; unset array as [])."""
    if value is None:
        return []
    if not isinstance(value, (str, bool, int, float)):
        return [v if isinstance(v, str) else float(v) for v in value]
    return value


class PlannerNode(LifecycleNode):
    """Plan towards goal_pose on the obstacle set and drive the simulated point robot."""

    def __init__(self, **kwargs) -> None:
        """Declare and check every parameter; raise StartupError naming a refused key."""
        super().__init__(NODE_NAME, **kwargs)
        self._declare_parameters()
        values = self._parameter_values()
        try:
            self._config, self._node_values, world = self._check(values)
        except (ParameterError, InvalidWorldError) as error:
            raise StartupError(str(error)) from error
        self._param_world = world
        self._world = world
        self._obstacles_from_topic = False
        self.add_on_set_parameters_callback(self._on_set_parameters)
        self.finished = Future()
        self._pending: Optional[tuple] = None
        self._robot = PointRobot(self._config.start)
        self._goal: Optional[np.ndarray] = None
        self._planner: Optional[HybridPlanner] = None
        self._path: list = []          # PoseStamped messages of the travelled path
        self._travelled = 0.0
        self._state = ''
        self._active = False
        self._timer = None
        self._publishers_ready = False
        self._marker_keys: set = set()
        self._world_markers: Optional[list] = None
        self._last_visualization = -math.inf
        self._world_keys: set = set()
        self._goal_started = 0.0

    # ----------------------------------------------------------------- parameters
    def _declare_parameters(self) -> None:
        """Declare every parameter with its descriptor; refuse a wrong type or range."""
        for spec in SPECS:
            default = spec.default
            if isinstance(default, list) and not default:
                default = Parameter.Type.DOUBLE_ARRAY  # rclpy cannot infer [] as double[]
            try:
                self.declare_parameter(spec.name, default, descriptor(spec))
            except (InvalidParameterTypeException, InvalidParameterValueException,
                    ParameterException) as error:
                raise StartupError(f'{spec.name}: {error}') from error
        declared = set(SPEC_BY_NAME) | set(ROS_OWN_PARAMETERS)
        overrides = getattr(self, '_parameter_overrides', {}) or {}
        unknown = sorted(name for name in overrides
                         if name not in declared and not name.startswith('qos_overrides.'))
        if unknown:
            raise StartupError(f'{unknown[0]}: unknown parameter (not one of apf_planner\'s; '
                               'see README.md)')

    def _parameter_values(self) -> dict:
        """Return {name: plain value} of every declared parameter (unset array -> [])."""
        values = {}
        for spec in SPECS:
            try:
                values[spec.name] = plain(self.get_parameter(spec.name).value)
            except ParameterUninitializedException:
                values[spec.name] = []
        return values

    def _check(self, values: dict):
        """Check a whole parameter set; return (config, node values, world) or raise."""
        node_values = {name: check_value(SPEC_BY_NAME[name], value)
                       for name, value in values.items() if SPEC_BY_NAME[name].node_only}
        config = PlannerConfig.from_parameters(values)  # ignores the node-only values
        world = config.world()
        world.check_free('start', config.start)
        if config.goal:
            world.check_free('goal', config.goal)
        return config, node_values, world

    def _on_set_parameters(self, parameters: list) -> SetParametersResult:
        """Validate a runtime change as a whole; accept it for the next tick or refuse it."""
        values = self._parameter_values()
        changed = set()
        for parameter in parameters:
            if parameter.name in SPEC_BY_NAME:
                values[parameter.name] = plain(parameter.value)
                changed.add(parameter.name)
        if not changed:
            return SetParametersResult(successful=True)
        try:
            config, node_values, param_world = self._check(values)
            world = self._next_world(param_world, changed)
            if self._goal is not None:
                world.check_free('current goal', self._goal)
            world.check_free('robot position', self._robot.position)
        except (ParameterError, InvalidWorldError) as error:
            self.get_logger().warning(f'parameter change refused: {error}')
            return SetParametersResult(successful=False, reason=str(error))
        self._pending = (config, node_values, param_world, world, changed)
        self.get_logger().info(f"parameter change accepted ({', '.join(sorted(changed))}); "
                               'applied from the next tick')
        return SetParametersResult(successful=True)

    def _next_world(self, param_world: World, changed: set) -> World:
        """Return the world after a parameter change: obstacles from the latest source."""
        if not changed & WORLD_PARAMETERS:
            return self._world
        if self._obstacles_from_topic and not changed & OBSTACLE_PARAMETERS:
            world = World(param_world.center, param_world.radius, self._world.obstacle_centers,
                          self._world.obstacle_radii, param_world.robot_radius)

            return world
        return param_world

    def _apply_pending(self) -> None:
        """Apply an accepted parameter change (called at the start of a tick)."""
        config, node_values, param_world, world, changed = self._pending
        self._pending = None
        self._config, self._node_values, self._param_world = config, node_values, param_world
        if changed & OBSTACLE_PARAMETERS:
            self._obstacles_from_topic = False
        if world is not self._world:
            self._set_world(world)
        if 'goal' in changed and config.goal:
            self._set_goal(np.array(config.goal), 'goal parameter changed')
        elif self._goal is not None:
            self._replan('parameters changed')

    # ----------------------------------------------------------------- lifecycle
    def on_configure(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Create the publishers and subscriptions; place the robot at ``start``."""
        overriding = QoSOverridingOptions.with_default_policies()
        self._cmd_vel_type = TwistStamped if self._node_values['enable_stamped_cmd_vel'] \
            else Twist
        self._cmd_vel_pub = self.create_publisher(self._cmd_vel_type, 'cmd_vel', COMMANDS)
        self._cmd_vel_msg = self._cmd_vel_type()
        if self._cmd_vel_type is TwistStamped:
            self._cmd_vel_msg.header.frame_id = BASE_FRAME
        self._odom_msg = conversions.odometry([0.0, 0.0], [0.0, 0.0], self._header(),
                                              BASE_FRAME)
        self._path_pub = self.create_publisher(Path, 'path', LATCHED)
        self._markers_pub = self.create_publisher(MarkerArray, 'markers', LATCHED)
        self._world_markers_pub = self.create_publisher(MarkerArray, 'markers', LATCHED)
        self._odom_pub = self.create_publisher(Odometry, 'odom', COMMANDS)
        self._state_pub = self.create_publisher(String, '~/state', LATCHED)
        self._subscriptions_ = [
            self.create_subscription(PoseStamped, 'goal_pose', self._on_goal, COMMANDS),
            self.create_subscription(MarkerArray, 'obstacles', self._on_obstacles, LATCHED,
                                     qos_overriding_options=overriding),
            self.create_subscription(PoseWithCovarianceStamped, 'initialpose',
                                     self._on_initial_pose, COMMANDS),
        ]
        self._publishers_ready = True
        self._robot = PointRobot(self._config.start)
        self._restart_path()
        self._set_state(IDLE, 'configured')
        return TransitionCallbackReturn.SUCCESS

    def on_activate(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Start the control timer; plan to the ``goal`` parameter if one is set."""
        self._active = True
        self._timer = self.create_timer(self._config.period, self._on_tick)
        if self._goal is None and self._config.goal:
            self._set_goal(np.array(self._config.goal), 'goal parameter')
        elif self._goal is not None and self._planner is not None:
            self._set_state(self._planner.status.value, 'activated')
        self.get_logger().info(f'active: {self._config.method} at {self._config.control_rate:g} '
                               f'Hz, {self._world.num_obstacles} obstacles')
        return TransitionCallbackReturn.SUCCESS

    def on_deactivate(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Stop the timer and the robot (zero cmd_vel)."""
        self._halt('deactivated')
        return TransitionCallbackReturn.SUCCESS

    def on_cleanup(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Destroy the publishers and subscriptions; forget the goal."""
        self._destroy_entities()
        self._goal, self._planner = None, None
        return TransitionCallbackReturn.SUCCESS

    def on_shutdown(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Stop the robot and end the process's spin."""
        self._halt('shutting down')
        if not self.finished.done():
            self.finished.set_result(True)
        return TransitionCallbackReturn.SUCCESS

    def _halt(self, reason: str) -> None:
        """Stop the control timer and the robot; the state is idle until activated again."""
        self._active = False
        if self._timer is not None:
            self.destroy_timer(self._timer)
            self._timer = None
        self.stop_robot(reason)
        self._set_state(IDLE, reason)

    def _destroy_entities(self) -> None:
        if not self._publishers_ready:
            return
        self._publishers_ready = False
        for subscription in self._subscriptions_:
            self.destroy_subscription(subscription)
        for publisher in (self._cmd_vel_pub, self._path_pub, self._markers_pub,
                          self._world_markers_pub, self._odom_pub,
                          self._state_pub):
            self.destroy_publisher(publisher)

    # ----------------------------------------------------------------- inputs
    def _on_goal(self, message: PoseStamped) -> None:
        """Accept a new goal (it replaces the current one and restarts the path)."""
        try:
            conversions.check_frame(message.header, self._config.frame_id, 'goal_pose')
            goal = conversions.point_from_pose(message.pose, 'goal_pose')
            self._world.check_free('goal_pose', goal)
        except (MessageError, InvalidWorldError) as error:
            self._reject(f'goal rejected: {error}')
            return
        self._set_goal(goal, 'goal_pose received')

    def _on_obstacles(self, message: MarkerArray) -> None:
        """Replace the obstacle set with a valid complete one; keep the old one otherwise."""
        try:
            centers, radii = conversions.obstacles_from_markers(
                message, self._config.frame_id, self._node_values['max_obstacles'])
            world = self._world.with_obstacles(centers, radii)
            if self._goal is not None:
                world.check_free('current goal', self._goal)
            world.check_free('robot position', self._robot.position)
        except (MessageError, InvalidWorldError) as error:
            self.get_logger().warning(f'obstacles rejected, previous obstacle set kept: {error}')
            return
        self._obstacles_from_topic = True
        self._set_world(world)
        self.get_logger().info(f'obstacles: {world.num_obstacles} received')
        if self._goal is not None:
            self._replan('obstacles changed')

    def _on_initial_pose(self, message: PoseWithCovarianceStamped) -> None:
        """Teleport the simulated robot (RViz's 2D Pose Estimate)."""
        try:
            conversions.check_frame(message.header, self._config.frame_id, 'initialpose')
            position = conversions.point_from_pose(message.pose.pose, 'initialpose')
            self._world.check_free('initialpose', position)
        except (MessageError, InvalidWorldError) as error:
            self.get_logger().warning(f'teleport rejected, robot kept at '
                                      f'({self._robot.position[0]:.3f}, '
                                      f'{self._robot.position[1]:.3f}): {error}')
            return
        self._robot.teleport(position)
        self._restart_path()
        self.get_logger().info(f'robot teleported to ({position[0]:.3f}, {position[1]:.3f})')
        if self._planner is not None:
            if self._planner.status in (Status.REACHED, Status.STUCK):
                self._replan('teleported')
            else:
                self._planner.restart()

    def _reject(self, text: str) -> None:
        """Warn about a rejected goal; without a valid goal the state becomes invalid."""
        if self._goal is None:
            self.get_logger().warning(text + '; no valid goal')
            self._set_state(INVALID, text)
            self.stop_robot(None)
        else:
            self.get_logger().warning(text + f'; current goal ({self._goal[0]:.3f}, '
                                             f'{self._goal[1]:.3f}) kept')

    def _set_world(self, world: World) -> None:
        self._world = world
        self._world_markers = None  # rebuilt and published on the next visualization

    def _set_goal(self, goal: np.ndarray, reason: str) -> None:
        self._goal = goal
        self._restart_path()
        self._goal_started = time.monotonic()
        self._replan(f'{reason}: goal ({goal[0]:.3f}, {goal[1]:.3f})')

    def _replan(self, reason: str) -> None:
        """Start a fresh plan to the current goal from the robot's position."""
        self._planner = HybridPlanner(self._config, self._world, self._goal)
        if self._active:  # an inactive node keeps the plan for its activation
            self._set_state(self._planner.status.value, reason)

    # ----------------------------------------------------------------- control
    def _on_tick(self) -> None:
        """One control period: one core step, integrate the robot, publish."""
        if self._pending is not None:
            self._apply_pending()
        planner = self._planner
        if planner is not None and planner.status not in (Status.REACHED, Status.STUCK):
            result = planner.step(self._robot.position)
            if result.status in (Status.REACHED, Status.STUCK):
                self._finish_goal(result)
            else:
                previous = self._robot.position
                self._robot.apply(result.velocity, self._config.period)
                self._append_path(previous, self._robot.position)
                self._publish_cmd_vel(result.velocity)
                if not self._set_state(result.status.value, result.event) and result.event:
                    self.get_logger().info(result.event)
        now = time.monotonic()
        self._publish_odometry()
        rate = self._node_values['visualization_rate']
        if now - self._last_visualization >= 1.0 / rate:
            self._last_visualization = now
            self._publish_visualization()

    def _finish_goal(self, result) -> None:
        planner = self._planner
        self._robot.velocity = np.zeros(2)
        self.stop_robot(None)
        self._set_state(result.status.value, result.event or '')
        elapsed = time.monotonic() - self._goal_started
        self.get_logger().info(
            f'goal ({self._goal[0]:.3f}, {self._goal[1]:.3f}) {result.status.value}: '
            f'{planner.steps} steps, path length {self._travelled:.3f} m, '
            f'{planner.switches} switches, k = {planner.k:g}, {elapsed:.3f} s '
            f'({planner.steps / max(elapsed, 1e-9):.1f} ticks/s)')
        self._publish_visualization()

    def _restart_path(self) -> None:
        """Start the path at the robot's position."""
        self._path = [conversions.pose_stamped(self._robot.position, self._header())]
        self._travelled = 0.0

    def _append_path(self, previous: np.ndarray, position: np.ndarray) -> None:
        """Append to the path; past path_max_poses drop every other older pose."""
        self._travelled += math.hypot(position[0] - previous[0], position[1] - previous[1])
        self._path.append(conversions.pose_stamped(position, self._header()))
        if len(self._path) > self._node_values['path_max_poses']:
            self._path = self._path[:-1:2] + [self._path[-1]]

    def stop_robot(self, reason: Optional[str]) -> None:
        """Publish a zero velocity (and wait briefly until it is delivered)."""
        if not self._publishers_ready:
            return
        self._robot.velocity = np.zeros(2)
        self._publish_cmd_vel(np.zeros(2))
        if reason:
            self.get_logger().info(f'robot stopped: {reason}')
        try:
            self._cmd_vel_pub.wait_for_all_acked(Duration(seconds=0.5))
        except Exception:  # noqa: B902 - best effort while shutting down
            pass

    # ----------------------------------------------------------------- outputs
    def _header(self) -> Header:
        return Header(stamp=self.get_clock().now().to_msg(), frame_id=self._config.frame_id)

    def _publish_cmd_vel(self, velocity: np.ndarray) -> None:
        # One message object per publisher, refilled each tick: publish() copies it.
        message = self._cmd_vel_msg
        twist = message.twist if self._cmd_vel_type is TwistStamped else message
        twist.linear.x, twist.linear.y = float(velocity[0]), float(velocity[1])
        if self._cmd_vel_type is TwistStamped:
            message.header.stamp = self.get_clock().now().to_msg()
        self._cmd_vel_pub.publish(message)

    def _publish_odometry(self) -> None:
        message = self._odom_msg
        message.header.stamp = self.get_clock().now().to_msg()
        position, velocity = self._robot.position, self._robot.velocity
        message.pose.pose.position.x, message.pose.pose.position.y = (float(position[0]),
                                                                      float(position[1]))
        message.twist.twist.linear.x, message.twist.twist.linear.y = (float(velocity[0]),
                                                                      float(velocity[1]))
        self._odom_pub.publish(message)

    def _set_state(self, state: str, reason: Optional[str]) -> bool:
        """Publish ~/state and log the reason when the state changes; return if it did."""
        if state == self._state or not self._publishers_ready:
            return False
        self.get_logger().info(f"state {self._state or 'none'} -> {state}"
                               + (f': {reason}' if reason else ''))
        self._state = state
        self._state_pub.publish(String(data=state))
        if state in (IDLE, INVALID):
            self.stop_robot(None)
        return True

    def _publish_visualization(self) -> None:
        header = self._header()
        self._path_pub.publish(Path(header=header, poses=self._path))
        if self._world_markers is None:
            # Built once per world, stamped zero (static in frame_id: latest transform), and
            # sent by a latched publisher of its own, so that a late subscriber gets the
            # last world and the last moving markers both.
            self._world_markers = conversions.world_markers(
                self._world, self._config.influence_distance,
                Header(frame_id=self._config.frame_id))
            message, self._world_keys = conversions.marker_array(
                self._world_markers, self._world_keys, header)
            self._world_markers_pub.publish(message)
        planner = self._planner
        forces = planner.forces(self._robot.position) if planner is not None else None
        mode = self._state if planner is None else (
            f'{self._state} ({planner.mode.value}, k = {planner.k:g})')
        markers = conversions.robot_markers(self._robot.position, self._goal, forces, mode,
                                            header)
        message, self._marker_keys = conversions.marker_array(markers, self._marker_keys,
                                                              header)
        self._markers_pub.publish(message)


def _raise_keyboard_interrupt(signum, frame):
    raise KeyboardInterrupt


#: The executor wakes at least this often (s), so that a signal is seen within it even when no
#: timer runs (with SignalHandlerOptions.NO, Python handles a signal only when rclpy returns).
WAKE_PERIOD = 0.1


def spin(node: 'PlannerNode') -> None:
    """
    Spin until the lifecycle shutdown transition completes ``node.finished``.

    A plain spin_once loop: rclpy 7.1.6's spin_until_future_complete adds a done-callback to
    the future on every iteration, an unbounded leak for a future that completes only at exit.
    """
    executor = rclpy.get_global_executor()
    executor.add_node(node)
    try:
        while rclpy.ok() and not node.finished.done():
            executor.spin_once(timeout_sec=WAKE_PERIOD)
    finally:
        executor.remove_node(node)


def main(args=None) -> int:
    """Run the node until Ctrl-C, SIGTERM or the lifecycle shutdown transition."""
    # rclpy's own SIGINT handler would shut the context down before a zero cmd_vel can be
    # sent; with Python's handlers the node stops the robot first, then shuts down.
    rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    signal.signal(signal.SIGTERM, _raise_keyboard_interrupt)
    node = None
    status = 0
    try:
        node = PlannerNode()
        if node.get_parameter('autostart').value:
            node.trigger_configure()
            node.trigger_activate()
        spin(node)
    except StartupError as error:
        rclpy.logging.get_logger(NODE_NAME).fatal(f'refusing to start: {error}')
        status = 1
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        if node is not None:
            node.stop_robot('shutting down')
            node.destroy_node()
        rclpy.try_shutdown()
    return status


if __name__ == '__main__':
    raise SystemExit(main())
