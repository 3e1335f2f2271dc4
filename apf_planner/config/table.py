# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
The one parameter table: every parameter's name, type, default, range and description.

``SPECS`` feeds the node's descriptors (ros/node_parameters.py), the checks (checks.py),
PlannerConfig (planner_config.py), plan_path and the README's table: a parameter is one
``ParameterSpec`` entry here, and nothing else restates its default or range.  Defaults are
the paper's values.  The table also names what rclpy itself accepts in a params file besides
SPECS (its own parameters, QoS overrides), so that the node and plan_path refuse the same keys.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Optional

from .enums import Kinematics, Method, NavigationFunction, ObstacleSource, RobotSource

#: Node name under which the params files store the parameters.
NODE_NAME = 'apf_planner'

#: The method parameter's choices, in the order the README lists them.
METHODS = tuple(m.value for m in Method)

#: The parameter types, as rclpy names them (ParameterType) in the README's table.
DOUBLE, INTEGER, STRING, BOOL = 'double', 'integer', 'string', 'bool'
DOUBLE_ARRAY, STRING_ARRAY = 'double[]', 'string[]'


class ParameterError(ValueError):
    """A parameter value that is refused; the message starts with the parameter's name."""


@dataclass(frozen=True)
class ParameterSpec:
    """One declared parameter: name, type, default, description and allowed range."""

    name: str
    kind: str
    default: Any
    description: str
    low: Optional[float] = None
    high: Optional[float] = None
    low_exclusive: bool = False
    read_only: bool = False
    choices: tuple = ()
    node_only: bool = False
    #: A double[] whose empty value means "none": an empty array of any element type (as
    #: ``ros2 param set NAME "[]"`` sends) is accepted and becomes [].
    clearable: bool = False

    @property
    def range_text(self) -> str:
        """Human-readable range, e.g. '(0, 100]'."""
        if self.choices:
            return ' | '.join(self.choices)
        if self.low is None:
            return ''
        return f"{'(' if self.low_exclusive else '['}{self.low:g}, {self.high:g}]"

    @property
    def attribute(self) -> str:
        """Return the PlannerConfig attribute of the parameter: its name, '.' -> '_'."""
        return self.name.replace('.', '_')


SPECS: tuple = (
    ParameterSpec('method', STRING, 'hybrid',
                  'Planner: traditional (Khatib APF), improved (conic attraction + Ge-Cui '
                  'repulsion) or hybrid (improved APF, navigation function in local minima)',
                  choices=METHODS),
    ParameterSpec('robot.kinematics', STRING, Kinematics.HOLONOMIC.value,
                  'holonomic (cmd_vel linear.x/y, the paper\'s point robot) or differential '
                  '(linear.x + angular.z: the descent direction becomes a heading to track)',
                  choices=tuple(k.value for k in Kinematics), read_only=True),
    ParameterSpec('robot.source', STRING, RobotSource.SIMULATED.value,
                  'simulated (the node integrates its own robot and publishes odom) or '
                  'odometry (the pose comes from the odom topic of a real robot)',
                  choices=tuple(s.value for s in RobotSource), read_only=True, node_only=True),
    ParameterSpec('attractive_gain', DOUBLE, 0.5, 'Attractive gain epsilon (eqs 1, 5)',
                  0.0, 1e6, True),
    ParameterSpec('goal_switch_distance', DOUBLE, 15.0,
                  'd*_goal (m): conic attraction beyond it, quadratic inside (eq 5)',
                  0.0, 1e6, True),
    ParameterSpec('repulsive_gain', DOUBLE, 1.0, 'Repulsive gain eta (eqs 3, 7)', 0.0, 1e6),
    ParameterSpec('influence_distance', DOUBLE, 2.0,
                  'Influence distance d0 (m) from an obstacle surface (eqs 3, 7)',
                  0.0, 1e3, True),
    ParameterSpec('repulsive_exponent', DOUBLE, 2.0,
                  'Exponent n of d^n(q, goal) in the Ge-Cui repulsion (eq 7)', 0.0, 10.0, True),
    ParameterSpec('navigation_k', DOUBLE, 3.0,
                  'k of the navigation function (eq 11), the paper\'s 3; with '
                  'navigation.k_per_obstacle > 0 the lower bound of the automatic k', 1.0, 1e4),
    ParameterSpec('navigation.k_per_obstacle', DOUBLE, 4.0,
                  'Automatic starting k = max(navigation_k, k_per_obstacle * M); 0 = the fixed '
                  'navigation_k (the paper)', 0.0, 1e3),
    ParameterSpec('navigation.k_max', DOUBLE, 100000.0,
                  'Largest k the hybrid may raise to before it reports stuck', 1.0, 1e6),
    ParameterSpec('navigation.release_distance', DOUBLE, 1.0,
                  'Back to the APF once this much closer (m) to the goal than the trap point '
                  'and the APF descends along the escape direction', 0.0, 1e3),
    ParameterSpec('navigation.release_alignment', DOUBLE, 0.99,
                  'Back to the APF only when cos(APF direction, escape direction) exceeds this',
                  -1.0, 1.0),
    ParameterSpec('navigation.max_switches', INTEGER, 5,
                  'APF -> navigation-function switches per goal; the last one latches', 1, 1000),
    ParameterSpec('navigation.function', STRING, NavigationFunction.AUTO.value,
                  'World model of the hybrid: sphere_world (disks in a disk, the paper\'s '
                  'navigation function), grid (an occupancy grid: the cost-to-go of the goal, '
                  'one minimum in any geometry; a sphere world is rasterised at '
                  'grid.resolution) or auto (grid when a map is given, walls are present or '
                  'the lidar alone sees the obstacles (its belief), else the sphere world)',
                  choices=tuple(f.value for f in NavigationFunction)),
    ParameterSpec('grid.resolution', DOUBLE, 0.05,
                  'Cell size (m) of a grid the planner builds (a lidar belief, a rasterised '
                  'sphere world); a map keeps its own', 0.0, 10.0, True),
    ParameterSpec('grid.occupied_thresh', DOUBLE, 0.65,
                  'A grid cell at least this likely occupied is an obstacle (map_server\'s '
                  'occupied_thresh)', 0.0, 1.0, True),
    ParameterSpec('grid.unknown_is_free', BOOL, True,
                  'Unknown grid cells are free (plan optimistically through what is not seen; '
                  'the lidar corrects the belief); false: they are obstacles'),
    ParameterSpec('grid.wall_cost_distance', DOUBLE, 0.3,
                  'The grid navigation function\'s paths pay extra within this distance (m) '
                  'of contact, so they keep off walls where there is room', 0.0, 100.0),
    ParameterSpec('grid.wall_cost_gain', DOUBLE, 2.0,
                  'The extra cost per metre at contact (0 = shortest paths, grazing walls)',
                  0.0, 1e3),
    ParameterSpec('local_minimum.window_steps', INTEGER, 10,
                  'Trap window (steps): trapped when the robot moved less than '
                  'min_displacement over it', 2, 100000),
    ParameterSpec('local_minimum.min_displacement', DOUBLE, 0.125,
                  'Smallest displacement (m) over the trap window that counts as progress',
                  0.0, 1e3, True),
    ParameterSpec('local_minimum.patience_steps', INTEGER, 400,
                  'Trapped too when the distance to the goal has not improved for this many '
                  'steps', 2, 10000000),
    ParameterSpec('local_minimum.detour_ratio', DOUBLE, 0.8,
                  'Hybrid only: also leave the APF when it got less than this fraction of the '
                  'window travel closer to the goal (0 = true traps only)', 0.0, 1.0),
    ParameterSpec('local_minimum.force_tolerance', DOUBLE, 1e-9,
                  'Trapped at once when |grad U| falls below this away from the goal',
                  0.0, 1e6),
    ParameterSpec('control_rate', DOUBLE, 20.0, 'Control rate (Hz) of the drive',
                  0.0, 10000.0, True, read_only=True),
    ParameterSpec('max_speed', DOUBLE, 1.0, 'Robot speed (m/s) along the plan',
                  0.0, 100.0, True),
    ParameterSpec('step_length', DOUBLE, 0.05,
                  'The planner\'s moving step (m): the plan is made of such steps and the '
                  'trap and stall windows count them, so its decisions do not depend on '
                  'max_speed or control_rate (the robot follows the plan at max_speed)',
                  0.0, 1.0, True),
    ParameterSpec('max_angular_speed', DOUBLE, 2.0,
                  'Differential drive: largest |angular.z| (rad/s)', 0.0, 100.0, True),
    ParameterSpec('max_linear_acceleration', DOUBLE, 2.5,
                  'Differential drive: largest change of linear.x per second (m/s^2); stops '
                  'are immediate', 0.0, 1e4, True),
    ParameterSpec('max_angular_acceleration', DOUBLE, 3.2,
                  'Differential drive: largest change of angular.z per second (rad/s^2); '
                  'stops are immediate', 0.0, 1e4, True),
    ParameterSpec('rotate_in_place_angle', DOUBLE, 0.785,
                  'Differential drive: turn in place while the heading error exceeds this '
                  '(rad), else drive and turn together', 0.0, 3.1416),
    ParameterSpec('goal_tolerance', DOUBLE, 0.05, 'Goal reached within this distance (m)',
                  0.0, 100.0, True),
    ParameterSpec('max_steps', INTEGER, 20000,
                  'Step budget per goal; past it the planner reports stuck', 1, 100000000),
    ParameterSpec('robot_radius', DOUBLE, 0.0,
                  'Robot radius (m): obstacles grow and the workspace shrinks by it',
                  0.0, 100.0),
    ParameterSpec('safety.command_hold_periods', DOUBLE, 2.0,
                  'The safety check covers a command for this many control periods (a real '
                  'base holds a command until the next arrives, which may be late or lost) '
                  'plus the odometry\'s age', 1.0, 100.0),
    ParameterSpec('safety.margin', DOUBLE, 0.02,
                  'Clearance (m) the safety check keeps along a command\'s swept motions at '
                  'max_speed, in proportion to the speed below it (points at most this far '
                  'apart): for what the checked motions leave out (odometry noise); 0 with 1 '
                  'hold period: the paper\'s one-period end-point check', 0.0, 1.0),
    ParameterSpec('frame_id', STRING, 'map',
                  'Frame of the goal, obstacles, path and markers (no tf2: others are '
                  'rejected)', read_only=True),
    ParameterSpec('workspace.center', DOUBLE_ARRAY, [0.0, 0.0],
                  'Centre [x, y] (m) of the disk workspace'),
    ParameterSpec('workspace.radius', DOUBLE, 10.0, 'Radius (m) of the disk workspace',
                  0.0, 1e6, True),
    ParameterSpec('start', DOUBLE_ARRAY, [2.0, 8.0],
                  'Start [x, y] (m) of the simulated robot', read_only=True),
    ParameterSpec('start_yaw', DOUBLE, 0.0,
                  'Start heading (rad, REP-103: 0 = +x) of the simulated robot', -3.1416, 3.1416,
                  read_only=True),
    ParameterSpec('goal', DOUBLE_ARRAY, [],
                  'Goal [x, y] (m) planned at activation; [] = wait for goal_pose',
                  clearable=True),
    # The default world (config/paper_local_minimum.yaml): three disks that form a cup across
    # the straight line from the start (2, 8) to the paper's goal (6.5, 2), and one disk
    # within d0 of that goal.
    ParameterSpec('obstacles.x', DOUBLE_ARRAY, [4.28, 5.30, 2.66, 7.38],
                  'Default world: obstacle centre x (m), until an obstacles message arrives'),
    ParameterSpec('obstacles.y', DOUBLE_ARRAY, [4.96, 6.35, 4.37, 3.76],
                  'Default world: obstacle centre y (m)'),
    ParameterSpec('obstacles.radius', DOUBLE_ARRAY, [0.8, 0.8, 0.8, 0.8],
                  'Default world: obstacle radius (m)'),
    # The ROS shell's own parameters.
    ParameterSpec('autostart', BOOL, True,
                  'Configure and activate at start-up (off: wait for a lifecycle manager)',
                  read_only=True, node_only=True),
    ParameterSpec('enable_stamped_cmd_vel', BOOL, False,
                  'Publish cmd_vel as TwistStamped instead of Twist', read_only=True,
                  node_only=True),
    ParameterSpec('base_frame_id', STRING, 'base_link',
                  'Frame of the robot body: child frame of the simulated odom', read_only=True,
                  node_only=True),
    ParameterSpec('odom_timeout', DOUBLE, 0.5,
                  'robot.source odometry: no odometry for this long (s) while a goal is active '
                  'stops the robot until odometry resumes', 0.0, 1e3, True, node_only=True),
    ParameterSpec('obstacle_timeout', DOUBLE, 0.0,
                  'Obstacle data older than this (s, by receipt) stops the robot until fresh '
                  'data arrives; 0 = off', 0.0, 1e6, node_only=True),
    ParameterSpec('obstacle_sources', STRING_ARRAY, [ObstacleSource.MARKERS.value],
                  'Obstacle inputs: markers (MarkerArray on obstacles), scan (LaserScan on '
                  'scan) and/or map (OccupancyGrid on map: the workspace is the map); with '
                  'several, the world is their union',
                  choices=tuple(s.value for s in ObstacleSource), read_only=True,
                  node_only=True),
    ParameterSpec('map.max_cells', INTEGER, 4000000,
                  'obstacle_sources map: a map of more cells is refused from its message '
                  'length, undecoded (the field costs about 1 s per 10^6 cells here)', 4,
                  1e8, read_only=True, node_only=True),
    ParameterSpec('grid.window_size', DOUBLE, 12.0,
                  'obstacle_sources scan without a map, on the grid (navigation.function grid): '
                  'side (m) of the square window of the lidar belief, centred on the robot and '
                  'moved with it; at most 10^6 cells at grid.resolution; a goal beyond it is '
                  'planned to by the straight line beyond the window\'s side (unknown is free)',
                  0.0, 1e4, True, read_only=True, node_only=True),
    ParameterSpec('tracking.enabled', BOOL, True,
                  'Track the markers by (ns, id) across messages (their header stamps; unset: '
                  'the receipt time): an obstacle the tracker reports moving is avoided with '
                  'its velocity (predictive safety check, dynamic repulsion) and may cover the '
                  'goal for a while (goal_covered, waited for); every other one is static at '
                  'its newest position (off: all are)', read_only=True, node_only=True),
    ParameterSpec('tracking.scan', BOOL, True,
                  'Track the scan\'s round objects (a fitted circle of at most 0.6 m: people, '
                  'round robots, posts; never walls or boxes) from scan to scan: one seen '
                  'moving is avoided where the scan saw it and with its predicted motion (off: '
                  'the scan is static)', read_only=True, node_only=True),
    ParameterSpec('tracking.position_noise', DOUBLE, 0.01,
                  'Standard deviation (m) of a marker\'s centre, for the tracker: the slowest '
                  'motion reported moving at 20 Hz is about 0.6 m/s at 0.01 (0.8 at 0.03, '
                  '0.47 at 0.005); below the real noise, noisy static markers may be taken '
                  'for moving', 0.0, 1.0, True, read_only=True, node_only=True),
    ParameterSpec('scan.frame_id', STRING, 'base_scan',
                  'Frame of the LaserScan (no tf2: others are refused)', read_only=True,
                  node_only=True),
    ParameterSpec('scan.offset', DOUBLE_ARRAY, [0.0, 0.0, 0.0],
                  'Mounting [x, y, yaw] (m, m, rad) of the scan frame in the robot base frame',
                  node_only=True),
    ParameterSpec('scan.cluster_tolerance', DOUBLE, 0.3,
                  'Scan points closer than this (m), or than the robot diameter, are one object',
                  0.0, 100.0, True, node_only=True),
    ParameterSpec('scan.time_source', STRING, 'stamp',
                  'Time of a scan and of an odometry pose, to place the scan where it was '
                  'taken: stamp (header.stamp: the sensor clock must be the ROS clock; a stamp '
                  'outside the pose history or in the future is refused) or receive (when the '
                  'node receives it, for a sensor clock that is not the ROS clock: the latency '
                  'is ignored, so a scan is placed up to max_speed x latency (m) off)',
                  choices=('stamp', 'receive'), read_only=True, node_only=True),
    ParameterSpec('max_obstacles', INTEGER, 1000,
                  'Obstacle messages with more markers are rejected', 0, 1000000,
                  node_only=True),
    ParameterSpec('path_max_poses', INTEGER, 1000,
                  'Longest published path; older poses are thinned (every other one dropped)',
                  2, 10000000, node_only=True),
    ParameterSpec('visualization_rate', DOUBLE, 10.0,
                  'Rate (Hz) of the path and markers publications (cmd_vel and odom: every '
                  'tick)', 0.0, 10000.0, True, node_only=True),
)

SPEC_BY_NAME = {spec.name: spec for spec in SPECS}

#: The parameters that rclpy declares on every node itself (not declared from SPECS): a params
#: file may set them, and they are checked with the type rclpy gives them.
ROS_OWN_SPECS: tuple = (
    ParameterSpec('use_sim_time', BOOL, False, 'rclpy: take the time from the /clock topic'),
    ParameterSpec('start_type_description_service', BOOL, True,
                  'rclpy: offer the ~/get_type_description service', read_only=True),
)
ROS_OWN_SPEC_BY_NAME = {spec.name: spec for spec in ROS_OWN_SPECS}
#: Names of the parameters that rclpy itself declares, accepted besides SPECS.
ROS_OWN_PARAMETERS = tuple(ROS_OWN_SPEC_BY_NAME)

#: rclpy's QoS overrides: ``qos_overrides.<topic>.<publisher|subscription>[_<id>].<policy>``.
QOS_OVERRIDES_PREFIX = 'qos_overrides.'
#: Every QoS policy rclpy may declare (rclpy.qos.QoSPolicyKind): its values (lower case; rclpy
#: reads them case-insensitively), or its type (durations are integer nanoseconds).
QOS_POLICIES: dict = {
    'history': ('system_default', 'keep_last', 'keep_all'),
    'depth': INTEGER,
    'reliability': ('system_default', 'reliable', 'best_effort', 'best_available'),
    'durability': ('system_default', 'transient_local', 'volatile', 'best_available'),
    'liveliness': ('system_default', 'automatic', 'manual_by_topic', 'best_available'),
    'deadline': INTEGER,
    'lifespan': INTEGER,
    'liveliness_lease_duration': INTEGER,
    'avoid_ros_namespace_conventions': BOOL,
}


def default_values(include_node: bool = False) -> dict:
    """Return {name: default} for every parameter (the node's own ones on request)."""
    return {spec.name: (list(spec.default) if isinstance(spec.default, list) else spec.default)
            for spec in SPECS if include_node or not spec.node_only}
