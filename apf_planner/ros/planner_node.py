# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
The ROS 2 node ``apf_planner`` (executable ``planner_node``): a thin shell over the core.

It converts messages into calls of the Navigator (navigator.py: the newest goal, pose and
obstacles, one rollout, the stop rules), owns the parameters, the timer and the publishers,
and each tick publishes what the Navigator commands.  A managed (lifecycle) node; with
``autostart`` (default) it configures and activates itself (main.py runs it).  See README.md
for the topics, QoS and parameters.

The intake of obstacles, scans and odometry (the newest-message rule) is inputs.py's, with
its background worker (background.py: scans and planning worlds built beside the loop, a
map's decoding and grid builds in a worker process).
"""

from __future__ import annotations

import time
from typing import Optional

from geometry_msgs.msg import PoseStamped, PoseWithCovarianceStamped, Twist, TwistStamped
from nav_msgs.msg import OccupancyGrid, Odometry
from rcl_interfaces.msg import SetParametersResult
import rclpy
from rclpy.duration import Duration
from rclpy.exceptions import ParameterException
from rclpy.lifecycle import LifecycleNode, LifecycleState, TransitionCallbackReturn
from rclpy.lifecycle.publisher import LifecyclePublisher
from rclpy.qos import (DurabilityPolicy, HistoryPolicy, qos_profile_sensor_data, QoSProfile,
                       ReliabilityPolicy)
from rclpy.parameter import Parameter
from rclpy.qos_overriding_options import QoSOverridingOptions
from rclpy.task import Future
from sensor_msgs.msg import LaserScan
from std_msgs.msg import Header, String
from visualization_msgs.msg import MarkerArray

from . import conversions
from . import visualization as markers
from .conversions import MessageError
from .inputs import Inputs, THROTTLE
from .node_parameters import (check_node_parameters, declare_parameters, parameter_values,
                              plain, StartupError)
from ..config.enums import ObstacleSource, RobotSource, State
from ..config.table import NODE_NAME, ParameterError, SPEC_BY_NAME
from ..navigation.navigator import Navigator
from ..config.numbers import point as point_text
from ..robot.plant import Pose2D, STOP
from ..world.world import InvalidWorldError

#: Latched: the last message reaches subscribers that join later (obstacles, state, path).
LATCHED = QoSProfile(depth=1, history=HistoryPolicy.KEEP_LAST,
                     reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)
#: Commands, goals and odometry: reliable, volatile, a short queue (RViz and Nav2 defaults).
COMMANDS = QoSProfile(depth=10, history=HistoryPolicy.KEEP_LAST,
                      reliability=ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.VOLATILE)


class PlannerNode(LifecycleNode):
    """Plan towards goal_pose on the newest obstacles and drive the robot (simulated or real)."""

    def __init__(self, **kwargs) -> None:
        """Declare and check every parameter; raise StartupError naming a refused key."""
        try:
            super().__init__(NODE_NAME, **kwargs)
        except ParameterException as error:  # rclpy's own parameters (use_sim_time: 1)
            raise StartupError(f'{error.args[-1]}: {error.args[0]}') from error
        self._guard_change_state()
        declare_parameters(self)
        try:
            self._config, self._values, self._param_world = check_node_parameters(
                parameter_values(self))
        except (ParameterError, InvalidWorldError) as error:
            raise StartupError(str(error)) from error
        self.add_on_set_parameters_callback(self._validate_change)
        self.add_post_set_parameters_callback(self._apply_change)
        self.finished = Future()
        self._navigator: Optional[Navigator] = None
        self._timer = None
        self._entities: list = []
        self._published_state: Optional[tuple] = None
        #: The newest obstacle message and scan not yet handed to the Navigator, odometry.
        self._inputs = Inputs(self)
        self._on_obstacles = self._inputs.on_obstacles
        self._on_scan = self._inputs.on_scan
        self._on_odometry = self._inputs.on_odometry
        self._next_visualization = 0
        self._goal_started = time.monotonic()

    def _guard_change_state(self) -> None:
        """Answer an invalid transition requested by id with success=false (rclpy 7.1.6 raises)."""
        service = self._service_change_state
        handler = service.callback

        def change_state(request, response):
            try:
                return handler(request, response)
            except rclpy._rclpy_pybind11.RCLError as error:
                self.get_logger().warning(f'lifecycle transition {request.transition.id} '
                                          f'refused: {str(error).splitlines()[0]}')
                response.success = False
                return response

        service.callback = change_state

    # ----------------------------------------------------------------- parameters
    def _validate_change(self, parameters: list) -> SetParametersResult:
        """Check a runtime change as a whole, against where the robot and the goal are."""
        values = parameter_values(self)
        changed = {p.name for p in parameters if p.name in SPEC_BY_NAME}
        deleted = [p.name for p in parameters if p.type_ is Parameter.Type.NOT_SET]
        if deleted:
            reason = (f'{deleted[0]}: a parameter of apf_planner cannot be deleted (clear the '
                      'goal with [])')
            self.get_logger().warning(f'parameter change refused: {reason}',
                                      throttle_duration_sec=THROTTLE)
            return SetParametersResult(successful=False, reason=reason)
        values.update({p.name: plain(p.value) for p in parameters if p.name in SPEC_BY_NAME})
        try:
            config, node_values, param_world = check_node_parameters(values, start=False)
            if self._navigator is not None:
                self._navigator.check_change(config, node_values, param_world, changed)
        except (ParameterError, InvalidWorldError) as error:
            self.get_logger().warning(f'parameter change refused: {error}',
                                      throttle_duration_sec=THROTTLE)
            return SetParametersResult(successful=False, reason=str(error))
        return SetParametersResult(successful=True)

    def _apply_change(self, parameters: list) -> None:
        """Apply an accepted change at once, in order (nothing is queued, nothing lost)."""
        changed = {p.name for p in parameters if p.name in SPEC_BY_NAME}
        if not changed:
            return
        self._config, self._values, self._param_world = check_node_parameters(
            parameter_values(self), start=False)
        names = ', '.join(sorted(changed))
        logger = self.get_logger()
        logger.debug('parameters changed: ' + ', '.join(
            f'{p.name} = {plain(p.value)!r}' for p in parameters if p.name in changed))
        logger.info(f'parameters changed: {names} (further changes within {THROTTLE:g} s are '
                    'logged at DEBUG)', throttle_duration_sec=THROTTLE)
        if self._navigator is not None:
            try:
                self._navigator.reconfigure(self._config, self._values, self._param_world,
                                            changed)
            except InvalidWorldError as error:
                self.get_logger().warning(f'goal parameter refused: {error}')

    # ----------------------------------------------------------------- lifecycle
    def on_configure(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Create the publishers and subscriptions and a fresh Navigator (robot at start)."""
        values = self._values
        stamped = values['enable_stamped_cmd_vel']
        self._cmd_vel_type = TwistStamped if stamped else Twist
        self._cmd_vel_msg = self._cmd_vel_type()
        if stamped:
            self._cmd_vel_msg.header.frame_id = values['base_frame_id']
        self._cmd_vel_pub = self.create_lifecycle_publisher(self._cmd_vel_type, 'cmd_vel',
                                                            COMMANDS)
        self._visualization = markers.Visualization(self.create_lifecycle_publisher, LATCHED)
        self._state_pub = self.create_publisher(String, '~/state', LATCHED)
        self._reason_pub = self.create_publisher(String, '~/state_reason', LATCHED)
        self._entities = [self._cmd_vel_pub, *self._visualization.publishers,
                          self._state_pub, self._reason_pub]
        self._navigator = Navigator(self._config, values, self._param_world)
        simulated = self._navigator.source is RobotSource.SIMULATED
        self._odom_pub = None
        if simulated:
            self._odom_pub = self.create_lifecycle_publisher(Odometry, 'odom', COMMANDS)
            self._odom_msg = Odometry(child_frame_id=values['base_frame_id'])
            self._odom_msg.header.frame_id = self._config.frame_id
            self._entities.append(self._odom_pub)
        subscribe = self.create_subscription
        self._entities += [
            subscribe(PoseStamped, 'goal_pose', self._on_goal, COMMANDS),
            subscribe(PoseWithCovarianceStamped, 'initialpose', self._on_initial_pose,
                      COMMANDS)]
        sources = set(values['obstacle_sources'])
        if ObstacleSource.MARKERS in sources:
            self._entities.append(subscribe(
                MarkerArray, 'obstacles', self._on_obstacles, LATCHED, raw=True,
                qos_overriding_options=QoSOverridingOptions.with_default_policies()))
        if ObstacleSource.MAP in sources:
            # map_server's QoS: reliable, transient local (the map is published once)
            self._entities.append(subscribe(OccupancyGrid, 'map', self._inputs.on_map, LATCHED,
                                            raw=True))
        if ObstacleSource.SCAN in sources:
            self._entities.append(subscribe(LaserScan, 'scan', self._on_scan,
                                            qos_profile_sensor_data, raw=True))
        if not simulated:
            self._entities.append(subscribe(Odometry, 'odom', self._on_odometry, COMMANDS))
            self.get_logger().info('robot.source odometry: the pose comes from odom; the '
                                   'start parameter is ignored')
        self._inputs.clear()
        self._inputs.start_background()
        self._published_state = None
        self._publish_state(State.IDLE, 'configured')
        return TransitionCallbackReturn.SUCCESS

    def on_activate(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Start the control timer; plan to the ``goal`` parameter if one is set."""
        super().on_activate(state)
        self._inputs.take_pending()  # what came while inactive
        self._timer = self.create_timer(self._config.period, self._on_tick)
        navigator = self._navigator
        if navigator.goal is None and self._config.goal:
            self._set_goal(self._config.goal, 'goal')
        self.get_logger().info(f'active: {self._config.method} '
                               f'({self._config.robot_kinematics}, {navigator.source.value}) '
                               f'at {self._config.control_rate:g} Hz, '
                               f'{navigator.world.num_obstacles} obstacles')
        return TransitionCallbackReturn.SUCCESS

    def on_deactivate(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Stop the timer and the robot (one zero cmd_vel); the state is idle."""
        self._halt('deactivated')
        super().on_deactivate(state)
        return TransitionCallbackReturn.SUCCESS

    def on_cleanup(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Destroy the publishers and subscriptions; forget everything configure builds."""
        self._destroy_entities()
        self._inputs.stop_background()
        self._navigator = None
        return TransitionCallbackReturn.SUCCESS

    def on_shutdown(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Stop the robot and end the process's spin."""
        self._halt('shutting down')
        self._destroy_entities()
        self._inputs.stop_background()
        if not self.finished.done():
            self.finished.set_result(True)
        return TransitionCallbackReturn.SUCCESS

    def _halt(self, reason: str) -> None:
        """Stop the control timer and publish one zero cmd_vel; never blocks."""
        if self._timer is not None:
            self.destroy_timer(self._timer)
            self._timer = None
        self.stop_robot()
        if self._navigator is not None:
            self._navigator.hold()  # the next command starts from rest
            self._publish_state(State.IDLE, reason)

    def _destroy_entities(self) -> None:
        for entity in self._entities:
            if isinstance(entity, LifecyclePublisher):
                self.destroy_lifecycle_publisher(entity)  # also leaves the managed entities
            elif isinstance(entity, rclpy.publisher.Publisher):
                self.destroy_publisher(entity)
            else:
                self.destroy_subscription(entity)
        self._entities = []
        self._odom_pub = None

    # ----------------------------------------------------------------- inputs
    def _on_goal(self, message: PoseStamped) -> None:
        """Accept a new goal (it replaces the current one and restarts the path)."""
        try:
            conversions.check_frame(message.header, self._config.frame_id, 'goal_pose')
            goal = conversions.point_from_pose(message.pose, 'goal_pose')
        except MessageError as error:
            return self._refuse_goal(str(error))
        self._set_goal(goal, 'goal_pose')

    def _set_goal(self, goal, origin: str) -> None:
        try:
            self._navigator.set_goal(goal, origin)
        except InvalidWorldError as error:
            return self._refuse_goal(str(error))
        self._goal_started = time.monotonic()
        self.get_logger().debug(f'{origin}: goal {point_text(goal)}')

    def _refuse_goal(self, text: str) -> None:
        goal = self._navigator.goal
        kept = '; no valid goal' if goal is None else \
            f'; current goal {point_text(goal)} kept'
        self.get_logger().warning(f'goal rejected: {text}{kept}', throttle_duration_sec=THROTTLE)
        self._navigator.refuse_goal(f'goal rejected: {text}')

    def _on_initial_pose(self, message: PoseWithCovarianceStamped) -> None:
        """Teleport the simulated robot (RViz's 2D Pose Estimate)."""
        try:
            conversions.check_frame(message.header, self._config.frame_id, 'initialpose')
            x, y = conversions.point_from_pose(message.pose.pose, 'initialpose')
            yaw = conversions.yaw_from_quaternion(message.pose.pose.orientation, 'initialpose')
            self._navigator.teleport(Pose2D(float(x), float(y), yaw))
        except (MessageError, InvalidWorldError) as error:
            pose = self._navigator.pose
            kept = f', robot kept at {point_text(pose.position)}' if pose is not None else ''
            return self.get_logger().warning(f'teleport rejected{kept}: {error}',
                                             throttle_duration_sec=THROTTLE)
        self.get_logger().info(f'robot teleported to {point_text((x, y))}')

    # ----------------------------------------------------------------- control
    def _now(self) -> float:
        return self.get_clock().now().nanoseconds * 1e-9

    def _on_tick(self) -> None:
        """One control period: one Navigator tick, then publish."""
        self._inputs.take_pending()
        output = self._navigator.tick(self._now())
        self._publish_cmd_vel(output.twist)
        if self._odom_pub is not None:
            self._publish_odometry()
        if not self._publish_state(output.state, output.reason) and output.event:
            self.get_logger().info(output.event)
        if output.ended:
            self._log_summary(output)
        now = self.get_clock().now().nanoseconds
        if now >= self._next_visualization or output.ended:
            self._next_visualization = now + int(1e9 / self._values['visualization_rate'])
            self._visualization.publish(self._navigator, self._config, self._header(),
                                        self._values['max_obstacles'])

    def _log_summary(self, output) -> None:
        rollout = self._navigator.rollout
        goal, planner = rollout.goal, rollout.planner
        elapsed = time.monotonic() - self._goal_started
        self.get_logger().info(
            f'goal {point_text(goal)} {output.state.value}: {rollout.steps} steps, '
            f'path length {rollout.length:.3f} m, {planner.switches} switches, '
            f'k = {planner.k:g}, {elapsed:.3f} s ({rollout.ticks / max(elapsed, 1e-9):.1f} '
            'ticks/s)')

    def destroy_node(self) -> None:
        """Stop the background worker (its process ended, never waited for), then the node."""
        if getattr(self, '_inputs', None) is not None:  # None: the constructor failed
            self._inputs.stop_background()
        super().destroy_node()

    def stop_robot(self, deliver_within: float = 0.0) -> None:
        """
        Publish one zero cmd_vel; the control loop never waits for its delivery.

        At exit only (``deliver_within`` > 0, the loop is over) the node gives the reliable
        subscribers that long to acknowledge it before the publisher goes; a subscriber that
        never acknowledges delays the exit by that much, never more.
        """
        if self._entities and self._cmd_vel_pub.is_activated:
            self._publish_cmd_vel(STOP)
            if deliver_within > 0.0:
                try:
                    self._cmd_vel_pub.wait_for_all_acked(Duration(seconds=deliver_within))
                except Exception:  # noqa: B902 - best effort while the process ends
                    pass

    # ----------------------------------------------------------------- outputs
    def _header(self) -> Header:
        return Header(stamp=self.get_clock().now().to_msg(), frame_id=self._config.frame_id)

    def _publish_cmd_vel(self, twist) -> None:
        # One message object, refilled each tick: publish() copies it.
        conversions.fill_cmd_vel(self._cmd_vel_msg, twist, self.get_clock().now().to_msg())
        self._cmd_vel_pub.publish(self._cmd_vel_msg)

    def _publish_odometry(self) -> None:
        plant = self._navigator.plant
        conversions.fill_odometry(self._odom_msg, plant.pose, plant.twist,
                                  self.get_clock().now().to_msg())
        self._odom_pub.publish(self._odom_msg)

    def _publish_state(self, state: State, reason: str) -> bool:
        """Publish ~/state and ~/state_reason when either changes; return whether it did."""
        if (state, reason) == self._published_state:
            return False
        previous = self._published_state[0].value if self._published_state else 'none'
        if self._published_state is None or state != self._published_state[0]:
            self.get_logger().info(f'state {previous} -> {state.value}: {reason}')
            self._state_pub.publish(String(data=state.value))
        else:
            self.get_logger().debug(f'state {state.value}: {reason}')
        self._published_state = (state, reason)
        self._reason_pub.publish(String(data=f'{state.value}: {reason}'))
        return True


if __name__ == '__main__':  # python -m apf_planner.ros.planner_node
    from .main import main
    raise SystemExit(main())
