# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""The node's parameters: descriptors from the one table (config/table.py), declared and read."""

from __future__ import annotations

from rcl_interfaces.msg import (FloatingPointRange, IntegerRange, ParameterDescriptor,
                                ParameterType)
from rclpy.exceptions import (InvalidParameterTypeException, InvalidParameterValueException,
                              ParameterException, ParameterUninitializedException)
from rclpy.parameter import Parameter

from ..config.enums import NavigationFunction, ObstacleSource, RobotSource
from ..config.planner_config import check_parameters
from ..navigation.scan_belief import window_cells, WINDOW_MAX_CELLS
from ..config.table import (BOOL, DOUBLE, DOUBLE_ARRAY, INTEGER, ParameterError, ParameterSpec,
                            SPECS, STRING, STRING_ARRAY)

ROS_TYPES = {DOUBLE: ParameterType.PARAMETER_DOUBLE, INTEGER: ParameterType.PARAMETER_INTEGER,
             STRING: ParameterType.PARAMETER_STRING, BOOL: ParameterType.PARAMETER_BOOL,
             DOUBLE_ARRAY: ParameterType.PARAMETER_DOUBLE_ARRAY,
             STRING_ARRAY: ParameterType.PARAMETER_STRING_ARRAY}


class StartupError(RuntimeError):
    """The node refuses to start: a parameter is wrong (the message names the key)."""


def descriptor(spec: ParameterSpec) -> ParameterDescriptor:
    """Return the ROS parameter descriptor of a ParameterSpec (continuous ranges: step 0)."""
    result = ParameterDescriptor(name=spec.name, type=ROS_TYPES[spec.kind],
                                 description=spec.description, read_only=spec.read_only,
                                 dynamic_typing=spec.clearable)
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
        return list(value)  # array.array('d') of floats, ('q') of ints, or a list of str
    return value


def declare_parameters(node) -> None:
    """
    Check the overrides (params files, -p) as plan_path does, then declare every parameter.

    Raise StartupError naming the first refused key (an unknown name, a wrong type or range,
    a bad QoS override).
    """
    overrides = getattr(node, '_parameter_overrides', {}) or {}
    try:
        check_parameters({name: plain(p.value) for name, p in overrides.items()})
    except ParameterError as error:
        raise StartupError(str(error)) from error
    for spec in SPECS:
        default = spec.default
        if isinstance(default, list) and not default:
            # rclpy cannot infer [] as double[]; a clearable one (goal) takes any empty array.
            default = None if spec.clearable else Parameter.Type.DOUBLE_ARRAY
        try:
            node.declare_parameter(spec.name, default, descriptor(spec))
        except (InvalidParameterTypeException, InvalidParameterValueException,
                ParameterException) as error:
            raise StartupError(f'{spec.name}: {error}') from error


def parameter_values(node) -> dict:
    """Return {name: plain value} of every declared parameter (unset array -> [])."""
    values = {}
    for spec in SPECS:
        try:
            values[spec.name] = plain(node.get_parameter(spec.name).value)
        except ParameterUninitializedException:
            values[spec.name] = []
    return values


def check_node_parameters(values: dict, start: bool = True) -> tuple:
    """
    Check a whole parameter set; return (PlannerConfig, {name: value}, the params' world).

    ``values`` holds every parameter; the returned mapping has every checked value (node-only
    ones included).  ``start``: also check that the simulated robot's start is free (at
    start-up; a runtime change is checked against where the robot is instead).
    """
    config, node_values = check_parameters(values)
    node_values = {**config.to_parameters(), **node_values}
    cells = window_cells(node_values['grid.window_size'], config.grid_resolution)
    if cells > WINDOW_MAX_CELLS:
        raise ParameterError(f"grid.window_size: {node_values['grid.window_size']:g} m at "
                             f'grid.resolution {config.grid_resolution:g} m is {cells} cells, '
                             f'more than {WINDOW_MAX_CELLS} (the lidar belief\'s budget)')
    world = config.world()
    if ObstacleSource.MAP in set(node_values['obstacle_sources']):
        # The map rule: the workspace is the map, which comes later (the covered rule then
        # stops a robot or refuses a goal that it covers).
        if config.navigation_function == NavigationFunction.SPHERE_WORLD.value:
            raise ParameterError('navigation.function: sphere_world cannot plan on a map '
                                 '(obstacle_sources map): use grid or auto')
        return config, node_values, world
    if start and node_values['robot.source'] == RobotSource.SIMULATED:
        world.check_free('start', config.start)
    if config.goal:
        world.check_free('goal', config.goal)
    return config, node_values, world


def markdown_table() -> str:
    """Return the README's parameter table, generated from the one table (table.SPECS)."""
    rows = ['| parameter | type | default | range | description |',
            '|---|---|---|---|---|']
    for spec in SPECS:
        default = spec.default
        text = 'true' if default is True else 'false' if default is False else (
            '[' + ', '.join(str(v) for v in default) + ']' if isinstance(default, list)
            else str(default))
        flags = ' (read-only)' if spec.read_only else ''
        choices = spec.range_text.replace(' | ', ', ')  # a '|' would split the cell
        rows.append(f'| `{spec.name}` | {spec.kind} | `{text}` | {choices} | '
                    f'{spec.description}{flags} |')
    return '\n'.join(rows) + '\n'
