# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
PlannerConfig: the core's parameters, built only from values that checks.py has checked.

Its attributes are the table's core parameters (table.SPECS without the node's own ones),
each named as the parameter with '.' -> '_'; the quantities derived from them (the field
gains, the starting k of the navigation function, the moving step, the control period and
the default world) are computed here, once.  ``check_parameters`` is the node's and
plan_path's entry: the whole set checked once, split into PlannerConfig and the node's values.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Mapping

import math
from typing import Optional

from .checks import check_values
from .enums import NavigationFunction
from .table import SPEC_BY_NAME, SPECS
from ..world.grid_world import GridWorld, rasterize
from ..world.occupancy import OccupancyGrid
from ..world.world import World


@dataclass(frozen=True)
class FieldGains:
    """Gains of the artificial potential fields (defaults: table.SPECS, the paper's)."""

    attractive_gain: float       # epsilon
    goal_switch_distance: float  # d*_goal (m)
    repulsive_gain: float        # eta
    influence_distance: float    # d0 (m)
    repulsive_exponent: float    # n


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
    navigation_function: str
    grid_resolution: float
    grid_occupied_thresh: float
    grid_unknown_is_free: bool
    grid_wall_cost_distance: float
    grid_wall_cost_gain: float
    local_minimum_window_steps: int
    local_minimum_min_displacement: float
    local_minimum_patience_steps: int
    local_minimum_detour_ratio: float
    local_minimum_force_tolerance: float
    control_rate: float
    max_speed: float
    step_length: float
    max_angular_speed: float
    max_linear_acceleration: float
    max_angular_acceleration: float
    rotate_in_place_angle: float
    goal_tolerance: float
    max_steps: int
    robot_radius: float
    safety_command_hold_periods: float
    safety_margin: float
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
    def from_checked(checked: Mapping[str, Any]) -> 'PlannerConfig':
        """Build from check_values' result (the node's own parameters in it are left out)."""
        return PlannerConfig(**{SPEC_BY_NAME[name].attribute: value
                                for name, value in checked.items()
                                if not SPEC_BY_NAME[name].node_only})

    @staticmethod
    def from_parameters(values: Mapping[str, Any]) -> 'PlannerConfig':
        """Check the core's values (type, range, then the rules across them) and build."""
        return PlannerConfig.from_checked(check_values(values, include_node=False))

    def to_parameters(self) -> dict:
        """Return {parameter name: value}, the inverse of from_parameters."""
        return {spec.name: getattr(self, spec.attribute) for spec in SPECS if not spec.node_only}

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
    def drive_step(self) -> float:
        """Return the distance (m) the robot drives in one control period at max_speed."""
        return self.max_speed / self.control_rate

    @property
    def period(self) -> float:
        """Return the control period in seconds."""
        return 1.0 / self.control_rate

    def world(self) -> World:
        """Return the validated default world; raise InvalidWorldError if it is not valid."""
        return World.from_lists(self.workspace_center, self.workspace_radius, self.obstacles_x,
                                self.obstacles_y, self.obstacles_radius, self.robot_radius)

    def uses_grid(self, has_map: bool = False, has_walls: bool = False) -> bool:
        """
        Return whether the hybrid plans on a grid (navigation.function).

        auto: on a grid when a map is given or walls are present (the sphere world cannot
        hold them without losing free space), else in the sphere world.
        """
        choice = NavigationFunction(self.navigation_function)
        if choice is NavigationFunction.AUTO:
            return has_map or has_walls
        return choice is NavigationFunction.GRID

    def grid_world(self, grid: Optional[OccupancyGrid] = None,
                   bounded: bool = True) -> GridWorld:
        """
        Return the GridWorld of ``grid`` with these parameters (grid.*, robot_radius).

        ``grid`` None: the default sphere world rasterised at grid.resolution
        (grid_world.rasterize).  ``bounded``: the grid's edge is a wall (a map).
        """
        if grid is None:
            grid = rasterize(self.world(), self.grid_resolution)
        return GridWorld(grid, **self.grid_parameters(bounded))

    def grid_parameters(self, bounded: bool = True) -> dict:
        """Return the GridWorld parameters (all but the grid) grid_world gives its worlds."""
        return {'robot_radius': float(self.robot_radius),
                'occupied_thresh_percent': int(math.ceil(100.0 * self.grid_occupied_thresh
                                                         - 1e-9)),
                'unknown_is_free': self.grid_unknown_is_free, 'bounded': bounded,
                'wall_cost_distance': self.grid_wall_cost_distance,
                'wall_cost_gain': self.grid_wall_cost_gain}

    def planning_world(self, grid: Optional[OccupancyGrid] = None):
        """Return the world the planner plans in: a GridWorld if it uses a grid, else World."""
        if self.uses_grid(has_map=grid is not None):
            return self.grid_world(grid)
        return self.world()


def check_parameters(values: Mapping[str, Any]) -> tuple[PlannerConfig, dict]:
    """
    Check a whole parameter set as the node and plan_path both do; return (config, node values).

    ``values`` as check_values takes them (rclpy's own parameters and QoS overrides
    accepted and checked too); missing parameters take their defaults.  Returns the
    PlannerConfig and {name: checked value} of every node-only parameter (defaults filled
    in); raises ParameterError whose message starts with the refused key.  The world is not
    checked here: PlannerConfig.world() and World.check_free do it.
    """
    checked = check_values(values, include_node=True)
    return PlannerConfig.from_checked(checked), {
        name: value for name, value in checked.items() if SPEC_BY_NAME[name].node_only}
