# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
The planner's parameters: one table for the node, the CLI and the YAML files.

Each ``ParameterSpec`` gives a ROS parameter's name, type, default (the paper's values),
description and range.  The node declares its parameters from this table; the offline CLI
reads the same ROS 2 params files (``apf_planner: ros__parameters: ...``) with rcl's rules
for YAML scalars (params_file.py), and ``check_parameters`` applies the same type and range
rules as rclpy and the node do, so the node and the CLI accept and refuse the same files,
naming the key.
"""

from __future__ import annotations

from array import array
from dataclasses import dataclass
import math
import re
from typing import Any, Mapping, Optional

from .enums import Kinematics, Method, ObstacleSource, RobotSource
from ..world.world import World

#: Node name under which the params files store the parameters.
NODE_NAME = 'apf_planner'

METHODS = tuple(m.value for m in Method)

DOUBLE, INTEGER, STRING, BOOL = 'double', 'integer', 'string', 'bool'
DOUBLE_ARRAY, STRING_ARRAY = 'double[]', 'string[]'


class ParameterError(ValueError):
    """A parameter value that is refused; the message starts with the parameter's name."""


@dataclass(frozen=True)
class FieldGains:
    """Gains of the artificial potential fields (defaults: parameters.SPECS, the paper's)."""

    attractive_gain: float       # epsilon
    goal_switch_distance: float  # d*_goal (m)
    repulsive_gain: float        # eta
    influence_distance: float    # d0 (m)
    repulsive_exponent: float    # n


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
    ParameterSpec('control_rate', DOUBLE, 20.0,
                  'Control rate (Hz); the moving step is max_speed / control_rate',
                  0.0, 10000.0, True, read_only=True),
    ParameterSpec('max_speed', DOUBLE, 1.0, 'Robot speed (m/s) along the descent direction',
                  0.0, 100.0, True),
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
                  'Obstacle inputs: markers (MarkerArray on obstacles) and/or scan (LaserScan '
                  'on scan); with both, the world is their union',
                  choices=tuple(s.value for s in ObstacleSource), read_only=True,
                  node_only=True),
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
#: file may set them, and they are checked here with the type rclpy gives them.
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
_QOS_NAME = re.compile(r'qos_overrides\.(/[^.]*)\.(publisher|subscription)(_[^.]+)?\.([^.]+)')


def default_values(include_node: bool = False) -> dict:
    """Return {name: default} for every parameter (the node's own ones on request)."""
    return {spec.name: (list(spec.default) if isinstance(spec.default, list) else spec.default)
            for spec in SPECS if include_node or not spec.node_only}


def check_value(spec: ParameterSpec, value: Any) -> Any:
    """
    Return ``value`` if it has the spec's type and range, else raise ParameterError.

    Types follow rclpy: a YAML integer is not a double (write 2.0, not 2).  Arrays may be
    lists, tuples or ``array.array`` (as rclpy gives them) and are returned as lists; a
    clearable double[] (goal) takes an empty array of any element type as [] (none).
    """
    name, kind = spec.name, spec.kind

    def refuse(why: str):
        raise ParameterError(f'{name}: {why}')

    if kind == DOUBLE:
        if isinstance(value, bool) or not isinstance(value, float):
            refuse(f'expected a double, got {type(value).__name__} {value!r}'
                   + (f' (write {float(value)!r})' if isinstance(value, int)
                      and not isinstance(value, bool) else ''))
        if math.isnan(value):
            refuse('is NaN')
    elif kind == INTEGER:
        if isinstance(value, bool) or not isinstance(value, int):
            refuse(f'expected an integer, got {type(value).__name__} {value!r}')
    elif kind == BOOL:
        if not isinstance(value, bool):
            refuse(f'expected a bool, got {type(value).__name__} {value!r}')
    elif kind == STRING:
        if not isinstance(value, str):
            refuse(f'expected a string, got {type(value).__name__} {value!r}')
        if spec.choices and value not in spec.choices:
            refuse(f"unknown value {value!r}: expected one of {', '.join(spec.choices)}")
    elif kind == STRING_ARRAY:
        if not isinstance(value, (list, tuple)) or any(not isinstance(v, str) for v in value):
            refuse(f'expected a list of strings, got {value!r}')
        unknown = [v for v in value if spec.choices and v not in spec.choices]
        if unknown:
            refuse(f"unknown value {unknown[0]!r}: expected any of {', '.join(spec.choices)}")
        value = list(value)
    elif kind == DOUBLE_ARRAY:
        if spec.clearable and isinstance(value, (list, tuple, array)) and len(value) == 0:
            return []
        if (not isinstance(value, (list, tuple, array))
                or (isinstance(value, array) and value.typecode not in 'fd')
                or any(isinstance(v, bool) or not isinstance(v, float) for v in value)):
            refuse(f'expected a list of doubles (e.g. [1.0, 2.0]), got {value!r}')
        if any(not math.isfinite(v) for v in value):
            refuse(f'has a value that is not finite: {list(value)!r}')
        value = list(value)
    if spec.low is not None and kind in (DOUBLE, INTEGER):
        below = value <= spec.low if spec.low_exclusive else value < spec.low
        if below or value > spec.high:
            refuse(f'{value!r} is out of range {spec.range_text}')
    return value


@dataclass(frozen=True)
class PlannerConfig:
    """A checked set of the core's parameters (attribute = parameter name, '.' -> '_')."""

    method: str
    robot_kinematics: str
    attractive_gain: float
    goal_switch_distance: float
    repulsive_gain: float
    influence_distance: float
    repulsive_exponent: float
    navigation_k: float
    navigation_k_per_obstacle: float
    navigation_k_max: float
    navigation_release_distance: float
    navigation_release_alignment: float
    navigation_max_switches: int
    local_minimum_window_steps: int
    local_minimum_min_displacement: float
    local_minimum_patience_steps: int
    local_minimum_detour_ratio: float
    local_minimum_force_tolerance: float
    control_rate: float
    max_speed: float
    max_angular_speed: float
    max_linear_acceleration: float
    max_angular_acceleration: float
    rotate_in_place_angle: float
    goal_tolerance: float
    max_steps: int
    robot_radius: float
    frame_id: str
    workspace_center: list
    workspace_radius: float
    start: list
    start_yaw: float
    goal: list
    obstacles_x: list
    obstacles_y: list
    obstacles_radius: list

    @staticmethod
    def from_parameters(values: Mapping[str, Any]) -> 'PlannerConfig':
        """Check every value (type, range, then the cross-parameter rules) and build."""
        merged = default_values()
        unknown = sorted(set(values) - set(SPEC_BY_NAME))
        if unknown:
            raise ParameterError(f'{unknown[0]}: unknown parameter')
        merged.update({k: v for k, v in values.items() if not SPEC_BY_NAME[k].node_only})
        checked = {name.replace('.', '_'): check_value(SPEC_BY_NAME[name], value)
                   for name, value in merged.items()}
        config = PlannerConfig(**checked)
        config.check_rules()
        return config

    def to_parameters(self) -> dict:
        """Return {parameter name: value}, the inverse of from_parameters."""
        return {spec.name: getattr(self, spec.name.replace('.', '_'))
                for spec in SPECS if not spec.node_only}

    def replace(self, **changes: Any) -> 'PlannerConfig':
        """Return a checked copy with some parameters changed (names as parameters)."""
        values = self.to_parameters()
        values.update(changes)
        return PlannerConfig.from_parameters(values)

    @property
    def gains(self) -> FieldGains:
        """Return the potential-field gains."""
        return FieldGains(self.attractive_gain, self.goal_switch_distance, self.repulsive_gain,
                          self.influence_distance, self.repulsive_exponent)

    def starting_k(self, num_obstacles: int) -> float:
        """
        Return the starting k for a world of M obstacles (automatic unless per-obstacle 0).

        k = max(navigation_k, k_per_obstacle * M), at most navigation.k_max.  Measured on
        random sphere worlds (benchmarks/): with k ~ 4M the navigation function has no
        spurious minimum in practice and its descent hugs the obstacles, so its paths are
        within a few per cent of the shortest.
        """
        return min(max(self.navigation_k, self.navigation_k_per_obstacle * num_obstacles),
                   self.navigation_k_max)

    @property
    def step_length(self) -> float:
        """Return the moving step (m): max_speed / control_rate (the paper's 0.05)."""
        return self.max_speed / self.control_rate

    @property
    def period(self) -> float:
        """Return the control period in seconds."""
        return 1.0 / self.control_rate

    def world(self) -> World:
        """Return the validated default world; raise InvalidWorldError if it is not valid."""
        return World.from_lists(self.workspace_center, self.workspace_radius, self.obstacles_x,
                                self.obstacles_y, self.obstacles_radius, self.robot_radius)

    def check_rules(self) -> None:
        """Cross-parameter rules; raise ParameterError naming the parameter."""
        for name in ('workspace.center', 'start'):
            if len(getattr(self, name.replace('.', '_'))) != 2:
                raise ParameterError(f'{name}: expected [x, y], got '
                                     f'{getattr(self, name.replace(".", "_"))!r}')
        if len(self.goal) not in (0, 2):
            raise ParameterError(f'goal: expected [x, y] or [] (none), got {self.goal!r}')
        lengths = {len(self.obstacles_x), len(self.obstacles_y), len(self.obstacles_radius)}
        if len(lengths) != 1:
            raise ParameterError(
                'obstacles.x: obstacles.x, obstacles.y and obstacles.radius must have the '
                f'same length (got {len(self.obstacles_x)}, {len(self.obstacles_y)}, '
                f'{len(self.obstacles_radius)})')
        if self.navigation_k_max < self.navigation_k:
            raise ParameterError(f'navigation.k_max: {self.navigation_k_max} is below '
                                 f'navigation_k {self.navigation_k}')


def check_parameters(values: Mapping[str, Any]) -> tuple[PlannerConfig, dict]:
    """
    Check a whole parameter set as the node and plan_path both do; return (config, node values).

    ``values`` maps parameter names to plain values (lists for arrays), as load_params_file
    returns them or as the node reads them; missing parameters take their defaults.  Besides
    the names in SPECS it accepts rclpy's own parameters (ROS_OWN_PARAMETERS) and QoS
    overrides (``qos_overrides.`` names, see check_qos_override), and checks them too.

    Returns the checked PlannerConfig (core parameters, cross-parameter rules included) and
    {name: checked value} of every node-only parameter (defaults filled in).  Raises
    ParameterError whose message starts with the refused key: ``NAME: unknown parameter`` for a
    name that is none of these.  The world (overlaps, a start or goal inside an obstacle) is
    not checked here: PlannerConfig.world() and World.check_free do it.
    """
    unknown = sorted(name for name in values if name not in SPEC_BY_NAME
                     and name not in ROS_OWN_SPEC_BY_NAME
                     and not name.startswith(QOS_OVERRIDES_PREFIX))
    if unknown:
        raise ParameterError(f'{unknown[0]}: unknown parameter')
    for name in sorted(values):
        if name in ROS_OWN_SPEC_BY_NAME:
            check_value(ROS_OWN_SPEC_BY_NAME[name], values[name])
    merged = default_values(include_node=True)
    merged.update({name: value for name, value in values.items() if name in SPEC_BY_NAME})
    checked = {name: check_value(SPEC_BY_NAME[name], value) for name, value in merged.items()}
    config = PlannerConfig.from_parameters(
        {name: value for name, value in checked.items() if not SPEC_BY_NAME[name].node_only})
    for name in sorted(values):
        if name.startswith(QOS_OVERRIDES_PREFIX):
            check_qos_override(name, values[name])
    if len(checked['scan.offset']) != 3:
        raise ParameterError(f"scan.offset: expected [x, y, yaw], got {checked['scan.offset']!r}")
    return config, {name: value for name, value in checked.items()
                    if SPEC_BY_NAME[name].node_only}


def check_qos_override(name: str, value: Any) -> Any:
    """
    Return a QoS override's value if rclpy can apply it, else raise ParameterError naming it.

    ``name`` is ``qos_overrides.<topic>.<publisher|subscription>[_<id>].<policy>`` with the
    fully qualified topic (``/obstacles``), as rclpy's QoSOverridingOptions declares it.
    """
    def refuse(why: str):
        raise ParameterError(f'{name}: {why}')

    match = _QOS_NAME.fullmatch(name)
    if not match:
        refuse('expected qos_overrides.</topic>.<publisher|subscription>[_<id>].<policy>')
    entity, policy = match.group(2), match.group(4)
    if policy not in QOS_POLICIES:
        refuse(f"unknown QoS policy {policy!r}: expected one of {', '.join(QOS_POLICIES)}")
    if policy == 'lifespan' and entity != 'publisher':
        refuse('lifespan applies to publishers only')
    allowed = QOS_POLICIES[policy]
    if allowed == BOOL:
        if not isinstance(value, bool):
            refuse(f'expected a bool, got {type(value).__name__} {value!r}')
    elif allowed == INTEGER:
        if isinstance(value, bool) or not isinstance(value, int):
            refuse(f'expected an integer, got {type(value).__name__} {value!r}')
        if value < 0:
            refuse(f'{value!r} is out of range [0, {2 ** 63 - 1}]')
    elif not isinstance(value, str):
        refuse(f'expected a string, got {type(value).__name__} {value!r}')
    elif value.lower() not in allowed:
        refuse(f"unknown value {value!r}: expected one of {', '.join(allowed)}")
    return value
