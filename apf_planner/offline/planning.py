# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""Plan a whole path offline: the rollout (rollout.py) looped on the simulated plant."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Optional

from ..config.enums import State
from ..config.planner_config import PlannerConfig
from ..robot.plant import Pose2D, SimulatedPlant, start_pose
from ..robot.rollout import Rollout
from ..world.free_space import FreeSpace
from ..world.world import InvalidWorldError

#: The status of a plan whose params, world, start or goal was refused.
INVALID = State.INVALID.value


@dataclass
class PlanResult:
    """The outcome of one plan (the fields of ``plan_path --json``)."""

    status: str
    steps: int = 0
    path_length: float = 0.0
    final: Optional[list] = None
    switches: int = 0
    k: float = 0.0
    path: list = field(default_factory=list)
    message: str = ''
    events: list = field(default_factory=list)
    switch_points: list = field(default_factory=list)
    final_yaw: float = 0.0

    def to_json(self) -> dict:
        """Return the JSON object of ``plan_path --json``."""
        return {'status': self.status, 'steps': self.steps, 'path_length': self.path_length,
                'final': self.final, 'final_yaw': self.final_yaw, 'switches': self.switches,
                'k': self.k, 'message': self.message, 'events': self.events,
                'switch_points': self.switch_points, 'path': self.path}


def plan(config: PlannerConfig, world=None, goal=None,
         pose: Optional[Pose2D] = None) -> PlanResult:
    """
    Run the rollout on the simulated plant until it reaches the goal or reports stuck.

    ``world`` (a sphere World or a GridWorld: a map), ``goal`` and ``pose`` default to the
    config's.  Without a world, navigation.function grid plans on the config's sphere world
    rasterised at grid.resolution, every step checked against its real circles.  An invalid
    world, start or goal gives status ``invalid`` with the reason, never a path.
    """
    try:
        free_space = None
        if world is None:
            world = config.world()
            if config.uses_grid():
                world, free_space = config.grid_world(), FreeSpace.of_world(world)
        goal = config.goal if goal is None else goal
        if len(goal) == 0:
            raise InvalidWorldError('goal: no goal given (goal is [])')
        pose = pose or start_pose(config)
        rollout = Rollout(config, world, goal, pose, free_space)
    except InvalidWorldError as error:
        return PlanResult(INVALID, message=str(error))
    plant = SimulatedPlant(pose)
    events = []
    while True:
        tick = rollout.step(plant.pose)
        if tick.event:
            events.append(tick.event)
        if tick.state.final:
            break
        plant.apply(tick.twist, config.period)
    planner = rollout.planner
    final = rollout.points[-1]
    return PlanResult(
        status=tick.state.value, steps=rollout.steps, path_length=rollout.length,
        final=[final[0], final[1]], switches=planner.switches, k=planner.k,
        path=[list(p) for p in rollout.points], message=events[-1] if events else '',
        events=events, switch_points=[list(p) for p in planner.switch_points],
        final_yaw=plant.pose.yaw)
