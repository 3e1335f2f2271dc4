# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
The one validation path of a parameter set: names, types, ranges, then the rules across them.

``check_values`` is what the node (at start-up and on every change) and plan_path both run,
so that they accept and refuse the same values with the same one-line message, which starts
with the refused key.  In order:

1. names: a key is a parameter of the table (table.SPECS), one of rclpy's own, or a QoS
   override; anything else is ``NAME: unknown parameter``;
2. types and ranges, one function per type, as rclpy applies them: a YAML integer is not a
   double (rclpy refuses 2 for a double parameter), arrays keep one element type, a double is
   never NaN, an array never holds a non-finite value (no geometry is infinite);
3. the rules across parameters (or within an array's length), one function each, named:
   the point rule, the goal rule, the obstacle-lists rule, the k-range rule (core), then the
   QoS overrides and the scan-offset rule (the node's).

The world itself (overlaps, a start or goal inside an obstacle) is not checked here:
World.from_lists and World.check_free do it.
"""

from __future__ import annotations

from array import array
import math
import re
from typing import Any, Mapping

from .table import (BOOL, default_values, DOUBLE, DOUBLE_ARRAY, INTEGER, ParameterError,
                    ParameterSpec, QOS_OVERRIDES_PREFIX, QOS_POLICIES, ROS_OWN_SPEC_BY_NAME,
                    SPEC_BY_NAME, STRING, STRING_ARRAY)

#: The name of a QoS override as rclpy's QoSOverridingOptions declares it (the topic fully
#: qualified, an optional entity id after publisher_ / subscription_).
_QOS_NAME = re.compile(r'qos_overrides\.(/[^.]*)\.(publisher|subscription)(_[^.]+)?\.([^.]+)')
#: The largest QoS duration or depth: rclpy stores them in a signed 64-bit integer.
QOS_INTEGER_MAX = 2 ** 63 - 1
#: array.array type codes of floating-point elements (rclpy gives double[] as array('d')).
_FLOAT_TYPECODES = 'fd'


def refuse(name: str, why: str):
    """Raise the ParameterError of parameter ``name``: ``name: why``."""
    raise ParameterError(f'{name}: {why}')


# ----------------------------------------------------------------- types, one function each

def check_double(name: str, value: Any) -> float:
    """Check a double: a float, not a bool or an int (rclpy refuses 2 for 2.0), not NaN."""
    if isinstance(value, bool) or not isinstance(value, float):
        refuse(name, f'expected a double, got {type(value).__name__} {value!r}'
               + (f' (write {float(value)!r})' if isinstance(value, int)
                  and not isinstance(value, bool) else ''))
    if math.isnan(value):
        refuse(name, 'is NaN')
    return value


def check_integer(name: str, value: Any) -> int:
    """Check an integer: an int that is not a bool (YAML's true is not 1 to rclpy)."""
    if isinstance(value, bool) or not isinstance(value, int):
        refuse(name, f'expected an integer, got {type(value).__name__} {value!r}')
    return value


def check_bool(name: str, value: Any) -> bool:
    """Check a bool: True or False only (rclpy refuses 1)."""
    if not isinstance(value, bool):
        refuse(name, f'expected a bool, got {type(value).__name__} {value!r}')
    return value


def check_string(name: str, value: Any) -> str:
    """Check a string."""
    if not isinstance(value, str):
        refuse(name, f'expected a string, got {type(value).__name__} {value!r}')
    return value


def check_string_array(name: str, value: Any) -> list:
    """Check a string[]: a list or tuple of strings, returned as a list."""
    if not isinstance(value, (list, tuple)) or any(not isinstance(v, str) for v in value):
        refuse(name, f'expected a list of strings, got {value!r}')
    return list(value)


def check_double_array(name: str, value: Any) -> list:
    """
    Check a double[]: a list, tuple or array('d') of finite floats; return it as a list.

    An empty array of integers (array('q')) is an integer[] to rclpy, not a double[].
    """
    if (not isinstance(value, (list, tuple, array))
            or (isinstance(value, array) and value.typecode not in _FLOAT_TYPECODES)
            or any(isinstance(v, bool) or not isinstance(v, float) for v in value)):
        refuse(name, f'expected a list of doubles (e.g. [1.0, 2.0]), got {value!r}')
    if any(not math.isfinite(v) for v in value):
        refuse(name, f'has a value that is not finite: {list(value)!r}')
    return list(value)


#: The type check of each parameter type of the table.
TYPE_CHECKS: dict = {DOUBLE: check_double, INTEGER: check_integer, BOOL: check_bool,
                     STRING: check_string, STRING_ARRAY: check_string_array,
                     DOUBLE_ARRAY: check_double_array}


def is_empty_array(value: Any) -> bool:
    """Return True for an empty list, tuple or array.array of any element type."""
    return isinstance(value, (list, tuple, array)) and len(value) == 0


def check_choice(name: str, value: str, choices: tuple) -> None:
    """Check that a string parameter with choices holds one of them."""
    if value not in choices:
        refuse(name, f"unknown value {value!r}: expected one of {', '.join(choices)}")


def check_choices(name: str, values: list, choices: tuple) -> None:
    """Check that a string[] with choices holds only those (any of them, in any number)."""
    unknown = [v for v in values if v not in choices]
    if unknown:
        refuse(name, f"unknown value {unknown[0]!r}: expected any of {', '.join(choices)}")


def check_range(spec: ParameterSpec, value: float) -> None:
    """Check that a number lies in the spec's range (the lower bound excluded if it says so)."""
    below = value <= spec.low if spec.low_exclusive else value < spec.low
    if below or value > spec.high:
        refuse(spec.name, f'{value!r} is out of range {spec.range_text}')


def check_value(spec: ParameterSpec, value: Any) -> Any:
    """
    Return ``value`` if it has the spec's type, choices and range, else raise ParameterError.

    Arrays may be lists, tuples or ``array.array`` (as rclpy gives them) and are returned as
    lists; a clearable double[] (goal) takes an empty array of any element type as [] (none),
    as ``ros2 param set goal "[]"`` sends an empty array of no particular type.
    """
    if spec.clearable and spec.kind == DOUBLE_ARRAY and is_empty_array(value):
        return []
    value = TYPE_CHECKS[spec.kind](spec.name, value)
    if spec.choices and spec.kind == STRING:
        check_choice(spec.name, value, spec.choices)
    if spec.choices and spec.kind == STRING_ARRAY:
        check_choices(spec.name, value, spec.choices)
    if spec.low is not None and spec.kind in (DOUBLE, INTEGER):
        check_range(spec, value)
    return value


def check_qos_override(name: str, value: Any) -> Any:
    """
    Return a QoS override's value if rclpy can apply it, else raise ParameterError naming it.

    ``name`` is ``qos_overrides.<topic>.<publisher|subscription>[_<id>].<policy>`` with the
    fully qualified topic (``/obstacles``), as rclpy's QoSOverridingOptions declares it;
    policy values are read case-insensitively, as rclpy reads them; lifespan is a writer's.
    """
    match = _QOS_NAME.fullmatch(name)
    if not match:
        refuse(name, 'expected qos_overrides.</topic>.<publisher|subscription>[_<id>].<policy>')
    entity, policy = match.group(2), match.group(4)
    if policy not in QOS_POLICIES:
        refuse(name, f"unknown QoS policy {policy!r}: expected one of {', '.join(QOS_POLICIES)}")
    if policy == 'lifespan' and entity != 'publisher':
        refuse(name, 'lifespan applies to publishers only')
    allowed = QOS_POLICIES[policy]
    if allowed == BOOL:
        check_bool(name, value)
    elif allowed == INTEGER:
        check_integer(name, value)
        if value < 0:
            refuse(name, f'{value!r} is out of range [0, {QOS_INTEGER_MAX}]')
    else:
        if check_string(name, value).lower() not in allowed:
            refuse(name, f"unknown value {value!r}: expected one of {', '.join(allowed)}")
    return value


# ----------------------------------------------------------------- rules across parameters

def point_rule(values: Mapping[str, Any]) -> None:
    """Apply the point rule: workspace.center and start are points [x, y]."""
    for name in ('workspace.center', 'start'):
        if len(values[name]) != 2:
            refuse(name, f'expected [x, y], got {values[name]!r}')


def goal_rule(values: Mapping[str, Any]) -> None:
    """Apply the goal rule: goal is a point [x, y] or [] (none: wait for goal_pose)."""
    if len(values['goal']) not in (0, 2):
        refuse('goal', f"expected [x, y] or [] (none), got {values['goal']!r}")


def obstacle_lists_rule(values: Mapping[str, Any]) -> None:
    """Apply the obstacle-lists rule: obstacles.x, .y and .radius describe the same disks."""
    lengths = [len(values[f'obstacles.{axis}']) for axis in ('x', 'y', 'radius')]
    if len(set(lengths)) != 1:
        refuse('obstacles.x', 'obstacles.x, obstacles.y and obstacles.radius must have the '
               f'same length (got {lengths[0]}, {lengths[1]}, {lengths[2]})')


def k_range_rule(values: Mapping[str, Any]) -> None:
    """Apply the k-range rule: the hybrid raises k from navigation_k up to navigation.k_max."""
    if values['navigation.k_max'] < values['navigation_k']:
        refuse('navigation.k_max', f"{values['navigation.k_max']} is below "
               f"navigation_k {values['navigation_k']}")


def scan_offset_rule(values: Mapping[str, Any]) -> None:
    """Apply the scan-offset rule: scan.offset is a planar pose [x, y, yaw]."""
    if len(values['scan.offset']) != 3:
        refuse('scan.offset', f"expected [x, y, yaw], got {values['scan.offset']!r}")


#: The rules across the core's parameters (PlannerConfig), in the order they are applied.
CORE_RULES: tuple = (point_rule, goal_rule, obstacle_lists_rule, k_range_rule)
#: The rules across the node's own parameters, applied after the QoS overrides.
NODE_RULES: tuple = (scan_offset_rule,)


# ----------------------------------------------------------------- the one path

def check_names(values: Mapping[str, Any], include_node: bool) -> None:
    """Check that every key is in the table (or, for the node, rclpy's own or a QoS one)."""
    def known(name: str) -> bool:
        return name in SPEC_BY_NAME or include_node and (
            name in ROS_OWN_SPEC_BY_NAME or name.startswith(QOS_OVERRIDES_PREFIX))

    unknown = sorted(name for name in values if not known(name))
    if unknown:
        refuse(unknown[0], 'unknown parameter')


def check_values(values: Mapping[str, Any], include_node: bool = True) -> dict:
    """
    Check a parameter set; return {name: checked value} of the table's parameters.

    ``values`` maps parameter names to plain values (lists for arrays), as load_params_file
    returns them or as the node reads them; missing parameters take their defaults.  With
    ``include_node`` (the node and plan_path) the node's own parameters are checked and
    returned too, and rclpy's own parameters and QoS overrides are accepted and checked; without
    it (PlannerConfig.from_parameters) only the core's are, and the node's are ignored.
    Raises ParameterError whose message starts with the first refused key.
    """
    check_names(values, include_node)
    if include_node:
        for name in sorted(values):
            if name in ROS_OWN_SPEC_BY_NAME:
                check_value(ROS_OWN_SPEC_BY_NAME[name], values[name])
    merged = default_values(include_node)
    merged.update({name: value for name, value in values.items() if name in merged})
    checked = {name: check_value(SPEC_BY_NAME[name], value) for name, value in merged.items()}
    for rule in CORE_RULES:
        rule(checked)
    if include_node:
        for name in sorted(values):
            if name.startswith(QOS_OVERRIDES_PREFIX):
                check_qos_override(name, values[name])
        for rule in NODE_RULES:
            rule(checked)
    return checked
