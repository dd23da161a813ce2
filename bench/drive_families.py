"""Benchmark: every plan of the planner benchmark's families, driven.

    ./transport env -- python bench/drive_families.py [--held-out] [--families rooms hairpin ...]
        [--time-limit 300] [--skip LOG ...]
    ./transport env -- python bench/drive_families.py --merge LOG ...   # the table again

A plan is not done until it is driven. Each layout of bench/families.py that
has a path (the ``gaps`` family and every layout infeasible by construction
have nothing to drive) is planned with the defaults and driven to its goal
in the closed loop of the robots' own agents on the MuJoCo model
(transport_system/closed_loop.py, 10 ms control: lock-step ``./transport
run`` to within a step, without DDS), and measured as bench/aisles.py
measures its layouts, against the same bar: at the goal, no collision, no
state outside its cell, no stretch over 2 s below 5 cm/s outside the last
0.5 m, and on a floor layout (the MovingAI crops) a mean speed of at least
0.3 m/s; every layout's mean speed is reported. A layout the planner does not find
is reported with its answer. One JSON line per layout as it ends, then a
markdown table, the failures first, and the totals; exit 1 if any layout
missed the bar.
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

FAMILIES = ['rooms', 'hairpin', 'movingai', 'close', 'teams']
FLOORS = {'movingai', 'movingai_floor'}   # floor layouts: the mean speed is judged on them


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument('--families', nargs='+', default=FAMILIES, choices=FAMILIES)
    parser.add_argument('--held-out', action='store_true',
                        help="the families' held-out seeds (nothing was tuned on them)")
    parser.add_argument('--time-limit', type=float, default=300.0, help='s simulated a layout')
    parser.add_argument('--merge', nargs='+', metavar='LOG',
                        help="no runs: the table of earlier runs' JSON lines")
    parser.add_argument('--skip', nargs='+', metavar='LOG', default=[],
                        help="leave out the layouts these earlier runs' JSON lines measured "
                             '(to finish a run that was stopped)')
    args = parser.parse_args()
    from aisles import MIN_SPEED, closed_loop_scenario, failures, print_table
    from families import layouts

    from transport_common.scenario import scenario_from_dict
    if args.merge:
        rows = _rows(args.merge)
        return 0 if print_table(rows) == len(rows) else 1
    done = {r['name'] for r in _rows(args.skip)}
    rows = []
    for lay in layouts(args.families, args.held_out):
        if lay.infeasible_by_construction or lay.name in done:
            continue
        r = closed_loop_scenario(scenario_from_dict(lay.scenario), {}, args.time_limit)
        r['name'], r['family'] = lay.name, lay.kind
        r['failed'] = failures(r, MIN_SPEED if lay.kind in FLOORS else 0.0)
        rows.append(r)
        print(json.dumps(r), flush=True)
    good = print_table(rows)
    for family in args.families:
        mine = [r for r in rows if r['family'] == family]
        met = sum(not r['failed'] for r in mine)
        print(f'  {family}: {met} of {len(mine)}')
    return 0 if good == len(rows) else 1


def _rows(logs: list[str]) -> list[dict]:
    """The JSON lines of earlier runs (other lines skipped)."""
    return [json.loads(line) for log in logs for line in Path(log).read_text().splitlines()
            if line.startswith('{')]


if __name__ == '__main__':
    sys.exit(main())
