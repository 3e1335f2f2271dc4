# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""plan_path: plan offline on the world of a ROS 2 params file (the node's core, no ROS)."""

from __future__ import annotations

import argparse
import json
import os
import sys
from typing import Optional, Sequence

from ..config.planner_config import check_parameters, PlannerConfig
from ..config.params_file import load_params_file, override
from ..config.table import ParameterError
from .planning import INVALID, plan, PlanResult

EXIT_REACHED, EXIT_STUCK, EXIT_INVALID = 0, 1, 2

EPILOG = """exit status:
  0  reached: the robot reached the goal within goal_tolerance
  1  stuck: the planner stopped short of the goal (trap, k_max or max_steps)
  2  invalid input, nothing planned: a params file that cannot be read (missing, a
     directory, not UTF-8, not YAML, not a params file) or that the node would refuse too
     (the message names the file and the key), a world, start or goal that is refused, no
     goal, a wrong command line, or an output path that cannot be written (--plot: no such
     directory, an extension matplotlib does not write, no matplotlib); also when writing
     the --plot file fails after the plan
  Each refusal is one line: "invalid: <reason>" (with --json, the object's message).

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
    parser.add_argument('--plot', metavar='OUT.png',
                        help='draw the world and the path; the format follows the extension '
                             '(png, svg, pdf, ...: those matplotlib writes)')
    return parser


def check_plot_path(path: str) -> None:
    """Raise ParameterError unless matplotlib can write ``path`` (directory and extension)."""
    def refuse(why: str):
        raise ParameterError(f'--plot {path}: {why}')

    try:
        from matplotlib.backend_bases import FigureCanvasBase
    except ImportError:
        refuse('drawing needs matplotlib, which is not installed')
    formats = sorted(FigureCanvasBase.get_supported_filetypes())
    extension = os.path.splitext(path)[1][1:].lower()
    if extension not in formats:
        refuse(f"{'unknown extension .' + extension if extension else 'no extension'}: "
               f"expected one of {', '.join(formats)}")
    directory = os.path.dirname(path) or os.curdir
    if not os.path.isdir(directory):
        refuse(f'no such directory {directory}')
    if os.path.isdir(path):
        refuse('is a directory')
    if not os.access(directory, os.W_OK):
        refuse(f'directory {directory} is not writable')


def load_config(params_files: Sequence[str], method: Optional[str] = None,
                assignments: Sequence[str] = ()) -> PlannerConfig:
    """
    Read and check the config of params files (later win) with the overrides.

    The whole set is checked as the node checks it (check_parameters: node-only values,
    rclpy's own parameters and QoS overrides too); raise ParameterError naming the key.
    """
    values: dict = {}
    for params_file in params_files:
        values.update(load_params_file(params_file))
    values = override(values, assignments)
    if method:
        values['method'] = method
    config, _ = check_parameters(values)
    return config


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
        if args.plot:
            check_plot_path(args.plot)
        config = load_config(args.params_files, args.method, args.param)
    except ParameterError as error:
        result, method = PlanResult(INVALID, message=str(error)), args.method or '?'
    else:
        result, method = plan(config), config.method
    try:
        print(json.dumps(result.to_json()) if args.json else summary(result, method), flush=True)
    except BrokenPipeError:  # piped into head: the reader has what it wanted
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
    if args.plot and result.status != INVALID:
        from .plotting import save_plan_figure
        try:
            save_plan_figure(args.plot, config.world(), {method: result},
                             config.influence_distance, config.start, config.goal,
                             f'{args.params_files[-1]}: {method} {result.status}')
        except (OSError, RuntimeError, ValueError) as error:
            print(f"invalid: --plot {args.plot}: {' '.join(str(error).split())}",
                  file=sys.stderr)
            return EXIT_INVALID
    return {'reached': EXIT_REACHED, 'stuck': EXIT_STUCK}.get(result.status, EXIT_INVALID)


if __name__ == '__main__':
    sys.exit(main())
