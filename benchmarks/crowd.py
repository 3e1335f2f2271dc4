# Copyright 2026 The apf_planner authors
# SPDX-License-Identifier: Apache-2.0
"""
CrowdNav's crowd-navigation benchmark: a robot policy among 5 ORCA humans, 500 test cases.

    python -m benchmarks.crowd --policy orca --scenario circle --cases 500
    python -m benchmarks.crowd --policy orca --scenario circle square --variants [--jobs 2]

Each case is CrowdNav's test case i (seed 1000 + i, i from --first) of circle or square
crossing, run by apf_planner/crowd.py with CrowdNav's rules (the robot invisible to the
humans, dt 0.25 s, time limit 25 s, timeout once t >= 24 s, success within 0.3 m of the
goal, collision by the closest distance along a step).  Prints, per scenario, the rates of
success, collision and timeout and the mean time of the successes, with the published
figure where there is one (Chen et al., ICRA 2019, Table I, invisible robot, circle
crossing) and the difference in binomial standard errors sqrt(p (1 - p) / n) of the
published rate.  Writes the table (markdown) to --out, default
benchmarks/results/crowd_<policy>.md.

--variants adds the same policy under rules that the definition leaves open, to show how
much each one moves the figures: the collision check with the humans' new velocities
instead of their previous ones ('exact'), no timeout margin (timeout once t >= 25 s), the
next 500 seeds (cases 500-999), the robot visible to the humans.
"""

from __future__ import annotations

import argparse
from dataclasses import dataclass, replace
import math
import multiprocessing
import os
import sys
import time
from typing import Dict, List, Optional, Sequence, Tuple

from apf_planner.sim import crowd
from apf_planner.sim.crowd_policy import ApfCrowdPolicy

POLICIES = {'orca': crowd.OrcaRobotPolicy, 'straight': crowd.StraightLinePolicy,
            'apf': ApfCrowdPolicy}
# Chen et al. 2019 ("Crowd-Robot Interaction"), Table I, invisible robot, circle crossing:
# (success rate, collision rate, navigation time in s).
PUBLISHED = {('orca', 'circle'): (0.43, 0.57, 10.86)}
LEGEND = ('Test case i: CrowdNav seed 1000 + i; 5 ORCA humans, robot invisible to them '
          'unless said; rates over the cases; mean success time over the successes.  '
          'Published: Chen et al., ICRA 2019, Table I (invisible robot, circle crossing); '
          '(z SE): our success rate minus the published one in binomial standard errors '
          'sqrt(p (1 - p) / n) of the published rate (0.022 at p = 0.43, n = 500).')
RESULTS = os.path.join(os.path.dirname(os.path.abspath(__file__)), 'results')


@dataclass(frozen=True)
class Run:
    """One row of the table: a scenario, a range of cases and the simulation rules."""

    label: str
    scenario: str
    first: int
    cases: int
    config: crowd.SimConfig


def _episode(job: Tuple[str, str, int, crowd.SimConfig]) -> crowd.EpisodeResult:
    policy, scenario, case, config = job
    return crowd.run_episode(crowd.crowdnav_case(scenario, case), POLICIES[policy](), config)


def run(policy: str, spec: Run, jobs: int) -> Tuple[crowd.Metrics, float, list]:
    """Return the metrics of one row, its wall time in s and its failures (case, status)."""
    work = [(policy, spec.scenario, i, spec.config)
            for i in range(spec.first, spec.first + spec.cases)]
    start = time.perf_counter()
    if jobs > 1:
        with multiprocessing.Pool(jobs) as pool:
            results = pool.map(_episode, work, chunksize=8)
    else:
        results = [_episode(w) for w in work]
    failures = [(case, r.status) for (_, _, case, _), r in zip(work, results)
                if r.status != crowd.SUCCESS]
    return (crowd.summarize(results, spec.config.time_limit), time.perf_counter() - start,
            failures)


def runs(scenarios: Sequence[str], first: int, cases: int, config: crowd.SimConfig,
         variants: bool) -> List[Run]:
    """Return the rows: CrowdNav's rules per scenario, then the variants if asked."""
    rows = []
    for s in scenarios:
        rows.append(Run('CrowdNav rules', s, first, cases, config))
        if variants:
            rows += [Run("collision check 'exact'", s, first, cases,
                         replace(config, collision_check='exact')),
                     Run('timeout at 25 s (no margin)', s, first, cases,
                         replace(config, timeout_margin=0.0)),
                     Run(f'next seeds (cases {first + cases}-{first + 2 * cases - 1})', s,
                         first + cases, cases, config),
                     Run('robot visible to humans', s, first, cases,
                         replace(config, robot_visible=True))]
    return rows


def _published(policy: str, spec: Run, m: crowd.Metrics) -> str:
    ref = PUBLISHED.get((policy, spec.scenario))
    if ref is None:
        return 'none published'
    if spec.config.robot_visible:
        return 'n/a (published: invisible robot)'
    se = math.sqrt(ref[0] * (1.0 - ref[0]) / m.cases)
    z = (m.success_rate - ref[0]) / se
    return f'{ref[0]:.2f} / {ref[1]:.2f} / {ref[2]:.2f} ({z:+.1f} SE)'


def table(policy: str, rows: Sequence[Tuple[Run, crowd.Metrics, float]]) -> str:
    """Return the markdown table of the rows."""
    lines = ['| scenario | rules | cases | success | collision | timeout | mean success time (s)'
             ' | published success / collision / time | wall time (s) | failures (case: kind) |',
             '|---|---|---|---|---|---|---|---|---|---|']
    for spec, m, wall, failures in rows:
        lines.append(f'| {spec.scenario} | {spec.label} | {spec.first}-'
                     f'{spec.first + spec.cases - 1} | {m.success_rate:.3f} | '
                     f'{m.collision_rate:.3f} | {m.timeout_rate:.3f} | '
                     f'{m.mean_success_time:.2f} | {_published(policy, spec, m)} | '
                     f'{wall:.0f} | '
                     + (', '.join(f'{case}: {status}' for case, status in failures) or 'none')
                     + ' |')
    return '\n'.join(lines)


def parse(argv: Optional[Sequence[str]] = None) -> argparse.Namespace:
    """Parse the command line."""
    p = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    p.add_argument('--policy', choices=sorted(POLICIES), default='orca')
    p.add_argument('--scenario', nargs='+', choices=sorted(crowd.SCENARIOS),
                   default=['circle'])
    p.add_argument('--cases', type=int, default=500)
    p.add_argument('--first', type=int, default=0, help='first test case (seed 1000 + it)')
    p.add_argument('--collision-check', choices=crowd.COLLISION_CHECKS, default='crowdnav')
    p.add_argument('--variants', action='store_true', help='add the sensitivity rows')
    p.add_argument('--jobs', type=int, default=1)
    p.add_argument('--out', default=None,
                   help='markdown file (default benchmarks/results/crowd_<policy>.md; '
                   "'-' for none)")
    return p.parse_args(argv)


def main(argv: Optional[Sequence[str]] = None) -> Dict[str, crowd.Metrics]:
    """Run the benchmark, print the table, write it, return the metrics by row label."""
    args = parse(argv)
    config = crowd.SimConfig(collision_check=args.collision_check)
    rows = []
    for spec in runs(args.scenario, args.first, args.cases, config, args.variants):
        m, wall, failures = run(args.policy, spec, args.jobs)
        rows.append((spec, m, wall, failures))
        print(f'{args.policy} {spec.scenario} [{spec.label}]: success {m.success_rate:.3f}, '
              f'collision {m.collision_rate:.3f}, timeout {m.timeout_rate:.3f}, '
              f'mean success time {m.mean_success_time:.2f} s ({wall:.0f} s)', flush=True)
    text = table(args.policy, rows)
    print(text)
    out = args.out or os.path.join(RESULTS, f'crowd_{args.policy}.md')
    if out != '-':
        command = 'python -m benchmarks.crowd ' + ' '.join(
            sys.argv[1:] if argv is None else argv)
        with open(out, 'w', encoding='utf-8') as f:
            f.write(f'# CrowdNav benchmark, policy {args.policy} (`{command}`)\n\n'
                    f'{text}\n\n{LEGEND}\n')
    return {f'{spec.scenario}: {spec.label}': m for spec, m, _, _ in rows}


if __name__ == '__main__':
    main()
