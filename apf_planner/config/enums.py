# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""The package's vocabulary: methods, kinematics, robot sources, obstacle sources and states."""

import enum


class Method(str, enum.Enum):
    """The planner of the paper to run."""

    TRADITIONAL = 'traditional'  # Khatib APF (eqs 1-4)
    IMPROVED = 'improved'        # conic attraction + Ge-Cui repulsion (eqs 5-10)
    HYBRID = 'hybrid'            # improved APF, navigation function (eq 11) in local minima


class Kinematics(str, enum.Enum):
    """How the robot moves: cmd_vel linear.x/y (holonomic) or linear.x + angular.z."""

    HOLONOMIC = 'holonomic'
    DIFFERENTIAL = 'differential'


class NavigationFunction(str, enum.Enum):
    """The hybrid's navigation function: the world model it escapes in."""

    SPHERE_WORLD = 'sphere_world'  # Rimon-Koditschek on disjoint disks in a disk (the paper)
    GRID = 'grid'                  # the cost-to-go on an occupancy grid (any geometry)
    AUTO = 'auto'                  # grid with a map or walls, else the sphere world


class RobotSource(str, enum.Enum):
    """Where the robot's pose comes from."""

    SIMULATED = 'simulated'  # the node integrates its own robot and publishes odom
    ODOMETRY = 'odometry'    # a real (or simulated elsewhere) robot publishes odom


class ObstacleSource(str, enum.Enum):
    """Obstacle inputs of the node."""

    MARKERS = 'markers'  # visualization_msgs/MarkerArray on obstacles
    SCAN = 'scan'        # sensor_msgs/LaserScan on scan
    MAP = 'map'          # nav_msgs/OccupancyGrid on map (latched, as map_server's)


class State(str, enum.Enum):
    """What the planner (and the node, on ~/state) is doing."""

    IDLE = 'idle'                        # no goal, or not active
    MOVING = 'moving'                    # descending the APF
    ESCAPING = 'escaping'                # descending the navigation function
    REACHED = 'reached'                  # within goal_tolerance of the goal
    STUCK = 'stuck'                      # the method gave up (trap, k_max, max_steps)
    INVALID = 'invalid'                  # no valid goal
    NO_ODOMETRY = 'no_odometry'          # odometry missing, late or unusable: stopped
    OBSTACLES_STALE = 'obstacles_stale'  # obstacle data older than obstacle_timeout: stopped
    ROBOT_COVERED = 'robot_covered'      # an obstacle covers the robot: stopped
    GOAL_COVERED = 'goal_covered'        # an obstacle covers the goal: stopped short
    PLANNING = 'planning'                # the goal's field is computed beside the loop: stopped

    @property
    def drives(self) -> bool:
        """Return True for the states in which cmd_vel may be non-zero."""
        return self in (State.MOVING, State.ESCAPING)

    @property
    def final(self) -> bool:
        """Return True when a plan has ended (a new goal or a replan starts another)."""
        return self in (State.REACHED, State.STUCK)
