# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""Plan a whole path offline: the same core loop the node runs one tick at a time."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Optional

import numpy as np

from .hybrid import HybridPlanner, Status
from .parameters import PlannerConfig
from .robot import PointRobot
from .world import InvalidWorldError, World

INVALID = 'invalid'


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

    def to_json(self) -> dict:
        """Return the JSON object of ``plan_path --json``."""
        return {'status': self.status, 'steps': self.steps, 'path_length': self.path_length,
                'final': self.final, 'switches': self.switches, 'k': self.k,
                'message': self.message, 'events': self.events,
                'switch_points': self.switch_points, 'path': self.path}


def path_length(points: np.ndarray) -> float:
    """Return the length (m) of a polyline given as an (N, 2) array."""
    if len(points) < 2:
        return 0.0
    steps = np.diff(points, axis=0)
    return float(np.sum(np.hypot(steps[:, 0], steps[:, 1])))


def plan(config: PlannerConfig, world: Optional[World] = None, goal=None) -> PlanResult:
    """
    Run the planner from config.start until it reaches the goal or reports stuck.

    ``world`` and ``goal`` default to the config's.  An invalid world, start or goal gives
    status ``invalid`` with the reason, never a path.
    """
    try:
        world = world or config.world()
        start = world.check_free('start', config.start)
        goal = config.goal if goal is None else goal
        if len(goal) == 0:
            raise InvalidWorldError('goal: no goal given (goal is [])')
        goal = world.check_free('goal', goal)
    except InvalidWorldError as error:
        return PlanResult(INVALID, message=str(error))
    planner = HybridPlanner(config, world, goal)
    robot = PointRobot(start)
    points = [robot.position.copy()]
    events = []
    while True:
        result = planner.step(robot.position)
        if result.event:
            events.append(result.event)
        if result.status in (Status.REACHED, Status.STUCK):
            break
        points.append(robot.apply(result.velocity, config.period).copy())
    path = np.array(points)
    final = path[-1]
    return PlanResult(
        status=result.status.value, steps=planner.steps, path_length=path_length(path),
        final=[float(final[0]), float(final[1])], switches=planner.switches, k=planner.k,
        path=path.tolist(), message=events[-1] if events else '', events=events,
        switch_points=[list(p) for p in planner.switch_points])
