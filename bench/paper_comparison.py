"""Compare a warehouse run with the paper's Section 6 (Table 1).

    ./transport run config/scenarios/warehouse.yaml --out out/demo   # or ./transport demo
    ./transport env -- python bench/paper_comparison.py out/demo

Prints a markdown table: number of cells, the orientation and joint ranges
the cells span and the run traversed, and the time to the goal. The paper's
figures are from its Table 1 (30 cells); its text gives no time to goal.
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

from transport_common.plan import read_plan
from transport_system.plots import lifted_orientation
from transport_system.recording import read_recording

# Paper Table 1: 30 cells; the span of the cells' bounds.
PAPER = {'cells': 30, 'theta': (1.470, 4.762), 'q11': (-1.687, 0.985), 'q21': (-1.870, 0.985)}


def _span(intervals) -> tuple[float, float]:
    return min(lo for lo, _ in intervals), max(hi for _, hi in intervals)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument('run_dir', type=Path, help='the --out directory of a warehouse run')
    args = parser.parse_args(argv)
    metrics = json.loads((args.run_dir / 'metrics.json').read_text())
    plan = read_plan(args.run_dir / 'plan.json')
    rec = read_recording(args.run_dir / 'run.mcap', metrics['robots'])
    stop = int(np.searchsorted(rec.t, metrics['sim_time'], side='right'))
    theta = lifted_orientation(rec, plan)[:stop]
    q = [rec.joints[k][:stop, 3] for k in range(2)]
    cell_theta = _span([c.theta for c in plan.cells])
    cell_q = [_span([c.joints[k][0] for c in plan.cells]) for k in range(2)]

    def fmt(iv):
        return f'[{iv[0]:.3f}, {iv[1]:.3f}]'
    rows = [
        ('cells', str(PAPER['cells']), str(len(plan.cells)), ''),
        ('orientation span of the cells (rad)', fmt(PAPER['theta']), fmt(cell_theta), ''),
        ('orientation traversed (rad)', '1.57 to 4.663 (start, goal)',
         f'{theta[0]:.3f} to {theta[-1]:.3f}, range {fmt((theta.min(), theta.max()))}', ''),
        ('q_1,1 span of the cells (rad)', fmt(PAPER['q11']), fmt(cell_q[0]),
         f'traversed {fmt((q[0].min(), q[0].max()))}'),
        ('q_2,1 span of the cells (rad)', fmt(PAPER['q21']), fmt(cell_q[1]),
         f'traversed {fmt((q[1].min(), q[1].max()))}'),
        ('time to goal (s, simulated)', 'not in the text', f'{metrics["sim_time"]:.2f}', ''),
        ('collisions / invariance violations', '0 / 0 (claimed)',
         f'{metrics["collisions"]} / {metrics["invariance_violations"]}', ''),
    ]
    print('| quantity | paper (Table 1, Section 6) | this run | note |')
    print('|---|---|---|---|')
    for r in rows:
        print('| ' + ' | '.join(r) + ' |')
    return 0


if __name__ == '__main__':
    sys.exit(main())
