"""Benchmark: this planner against OMPL's RRTConnect on generated warehouses.

    ./transport env -- python bench/warehouses.py [--seeds 0-35] [--limit 60] [--out DIR]

The layouts come from bench/layouts.py (seeded: serpentine aisles, a grid of
shelf blocks, an L-shaped hall with a doorway; the warehouse, three- and
four-robot teams; about a third infeasible by construction). Every layout is
planned by both planners, each in a fresh process (peak RSS per run), one
after the other so that they never share the two cores. This planner runs
with its default work limits and a wall-clock limit of ``--limit`` s;
OMPL with a time limit of ``--limit`` s (it cannot prove infeasibility, so
on infeasible layouts it always runs out of time).

Prints one line per run, then the table of docs/benchmarks.md: per planner
the share of layouts answered (found, or proved infeasible) within the
limit, the median and worst time, peak RSS, and this planner's median time
as a ratio to OMPL's on the layouts both solved. A layout where OMPL finds a
path and this planner says infeasible is reported as a BUG (and fails the
run with exit code 1). ``--out DIR`` also writes each layout's YAML there.
"""
from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from layouts import layout  # noqa: E402

HERE = Path(__file__).resolve().parent


def run(planner: str, path: Path, limit: float) -> dict:
    cmd = [sys.executable, str(HERE / 'planner_vs_ompl.py'), '--one', planner, str(path),
           '--ompl-time', str(limit), '--ours-time', str(limit)]
    out = subprocess.run(cmd, capture_output=True, text=True)
    line = [ln for ln in out.stdout.splitlines() if ln.startswith('{')]
    if not line:
        return {'status': 'error', 'seconds': float('nan'), 'valid': False, 'max_rss_mb': 0.0,
                'reason': out.stderr[-300:]}
    return json.loads(line[-1])


def seeds(text: str) -> list[int]:
    out = []
    for part in text.split(','):
        a, _, b = part.partition('-')
        out += list(range(int(a), int(b or a) + 1))
    return out


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument('--seeds', default='0-35', help='layout seeds, e.g. 0-35 or 1,4,7')
    parser.add_argument('--limit', type=float, default=60.0, help='time limit per run, s')
    parser.add_argument('--planners', default='ours,ompl')
    parser.add_argument('--out', help='directory to keep the layouts in')
    parser.add_argument('--merge', nargs='+', metavar='LOG',
                        help='no runs: the table of the JSON lines of earlier runs\' output '
                             '(one planner each, e.g. ours and OMPL run separately)')
    args = parser.parse_args()
    planners = args.planners.split(',')
    if args.merge:
        rows = merged_rows(args.merge)
        return report(rows, planners, args.limit)
    directory = Path(args.out or tempfile.mkdtemp(prefix='warehouses-'))
    directory.mkdir(parents=True, exist_ok=True)
    rows = []
    for seed in seeds(args.seeds):
        lay = layout(seed)
        path = lay.write(directory)
        row = {'layout': lay.name,
               'infeasible_by_construction': bool(lay.infeasible_by_construction)}
        for planner in planners:
            row[planner] = run(planner, path, args.limit)
        rows.append(row)
        print(json.dumps(row), flush=True)
    return report(rows, planners, args.limit)


def merged_rows(paths: list[str]) -> list[dict]:
    """Rows by layout from the JSON lines of several runs (later ones win)."""
    by_layout: dict[str, dict] = {}
    for path in paths:
        for line in Path(path).read_text().splitlines():
            if line.startswith('{'):
                row = json.loads(line)
                by_layout.setdefault(row['layout'], {}).update(row)
    return [by_layout[k] for k in sorted(by_layout)]


def report(rows: list[dict], planners: list[str], limit: float) -> int:
    """Print the per-layout and the summary tables; 1 on a bug, else 0."""
    print()
    print('| layout | by construction | this planner | [s] | OMPL | [s] |')
    print('|---|---|---|---|---|---|')
    for r in rows:
        o, m = r.get('ours', {}), r.get('ompl', {})
        print(f'| {r["layout"]} | {"infeasible" if r["infeasible_by_construction"] else "-"} | '
              f'{o.get("status", "")} | {o.get("seconds", float("nan")):.2f} | '
              f'{m.get("status", "")} | {m.get("seconds", float("nan")):.2f} |')
    bugs = [r['layout'] for r in rows if 'ompl' in r and 'ours' in r
            and r['ompl']['status'] == 'found' and r['ompl']['valid']
            and r['ours']['status'] == 'infeasible']
    bugs += [r['layout'] for r in rows if 'ours' in r and r['ours']['status'] == 'found'
             and not r['ours']['valid']]
    print()
    print(f'{len(rows)} layouts ({sum(r["infeasible_by_construction"] for r in rows)} '
          f'infeasible by construction), limit {limit:g} s')
    print()
    print('| planner | answered within the limit | found | proved infeasible | '
          'median time [s] | worst time [s] | peak RSS [MB] |')
    print('|---|---|---|---|---|---|---|')
    for planner in planners:
        res = [r[planner] for r in rows]
        answered = [x for x in res if x['status'] in ('found', 'infeasible') and x['valid']
                    and x['seconds'] <= limit]
        times = [x['seconds'] for x in res]
        label = 'this planner' if planner == 'ours' else 'OMPL RRTConnect'
        print(f'| {label} | {len(answered)}/{len(res)} ({100 * len(answered) / len(res):.0f} %) | '
              f'{sum(x["status"] == "found" for x in res)} | '
              f'{sum(x["status"] == "infeasible" for x in res)} | '
              f'{statistics.median(times):.2f} | {max(times):.2f} | '
              f'{max(x["max_rss_mb"] for x in res):.0f} |')
    if set(planners) >= {'ours', 'ompl'}:
        both = [r for r in rows
                if r['ours']['status'] == 'found' and r['ompl']['status'] == 'found']
        if both:
            ours = statistics.median(r['ours']['seconds'] for r in both)
            ompl = statistics.median(r['ompl']['seconds'] for r in both)
            print(f'\nfeasible layouts both solved: {len(both)}; median time this planner '
                  f'{ours:.2f} s, OMPL {ompl:.2f} s: ratio {ours / ompl:.2f}x')
    if bugs:
        print(f'\nBUG: {bugs}')
        return 1
    return 0


if __name__ == '__main__':
    sys.exit(main())
