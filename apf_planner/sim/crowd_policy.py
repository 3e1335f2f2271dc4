# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
The planner as a robot policy of the crowd benchmark (crowd.py's RobotPolicy protocol).

One job: drive the benchmark's robot with the node's own rollout (robot/rollout.py Rollout:
the hybrid planner, the plan's head, the holonomic drive, the static and the predictive
safety checks), so that the figures are the planner's, not a re-implementation's.  The rules:

- the world rule: the static part is an empty disk room of ROOM_RADIUS about the origin
  (CrowdNav's scene has no walls: the room only bounds the plan); the humans are the moving
  part, given to the rollout every step with their observed positions, velocities and
  radii (Rollout.set_moving), resting humans included (they are not in the sphere world).
- the rate rule: the rollout ticks once per benchmark step, at control_rate = 1 / dt
  (4 Hz): the command the safety check accepts is the very velocity the benchmark
  applies for the step; the planner plans its steps of step_length (0.05 m) five at a
  time (robot/head.py), so the plan's resolution is the node's.
- the speed rule: max_speed = v_pref, robot_radius = the robot's radius, holonomic, the
  planner's other parameters at their defaults (the paper's).
- the retry rule: a rollout that ends stuck (its trap, stall or lag rules: a crowd can hold
  the robot for long) is started afresh from where the robot is, as an operator would send
  the goal again; one that ends reached holds the robot still (the benchmark ends first).
"""

from __future__ import annotations

from typing import Tuple

from .crowd import Observation, Scenario, TIME_STEP
from ..config.enums import State
from ..config.planner_config import PlannerConfig
from ..robot.plant import Pose2D
from ..robot.rollout import Rollout
from ..world.moving import MovingObstacles

#: The world rule: the room's radius (m), past every start and goal of both scenarios
#: (the square's corners are 5 sqrt(2) = 7.1 m from the origin) with room to go around.
ROOM_RADIUS = 12.0


class ApfCrowdPolicy:
    """The hybrid planner's rollout as a CrowdNav robot policy (the module's rules)."""

    def __init__(self, method: str = 'hybrid', time_step: float = TIME_STEP) -> None:
        """Plan with ``method`` and tick once per ``time_step`` s (the rate rule)."""
        self.method, self.time_step = method, time_step
        self.rollout = None
        self.retries = 0

    def reset(self, scenario: Scenario) -> None:
        """Configure the planner for the scenario's robot and start its rollout."""
        self.config = PlannerConfig.from_parameters({
            'method': self.method, 'robot.kinematics': 'holonomic',
            'control_rate': 1.0 / self.time_step, 'max_speed': float(scenario.robot_v_pref),
            'robot_radius': float(scenario.robot_radius), 'workspace.center': [0.0, 0.0],
            'workspace.radius': ROOM_RADIUS, 'start': [float(v) for v in scenario.robot_start],
            'goal': [float(v) for v in scenario.robot_goal], 'obstacles.x': [],
            'obstacles.y': [], 'obstacles.radius': []})
        self.world = self.config.world()
        self.goal = tuple(float(v) for v in scenario.robot_goal)
        self.rollout = Rollout(self.config, self.world, self.goal,
                               Pose2D(*(float(v) for v in scenario.robot_start)))
        self.retries = 0

    def act(self, observation: Observation) -> Tuple[float, float]:
        """Return the rollout's command (vx, vy) for one step among the observed humans."""
        pose = Pose2D(float(observation.position[0]), float(observation.position[1]), 0.0)
        if self.rollout.done and self.rollout.state is State.STUCK:
            self.rollout = Rollout(self.config, self.world, self.goal, pose)  # retry rule
            self.retries += 1
        self.rollout.set_moving(MovingObstacles(observation.human_positions,
                                                observation.human_velocities,
                                                observation.human_radii))
        twist = self.rollout.step(pose).twist
        return (twist.linear_x, twist.linear_y)  # yaw 0: the body frame is the world's
