# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
The planner's state machine: APF descent, trap detection, navigation-function escape.

One ``HybridPlanner`` plans one goal in one world.  ``step(q)`` returns the next step (m)
from q; the caller (robot/head.py) keeps the plan and the robot follows it.

The methods:
- ``traditional`` / ``improved``: descend that APF; a trap ends the plan as ``stuck``.
- ``hybrid``: descend the improved APF; in a trap, descend the navigation function.

The rules (the moving step s is the parameter step_length, 0.05 m by default: a length, not
a speed, so that every rule below is the same at any speed and control rate):
- the safe step rule: each step moves s along the normalised descent direction, shortened to
  the distance to the goal (never past it), and halved (up to MAX_STEP_HALVINGS times)
  until the next position is in free space; when no shortened step is free the plan holds
  still this step.
- the zig-zag rule: when the direction reverses (a fixed step zig-zagging across a thin wall
  of the field) the step follows the bisector of the new and the previous direction.
- the goal rule: reached when the distance to the goal is at most goal_tolerance.
- the trap rule (planner/progress.py): little displacement over a window, no improvement of
  the goal distance for a long time, or a vanishing APF force; for the hybrid also a detour
  (less than local_minimum.detour_ratio of the window travel gained towards the goal).
- the switch rule: APF -> navigation function (hybrid only) on a trap; the trap point is
  remembered.
- the pocket-exit rule (planner/pocket_exit.py): in a pocket the navigation function leads to
  the pocket's exit first; while it heads for an exit the trap detector measures progress
  towards the exit and there is no release.
- the release rule: navigation function -> APF only when the plan is at least
  navigation.release_distance closer to the goal than the last trap point AND the APF
  descent direction agrees with the navigation function's (cosine above
  navigation.release_alignment).  The starting k is automatic (PlannerConfig.starting_k).  The
  navigation function is latched until the goal (no more releases) when a trap lies
  within navigation.release_distance of an earlier trap point (the APF led back into the
  same basin) or after navigation.max_switches switches.  These are the hysteresis: the
  plan never switches back where it was trapped, never twice into the same trap, and
  the number of switches per goal is bounded, so modes cannot chatter.
- the stall rule: a stall while descending the navigation function (the plan stayed within
  NAVIGATION_STALL_STEPS moving steps of a point over the window, or no goal progress for
  patience_steps) is one of its own spurious minima (k too small) or a saddle: k doubles (up
  to navigation.k_max), the plan is kicked across the descent direction (planner/stall.py),
  and the descent goes on.  A stall at k_max is ``stuck``.
- the step budget rule: max_steps steps end the plan as ``stuck``.
- the moving-obstacle rule (only with moving obstacles, ``set_moving``): in either mode the
  step direction n (the mode's unit descent) is bent by the dynamic repulsion U_dyn
  (fields/dynamic_repulsive.py) to n - grad U_dyn / |grad U|, normalised, with grad U the
  APF's own gradient there: in APF mode this is exactly the descent of U + U_dyn, and the
  navigation function's escape is bent by the same weight; the weight |grad U_dyn| / |grad U|
  is cut to 1 (planner/moving.py, the bounded bend rule: the bend chooses the side, it never
  turns the plan back).  The robot's velocity in U_dyn is
  the plan's: max_speed along the previous step's direction (zero at the start).  Where
  U_dyn acts (its gradient is not zero), and for a trap window of steps after, the trap and
  stall rules are suspended: a hold or a detour for an obstacle that passes is not a trap
  of the static field (the detector keeps counting, and judges again once the crowd is out
  of reach and out of its window).  The release rule
  sees the static fields only.  Without moving obstacles nothing of this runs.

In a grid world (world/grid_world.py: a map or a lidar belief; fields/grid_kernel.py) the
same rules run on the grid's fields (kernels.make_kernel picks them), except the sphere-world
rules, which are off (the pocket-exit rule; the stall rule's raised k and its kick to an
obstacle's side): the grid navigation function has a single minimum, at the goal, so there
is no spurious minimum to kick out of and no pocket whose gaps mislead it.  The grid rules
take their place (planner/grid_rules.py, stated there with their reasons): the grid progress
rule (progress by the field's value), the grid latch rule (the first escape latches), the
grid stall rule (no way to the goal: stuck at once; k only counts the stalls), the grid tie
rule (every stall kicks to the left) and the grid slide rule (a step refused at every halving
is slid along the surface).
"""

from __future__ import annotations

from dataclasses import dataclass
import enum
import math
from typing import Optional

import numpy as np

from ..config.numbers import number, point as point_text
from ..config.enums import Method, State
from ..fields.kernels import make_kernel
from . import grid_rules
from .moving import bend, MovingRepulsion
from .pocket_exit import PocketExit
from .progress import ProgressMonitor
from .stall import SADDLE_KICK_STEPS, StallKick
from ..config.planner_config import PlannerConfig
from ..world.moving import MovingObstacles
from ..world.world import Pocket, World

#: A navigation-function stall is a window in which the robot stayed within this many moving
#: steps of where it was (an oscillation about a spurious minimum); a slower drift, such as a
#: zig-zag through a narrow passage, is progress.
NAVIGATION_STALL_STEPS = 2.0

#: Divides a navigation-function descent of zero length (at its minimum) without a NaN.
TINY_NORM = 1e-300

#: Smallest |d_new + d_previous| for which a reversing step follows the bisector.
ZIGZAG_MIN_BISECTOR = 0.2

#: A step of length s from a point of clearance > SAFE_MARGIN * s stays in free space.
SAFE_MARGIN = 1.000001

#: Halvings of a step that would leave free space before the robot holds still.
MAX_STEP_HALVINGS = 12


class Mode(str, enum.Enum):
    """Which field the planner descends."""

    APF = 'apf'
    NAVIGATION_FUNCTION = 'navigation_function'


@dataclass(frozen=True)
class StepResult:
    """One planner step: the displacement (m) and why the state changed, if it did."""

    step: np.ndarray
    status: State
    event: Optional[str] = None


class HybridPlanner:
    """Plan one goal in one world with the traditional, improved or hybrid method."""

    def __init__(self, config: PlannerConfig, world: World, goal,
                 pocket: Optional[Pocket] = None) -> None:
        """Plan towards ``goal`` (free in ``world``); ``pocket``: the pocket-exit rule."""
        self.config = config
        self.world = world
        self.goal = np.asarray(goal, dtype=float).reshape(2)
        self.method = config.method
        self.k = float(config.starting_k(world.num_obstacles))
        self.mode = Mode.APF
        self.status = State.MOVING
        self.switches = 0
        self.steps = 0
        self.switch_points: list = []
        self._gains = config.gains
        self._kernel = make_kernel(world, self.goal, self._gains,
                                   self.method == Method.TRADITIONAL, config.step_length)
        self._grid = not self._kernel.sphere_world
        self._goal_x, self._goal_y = float(self.goal[0]), float(self.goal[1])
        self._build_monitors()
        self._trap_distance = math.inf
        self._latched = False
        self._previous_direction: Optional[tuple] = None
        self._kick = StallKick()
        self._exit = PocketExit(None if self._grid else pocket)
        self._moving: Optional[MovingRepulsion] = None
        self._dynamic_step = -math.inf  # the last step at which U_dyn acted

    def set_moving(self, moving: Optional[MovingObstacles]) -> None:
        """Plan among ``moving`` from now on (the moving-obstacle rule); None or empty: none."""
        self._moving = MovingRepulsion(moving, self.world.robot_radius) \
            if moving is not None and len(moving) else None

    @property
    def exit(self) -> Optional[np.ndarray]:
        """Return the pocket exit the navigation function heads for (pocket-exit rule), or None."""
        return self._exit.point

    @property
    def moving(self) -> Optional[MovingObstacles]:
        """Return the moving obstacles the plan avoids, or None."""
        return self._moving.moving if self._moving is not None else None

    def _build_monitors(self) -> None:
        """Create the trap detectors of the APF and the navigation function (trap, stall rules)."""
        config = self.config
        window_travel = config.local_minimum_window_steps * config.step_length
        self._apf_monitor = ProgressMonitor(
            config.local_minimum_window_steps, config.local_minimum_min_displacement,
            config.local_minimum_patience_steps,
            config.local_minimum_detour_ratio * window_travel
            if self.method == Method.HYBRID else 0.0)
        self._navigation_monitor = ProgressMonitor(
            config.local_minimum_window_steps,
            min(config.local_minimum_min_displacement,
                NAVIGATION_STALL_STEPS * config.step_length),
            config.local_minimum_patience_steps)
        self._monitor = (self._navigation_monitor if self.mode is Mode.NAVIGATION_FUNCTION
                         else self._apf_monitor)

    def reconfigure(self, config: PlannerConfig, world: World,
                    pocket: Optional[Pocket] = None) -> None:
        """
        Go on towards the same goal in another world or with other parameters (same method).

        The mode, switches, trap points and step count are kept (the plan is not restarted);
        k never falls below the automatic k of the new world; the trap detectors start a new
        window only when their parameters or the moving step changed.  ``pocket`` is the
        robot's pocket in the new world (the pocket-exit rule), or None.
        """
        old = self.config
        self.config, self.world, self._gains = config, world, config.gains
        self.k = min(max(self.k, config.starting_k(world.num_obstacles)), config.navigation_k_max)
        self._kernel = make_kernel(world, self.goal, self._gains,
                                   self.method == Method.TRADITIONAL, config.step_length)
        self._grid = not self._kernel.sphere_world
        if self._grid:
            self._exit.clear()  # the pocket-exit rule is a sphere-world rule
            self._exit.pocket = None
        else:
            self._exit.reconfigure(world, self._gains, pocket)
        detector = ('local_minimum_window_steps', 'local_minimum_min_displacement',
                    'local_minimum_patience_steps', 'local_minimum_detour_ratio', 'max_speed',
                    'control_rate')
        if any(getattr(old, name) != getattr(config, name) for name in detector):
            self._build_monitors()
        self.set_moving(self.moving)  # the new world's robot radius

    def restart(self) -> None:
        """Forget the progress history (after the robot was teleported)."""
        self._monitor.reset()
        self._exit.clear()  # the pocket, if any, is the next world's
        self._previous_direction = None  # no zig-zag across the jump (the zig-zag rule)
        if self.status is not State.REACHED:
            self.status = State.ESCAPING if self.mode is Mode.NAVIGATION_FUNCTION \
                else State.MOVING

    def forces(self, q) -> dict:
        """Return the APF forces at q: {'attractive', 'repulsive', 'total'} (-gradients)."""
        ax, ay, rx, ry, _ = self._kernel.apf_gradient_parts(float(q[0]), float(q[1]))
        att, rep = np.array([-ax, -ay]), np.array([-rx, -ry])
        return {'attractive': att, 'repulsive': rep, 'total': att + rep}

    def step(self, q) -> StepResult:
        """Return the planner's next move (m) from position q, by the module's rules."""
        if self.status in (State.REACHED, State.STUCK):
            return StepResult(np.zeros(2), self.status)
        x, y = float(q[0]), float(q[1])
        distance = math.hypot(self._goal_x - x, self._goal_y - y)
        if distance <= self.config.goal_tolerance:
            return self._finish(State.REACHED, f'goal reached ({number(distance)} m away)')
        if self.steps >= self.config.max_steps:
            return self._finish(State.STUCK, f'step budget max_steps={self.config.max_steps} '
                                             'used up')
        self.steps += 1
        events = []
        if self.mode is Mode.NAVIGATION_FUNCTION:
            events.append(self._update_exit(x, y))
        trap = self._monitor.update((x, y), self._progress(x, y, distance))
        dynamic = self._dynamic_gradient(x, y) if self._moving is not None else None
        if dynamic is not None:
            self._dynamic_step = self.steps
        if self.steps - self._dynamic_step <= self.config.local_minimum_window_steps:
            trap = None  # the moving-obstacle rule: the crowd's hold or detour is no trap
        direction = clearance = None
        if self.mode is Mode.APF:
            direction, clearance, trap = self._apf_direction(x, y, trap)
            if trap is not None and self.method != Method.HYBRID:
                return self._finish(State.STUCK, f'trapped at {point_text((x, y))}: {trap}')
            if trap is not None:
                events.append(self._enter_navigation_function(x, y, distance, trap))
                events.append(self._update_exit(x, y))
                trap = None
        if self.mode is Mode.NAVIGATION_FUNCTION:
            if trap is not None:
                stalled = self._stall(x, y, trap)
                if self.status is State.STUCK:
                    return self._finish(State.STUCK, stalled)
                events.append(stalled)
            direction, clearance = self._escape_direction(x, y)
            release = None if self.exit is not None else \
                self._release_direction(x, y, distance, direction)
            if release is not None:
                direction = release
                events.append(self._release(x, y))
        if dynamic is not None:
            direction = self._bend(x, y, direction, dynamic)
        direction = self._damp_zigzag(direction)
        ahead = distance if self.mode is Mode.APF else self._target_distance(x, y, distance)
        step = self._safe_step(x, y, direction, min(self.config.step_length, ahead), clearance)
        self._previous_direction = direction
        return StepResult(step, self.status, '; '.join(e for e in events if e) or None)

    def _apf_direction(self, x: float, y: float, trap: Optional[str]) -> tuple:
        """
        Return (descent direction, clearance, trap) of the APF at (x, y) (the trap rule).

        A vanishing force is a trap at once; the direction is None in a trap.
        """
        gx, gy, clearance = self._kernel.apf_gradient(x, y)
        norm = math.hypot(gx, gy)
        if not norm > self.config.local_minimum_force_tolerance:
            trap = trap or f'the APF force vanished (|grad U| = {norm:.3g})'
        direction = None if trap is not None else (-gx / norm, -gy / norm)
        return direction, clearance, trap

    def _dynamic_gradient(self, x: float, y: float) -> Optional[tuple]:
        """Return grad U_dyn at (x, y) for the plan's velocity (max_speed along its step)."""
        previous = self._previous_direction or (0.0, 0.0)
        speed = self.config.max_speed
        return self._moving.gradient((x, y), self.goal, (speed * previous[0],
                                                         speed * previous[1]), self._gains)

    def _bend(self, x: float, y: float, direction: tuple, dynamic: tuple) -> tuple:
        """Return ``direction`` bent by grad U_dyn (the moving-obstacle rule)."""
        ax, ay, _ = self._kernel.apf_gradient(x, y)
        return bend(direction, dynamic, (ax, ay))

    def _stall(self, x: float, y: float, trap: str) -> str:
        """
        Raise k (up to k_max, then stuck) and kick across the descent (the stall rule).

        Returns the event text; at k_max the status becomes STUCK.
        """
        no_way = grid_rules.no_way(self._kernel) if self._grid else None
        if no_way is not None:
            self.status = State.STUCK  # the grid stall rule: no way to the goal at all
            return no_way
        if self.k >= self.config.navigation_k_max:
            self.status = State.STUCK
            return f'navigation function trapped at k = {self.k:g} (navigation.k_max): {trap}'
        self.k = min(2.0 * self.k, self.config.navigation_k_max)
        self._monitor.reset()
        if self._grid:  # the grid tie rule: a fixed side; k counts the stalls
            return grid_rules.tie_kick(self._kick, trap, self.k)
        self._kick.start(SADDLE_KICK_STEPS, self._kick_side(x, y))
        return f'navigation function stalled ({trap}): k raised to {self.k:g}'

    def _escape_direction(self, x: float, y: float) -> tuple:
        """Return (direction, clearance) of the navigation function's descent, kicked if due."""
        kernel = self._kernel if self.exit is None else self._exit.kernel
        ux, uy, clearance = kernel.navigation_descent(x, y, self.k)
        if self._grid and self._kick.steps > 0:  # the grid tie rule at a saddle
            ux, uy = grid_rules.saddle_descent(ux, uy, x, y, self._goal_x, self._goal_y)
        norm = max(math.hypot(ux, uy), TINY_NORM)
        return self._kick.apply((ux / norm, uy / norm)), clearance

    def _release(self, x: float, y: float) -> str:
        """Switch back to the APF (the release rule); return the event text."""
        self.mode = Mode.APF
        self.status = State.MOVING
        self._monitor = self._apf_monitor
        self._monitor.reset()
        return f'APF descends again at {point_text((x, y))}: back to the improved APF'

    def _progress(self, x: float, y: float, distance: float) -> float:
        """Return what the trap detector measures progress by (the grid progress rule)."""
        if self._grid and self.mode is Mode.NAVIGATION_FUNCTION:
            return grid_rules.progress(self._kernel, x, y)
        return self._target_distance(x, y, distance)

    def _target_distance(self, x: float, y: float, distance: float) -> float:
        """Return the distance to what the robot heads for: the pocket exit, else the goal."""
        return self._exit.target_distance(x, y, distance)

    def _update_exit(self, x: float, y: float) -> Optional[str]:
        """Head for the newest pocket exit, or keep the last one (the pocket-exit rule)."""
        if self._grid:
            return None
        return self._exit.update(x, y, self.world, self._gains, self._kernel,
                                 self.config.step_length, self._monitor)

    def _kick_side(self, x: float, y: float) -> float:
        """Return the side of the stall rule's kick (+1: left of the descent direction)."""
        kernel = self._kernel if self.exit is None else self._exit.kernel
        target = self.goal if self.exit is None else self.exit
        return self._kick.side(x, y, self.world, kernel, self.k, target)

    def _damp_zigzag(self, direction: tuple) -> tuple:
        """
        Step along the bisector when the direction reverses (the zig-zag rule).

        Fixed steps across a thin wall of the field (an obstacle's repulsion at large k, a
        narrow valley) alternate between two mirror directions; their bisector is the
        direction along the wall.  A plain back-and-forth (a minimum) has no bisector and
        is kept, for the trap detector to see.
        """
        previous = self._previous_direction
        if previous is None or direction[0] * previous[0] + direction[1] * previous[1] >= 0.0:
            return direction
        bx, by = direction[0] + previous[0], direction[1] + previous[1]
        norm = math.hypot(bx, by)
        return (bx / norm, by / norm) if norm > ZIGZAG_MIN_BISECTOR else direction

    def _enter_navigation_function(self, x: float, y: float, distance: float,
                                   trap: str) -> str:
        """Switch to the navigation function at a trap; return the event text."""
        self.mode = Mode.NAVIGATION_FUNCTION
        self.status = State.ESCAPING
        self.switches += 1
        self.switch_points.append((x, y))
        self._trap_distance = distance
        self._monitor = self._navigation_monitor
        self._monitor.reset()
        near_earlier_trap = any(
            math.hypot(x - px, y - py) < self.config.navigation_release_distance
            for px, py in self.switch_points[:-1])
        self._latched = (near_earlier_trap
                         or (self._grid and grid_rules.LATCH_FIRST_ESCAPE)
                         or self.switches >= self.config.navigation_max_switches)
        return (f'APF trap at {point_text((x, y))}: {trap}; escaping along the '
                f'navigation function (k = {self.k:g}, switch {self.switches})')

    def _release_direction(self, x: float, y: float, distance: float,
                           escape: tuple) -> Optional[tuple]:
        """Return the APF direction when the release rule allows the switch back, else None."""
        release_at = self._trap_distance - self.config.navigation_release_distance
        if self._latched or distance > release_at:
            return None
        gx, gy, _ = self._kernel.apf_gradient(x, y)
        norm = math.hypot(gx, gy)
        if not norm > self.config.local_minimum_force_tolerance:
            return None
        apf = (-gx / norm, -gy / norm)
        alignment = apf[0] * escape[0] + apf[1] * escape[1]
        return apf if alignment > self.config.navigation_release_alignment else None

    def _safe_step(self, x: float, y: float, direction: tuple, step: float,
                   clearance: float) -> np.ndarray:
        """
        Return the step (m) of length ``step`` along ``direction`` into free space.

        The safe step rule: halved up to MAX_STEP_HALVINGS times, else (in a grid world)
        the grid slide rule: the same along the surface, else no step.

        A point whose clearance exceeds the step cannot leave free space in one step, so
        only steps near a surface are checked.
        """
        length = step
        for _ in range(MAX_STEP_HALVINGS + 1):
            dx, dy = direction[0] * step, direction[1] * step
            if clearance > SAFE_MARGIN * step or self._kernel.clearance(x + dx, y + dy) > 0.0:
                return np.array([dx, dy])
            step *= 0.5
        slid = grid_rules.slide(self._kernel.clearance, x, y, direction) if self._grid \
            else None
        for _ in range(MAX_STEP_HALVINGS + 1 if slid is not None else 0):
            dx, dy = slid[0] * length, slid[1] * length
            if self._kernel.clearance(x + dx, y + dy) > 0.0:
                return np.array([dx, dy])
            length *= 0.5
        return np.zeros(2)

    def _finish(self, status: State, event: str) -> StepResult:
        """End the plan with ``status``; the velocity is zero from now on."""
        self.status = status
        return StepResult(np.zeros(2), status, event)
