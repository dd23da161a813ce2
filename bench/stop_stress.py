"""Stop the whole system at random moments, many times: every node must
exit promptly on the first SIGINT or SIGTERM, and none be left behind.

    ./transport env -- python bench/stop_stress.py [--cycles 100] [--scenario open_room]
        [--seed 1] [--max-delay 12]

Each cycle starts ``./transport run SCENARIO`` (lock-step), waits a random
time of 0 to ``--max-delay`` s of wall time (planning, the robots
preparing, mid-transport or at the goal), then sends SIGINT or SIGTERM
(alternately) to it. The runner stops the nodes in order and names any
that took more than 2 s to stop, or that it had to SIGKILL. Per cycle: the
signal, when it was sent, how long the run took to end after it (stopping
the nodes, then measuring and drawing what it recorded), its exit
status, the nodes it named, and whether any of the run's processes was
still alive 2 s after it ended. Prints a markdown table of the failures
and a summary; exit 1 if any cycle failed. Run it on a loaded machine too
(e.g. beside a benchmark).
"""
from __future__ import annotations

import argparse
import os
import random
import re
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
SLOW = re.compile(r'(\S+) (took [0-9.]+ s to stop after SIGINT|did not stop within)')


def _alive(pids: set[int]) -> list[int]:
    out = []
    for pid in pids:
        try:
            os.kill(pid, 0)
            out.append(pid)
        except ProcessLookupError:
            pass
    return out


def _descendants(pid: int) -> set[int]:
    """Every process whose parent chain reaches ``pid`` (from /proc)."""
    parent: dict[int, int] = {}
    for entry in Path('/proc').iterdir():
        if entry.name.isdigit():
            try:
                fields = (entry / 'stat').read_text().rsplit(')', 1)[1].split()
                parent[int(entry.name)] = int(fields[1])
            except (OSError, IndexError, ValueError):
                continue
    found: set[int] = set()
    frontier = {pid}
    while frontier:
        frontier = {c for c, p in parent.items() if p in frontier} - found
        found |= frontier
    return found


def cycle(scenario: str, delay: float, sig: signal.Signals, out: Path) -> dict:
    runner = subprocess.Popen([str(REPO / 'transport'), 'run', scenario, '--out', str(out),
                               '--quiet'], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                              text=True)
    time.sleep(delay)
    seen = _descendants(runner.pid)
    sent = time.monotonic()
    if runner.poll() is None:
        runner.send_signal(sig)
    _, err = runner.communicate(timeout=120)
    took = time.monotonic() - sent
    time.sleep(2.0)
    return {'delay': delay, 'signal': sig.name, 'took': took, 'code': runner.returncode,
            'slow': [' '.join(m) for m in SLOW.findall(err)], 'left': _alive(seen)}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument('--cycles', type=int, default=100)
    parser.add_argument('--scenario', default='open_room')
    parser.add_argument('--seed', type=int, default=1)
    parser.add_argument('--max-delay', type=float, default=12.0, help='wall s')
    args = parser.parse_args(argv)
    rng = random.Random(args.seed)
    failures, took = [], []
    with tempfile.TemporaryDirectory() as tmp:
        for i in range(args.cycles):
            sig = signal.SIGINT if i % 2 == 0 else signal.SIGTERM
            r = cycle(args.scenario, rng.uniform(0.0, args.max_delay), sig, Path(tmp) / 'run')
            took.append(r['took'])
            if r['slow'] or r['left']:
                failures.append((i, r))
            print(f'cycle {i + 1}/{args.cycles}: {r["signal"]} at {r["delay"]:.1f} s, ended '
                  f'{r["took"]:.1f} s later, exit {r["code"]}'
                  + (f', slow: {r["slow"]}' if r['slow'] else '')
                  + (f', left alive: {r["left"]}' if r['left'] else ''), file=sys.stderr,
                  flush=True)
    print('| cycle | signal | sent at (s) | run ended after (s) | exit | nodes named '
          '| left alive |')
    print('|---|---|---|---|---|---|---|')
    for i, r in failures:
        print(f'| {i + 1} | {r["signal"]} | {r["delay"]:.1f} | {r["took"]:.1f} | {r["code"]} | '
              f'{"; ".join(r["slow"])} | {r["left"]} |')
    took.sort()
    print(f'\n{args.cycles} cycles, {len(failures)} with a node slow to stop or left alive; the '
          f'run ended {took[len(took) // 2]:.1f} s (median), {took[-1]:.1f} s (max) after the '
          'signal')
    return 1 if failures else 0


if __name__ == '__main__':
    sys.exit(main())
