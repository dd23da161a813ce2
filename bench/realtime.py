"""Real-time mode, repeated: the whole system (`./transport run --mode
realtime`, real nodes over DDS, 100 Hz) on the shipped scenarios.

    ./transport env -- python bench/realtime.py [--runs 5] [--scenarios warehouse open_room]
        [--robot-param NAME=VALUE ...] [--command-delay S]

Runs one after the other (they must have the machine to themselves; run
nothing else meanwhile) and prints a markdown table: per run the outcome,
collisions, states outside their cell, the achieved control rate and the
state ages the robots acted on (metrics.json's control_rate and state_age),
the peak internal force, simulated and wall time. A run that fails
(not at the goal, a collision or a state outside its cell) or whose peak
internal force is over ``--force-bar`` (default 5 N) is copied whole into
``--keep`` (default bench/results/realtime_failures/) to be diagnosed
(bench/command_skew.py on it), and the exit code is 1.
``--robot-param`` (repeatable) is passed to every run, as ``./transport run``
takes it (e.g. ``--robot-param funnel_accel=3``); ``--command-delay`` too
(0: each command takes effect when it arrives, the law before commands
were computed for a common instant).
"""
from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path


def _run(scenario: str, out: Path, robot_params: list[str], delay: float | None) -> dict:
    subprocess.run([sys.executable, '-m', 'transport_system.run', scenario, '--out', str(out),
                    '--mode', 'realtime', '--time-limit', '300', '--quiet']
                   + [a for p in robot_params for a in ('--robot-param', p)]
                   + ([] if delay is None else ['--command-delay', str(delay)]),
                   env=dict(os.environ, PYTHONUNBUFFERED='1'), capture_output=True, text=True)
    return json.loads((out / 'metrics.json').read_text())


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument('--runs', type=int, default=5)
    parser.add_argument('--scenarios', nargs='+', default=['warehouse', 'open_room'])
    parser.add_argument('--keep', default='bench/results/realtime_failures',
                        help='where a run that fails is copied whole (recording, logs, metrics)')
    parser.add_argument('--force-bar', type=float, default=5.0, metavar='N',
                        help='a run whose peak internal force is over this is kept too')
    parser.add_argument('--robot-param', action='append', default=[], metavar='NAME=VALUE',
                        help='a robot parameter for every run, as ./transport run takes it')
    parser.add_argument('--command-delay', type=float, default=None, metavar='S',
                        help='as ./transport run takes it (default: the simulator\'s own)')
    args = parser.parse_args(argv)
    print('| scenario | run | outcome | collisions | invariance violations | control rate (Hz) '
          '| state age median / p99 / max (ms) | peak internal force (N) | sim time (s) '
          '| wall time (s) |')
    print('|---|---|---|---|---|---|---|---|---|---|')
    bad = 0
    keep = Path(args.keep)
    with tempfile.TemporaryDirectory() as tmp:
        for scenario in args.scenarios:
            for i in range(args.runs):
                out = Path(tmp) / f'{scenario}_{i}'
                m = _run(scenario, out, args.robot_param, args.command_delay)
                age = m.get('state_age', {})
                ages = ' / '.join(f'{1000 * age.get(k, float("nan")):.0f}'
                                  for k in ('median', 'p99', 'max'))
                print(f'| {scenario} | {i + 1} | {m["outcome"]} | {m["collisions"]} | '
                      f'{m["invariance_violations"]} | {m["control_rate"]:.1f} | {ages} | '
                      f'{m["max_internal_force"]:.1f} | {m["sim_time"]:.1f} | '
                      f'{m["wall_time"]:.0f} |', flush=True)
                # The outcome too: a run can reach the goal and still end stalled.
                failed = not (m['reached_goal'] and m['outcome'] == 'goal'
                              and m['collisions'] == 0 and m['invariance_violations'] == 0
                              and m['max_internal_force'] <= args.force_bar)
                if failed:   # its recording and logs, to find out why
                    kept = keep / out.name
                    shutil.rmtree(kept, ignore_errors=True)
                    shutil.copytree(out, kept)
                    print(f'(run kept in {kept})', file=sys.stderr, flush=True)
                bad += failed
    return 1 if bad else 0


if __name__ == '__main__':
    sys.exit(main())
