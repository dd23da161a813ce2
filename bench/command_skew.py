"""How a run's internal force goes with the timing of the commands the
simulator applied (docs/robustness.md, "Real time"):

    ./transport env -- python bench/command_skew.py RUN_DIR [SCENARIO.yaml] [--command-delay S]

RUN_DIR is an output directory of ``./transport run`` (run.mcap; the
scenario defaults to the one its metrics.json names among the shipped ones).
At every recorded 1 ms state it finds, per robot, the command in force (the
newest that had taken effect: a command answering the state of time s
takes effect at s + the run's ``--command-delay``, default the simulator's,
or on arrival when that is later) and the state that command answered
(its stamp), and prints two markdown tables of the internal force (median,
99th percentile, max) over the states grouped by how far apart the two
robots' answered states are (the skew) and by how old the older of them
is. In lock-step every command answers the state just published, so both
are 0-10 ms; in real time they spread.
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parent.parent
SKEW_BINS = (0.0, 0.005, 0.015, 0.035, np.inf)    # s
AGE_BINS = (0.0, 0.015, 0.035, 0.06, np.inf)      # s
SETTLE = 0.5     # s at the start left out (the first commands are on their way)


def answered_stamps(t: np.ndarray, commands: np.ndarray, delay: float = 0.0) -> np.ndarray:
    """(n,) the stamp of the state the command in force at each time ``t``
    answered (s; -inf before the first): ``commands`` (m, 2) are (arrival
    simulated time, answered stamp), as the recording keeps them; each
    takes effect ``delay`` s after its stamp, or on arrival if later."""
    effect = np.maximum(commands[:, 0], commands[:, 1] + delay)
    order = np.argsort(effect, kind='stable')
    arrival, stamp = effect[order], commands[order, 1]
    newest = np.maximum.accumulate(stamp)     # a late, older command never replaces a newer
    idx = np.searchsorted(arrival, t, side='right') - 1
    return np.where(idx >= 0, newest[np.maximum(idx, 0)], -np.inf)


def _table(title: str, key: np.ndarray, bins, force: np.ndarray) -> None:
    print(f'| {title} [ms] | share of states | internal force median [N] | p99 [N] | max [N] |')
    print('|---|---|---|---|---|')
    for lo, hi in zip(bins, bins[1:]):
        m = (key >= lo) & (key < hi)
        if not m.any():
            continue
        upper = f'{hi * 1000:.0f}' if np.isfinite(hi) else ''
        print(f'| {lo * 1000:.0f}-{upper} | {100 * m.mean():.1f} % | {np.median(force[m]):.2f} | '
              f'{np.percentile(force[m], 99):.2f} | {force[m].max():.2f} |')
    print()


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument('run_dir')
    parser.add_argument('scenario', nargs='?', help='the run\'s scenario file '
                        '(default: config/scenarios/<metrics.json scenario>.yaml)')
    parser.add_argument('--command-delay', type=float, default=None, metavar='S',
                        help='the run\'s --command-delay (default: the simulator\'s default)')
    args = parser.parse_args(argv)
    from transport_common.parameters import node_defaults
    from transport_common.scenario import load_scenario
    from transport_system.metrics import internal_forces
    from transport_system.recording import read_recording
    out = Path(args.run_dir)
    name = json.loads((out / 'metrics.json').read_text())['scenario']
    scenario = load_scenario(Path(args.scenario) if args.scenario else
                             REPO / 'config' / 'scenarios' / f'{name}.yaml')
    rec = read_recording(out / 'run.mcap', scenario.n_robots)
    force = internal_forces(rec).max(axis=1)
    delay = node_defaults('sim')['command_delay'] if args.command_delay is None \
        else args.command_delay
    stamps = np.array([answered_stamps(rec.t, c, delay) for c in rec.commands])
    keep = (rec.t > SETTLE) & np.all(np.isfinite(stamps), axis=0)
    skew = stamps.max(axis=0) - stamps.min(axis=0)
    age = rec.t - stamps.min(axis=0)
    print(f'{out}: {keep.sum()} states of {scenario.name}, peak internal force '
          f'{force[keep].max():.2f} N\n')
    _table('skew of the answered states', skew[keep], SKEW_BINS, force[keep])
    _table('age of the older answered state', age[keep], AGE_BINS, force[keep])
    return 0


if __name__ == '__main__':
    sys.exit(main())
