# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
plan_path: plan offline on the world of a ROS 2 params file (the node's core, no ROS).

With ``--map`` the world is a map_server map (YAML and image, world/map_file.py): the
workspace is the map (``start`` and ``goal`` in the map's frame, the params file's disks
ignored), planned on a grid (navigation.function grid or auto; sphere_world is refused).
"""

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
from ..world.grid_world import GridWorld
from ..world.map_file import load_map, MapFileError
from ..world.world import InvalidWorldError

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
  plan_path --map map.yaml -p robot_radius:=0.22 -p "start:=[-2.0, -0.5]" -p "goal:=[2.0, 0.5]"
"""


def build_parser() -> argparse.ArgumentParser:
    """Return the command-line parser."""
    parser = argparse.ArgumentParser(
        prog='plan_path', description=__doc__.splitlines()[0], epilog=EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument('--params-file', action='append', dest='params_files', default=[],
                        metavar='FILE', help='ROS 2 params file (apf_planner: ros__parameters: '
                                             '...); repeat it to layer files, later ones win; '
                                             'required without --map (with it the defaults)')
    parser.add_argument('--map', metavar='MAP.yaml',
                        help='plan on this map_server map (YAML + image): the workspace is the '
                             'map, start and goal in its frame')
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


def map_world(config: PlannerConfig, map_path: str) -> GridWorld:
    """Return the GridWorld of a map file; raise ParameterError if the config plans in disks."""
    if not config.uses_grid(has_map=True):
        raise ParameterError(f'navigation.function: {config.navigation_function} cannot plan '
                             f'on a map (--map {map_path}): use grid or auto')
    return config.grid_world(load_map(map_path))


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
    parser = build_parser()
    args = parser.parse_args(argv)
    if not args.params_files and not args.map:
        parser.error('the following arguments are required: --params-file (or --map)')
    world = None
    try:
        if args.plot:
            check_plot_path(args.plot)
        config = load_config(args.params_files, args.method, args.param)
        if args.map:
            world = map_world(config, args.map)
    except (ParameterError, MapFileError, InvalidWorldError) as error:
        result, method = PlanResult(INVALID, message=str(error)), args.method or '?'
    else:
        result, method = plan(config, world), config.method
    try:
        print(json.dumps(result.to_json()) if args.json else summary(result, method), flush=True)
    except BrokenPipeError:  # piped into head: the reader has what it wanted
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
    if args.plot and result.status != INVALID:
        from .plotting import save_plan_figure
        try:
            save_plan_figure(args.plot, world or config.world(), {method: result},
                             config.influence_distance, config.start, config.goal,
                             f'{args.map or args.params_files[-1]}: {method} {result.status}')
        except (OSError, RuntimeError, ValueError) as error:
            print(f"invalid: --plot {args.plot}: {' '.join(str(error).split())}",
                  file=sys.stderr)
            return EXIT_INVALID
    return {'reached': EXIT_REACHED, 'stuck': EXIT_STUCK}.get(result.status, EXIT_INVALID)


if __name__ == '__main__':
    sys.exit(main())
