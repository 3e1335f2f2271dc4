# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""plan_path: plan offline on the world of a ROS 2 params file (the node's core, no ROS)."""

from __future__ import annotations

import argparse
import json
import sys
from typing import Optional, Sequence

import yaml

from .parameters import load_params_file, override, ParameterError, PlannerConfig
from .planning import INVALID, plan, PlanResult

EXIT_REACHED, EXIT_STUCK, EXIT_INVALID = 0, 1, 2

EPILOG = """exit status:
  0  reached: the robot reached the goal within goal_tolerance
  1  stuck: the planner stopped short of the goal (trap, k_max or max_steps)
  2  invalid: the params file or the world is refused (the message names the key or item)

example:
  plan_path --params-file config/paper_local_minimum.yaml --method improved --json
"""


def build_parser() -> argparse.ArgumentParser:
    """Return the command-line parser."""
    parser = argparse.ArgumentParser(
        prog='plan_path', description=__doc__.splitlines()[0], epilog=EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument('--params-file', required=True, action='append', dest='params_files',
                        metavar='FILE', help='ROS 2 params file (apf_planner: ros__parameters: '
                                             '...); repeat it to layer files, later ones win')
    parser.add_argument('--method', choices=('traditional', 'improved', 'hybrid'),
                        help='override the method parameter')
    parser.add_argument('-p', '--param', action='append', default=[], metavar='NAME:=VALUE',
                        help='override one parameter, as ros2 run -p (YAML-typed)')
    parser.add_argument('--json', action='store_true',
                        help='print one JSON object: status, steps, path_length, final, '
                             'switches, k, path')
    parser.add_argument('--plot', metavar='OUT.png', help='draw the world and the path')
    return parser


def load_config(params_files: Sequence[str], method: Optional[str] = None,
                assignments: Sequence[str] = ()) -> PlannerConfig:
    """Read and check the config of params files (later win) with the overrides."""
    values: dict = {}
    for params_file in params_files:
        values.update(load_params_file(params_file))
    values = override(values, assignments)
    if method:
        values['method'] = method
    return PlannerConfig.from_parameters(values)


def summary(result: PlanResult, method: str) -> str:
    """Return the human-readable summary of a plan."""
    if result.status == INVALID:
        return f'invalid: {result.message}'
    lines = [f'{method}: {result.status} after {result.steps} steps, path length '
             f'{result.path_length:.3f} m, final ({result.final[0]:.3f}, {result.final[1]:.3f})',
             f'switches to the navigation function: {result.switches}, k = {result.k:g}']
    lines += [f'  {event}' for event in result.events]
    return '\n'.join(lines)


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Run plan_path; return the exit status (0 only when the goal is reached)."""
    args = build_parser().parse_args(argv)
    try:
        config = load_config(args.params_files, args.method, args.param)
    except (OSError, ParameterError, yaml.YAMLError) as error:
        result, method = PlanResult(INVALID, message=str(error)), args.method or '?'
    else:
        result, method = plan(config), config.method
    if args.json:
        print(json.dumps(result.to_json()))
    else:
        print(summary(result, method))
    if args.plot and result.status != INVALID:
        from .plotting import save_plan_figure
        save_plan_figure(args.plot, config.world(), {method: result},
                         config.influence_distance, config.start, config.goal,
                         f'{args.params_files[-1]}: {method} {result.status}')
    return {'reached': EXIT_REACHED, 'stuck': EXIT_STUCK}.get(result.status, EXIT_INVALID)


if __name__ == '__main__':
    sys.exit(main())
