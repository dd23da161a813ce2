"""A robot stopped mid-transport (SIGSTOP in real time), in the closed loop
of the robots' own agents on the MuJoCo model (transport_system/closed_loop.py):

    ./transport env -- python bench/freeze.py [--scenarios open_room pillar_room]
        [--at 2 3 4 5 6] [--duration 0.3] [--robot-param NAME=VALUE ...]

Robot k gets no state and sends nothing for ``duration`` s from each time in
``--at``; its last command is held for the simulator's command_timeout, then
its drives brake (the simulator node's watchdog). Each case runs with the
team brake (docs/method.md, "Team brake") and without it (mismatch_accel 0),
and prints a markdown table: outcome, invariance violations,
collisions, brakes (the other robots' and the stopped one's commands that
were not the law's), the peak internal force over the whole run and from
60 ms after the watchdog's brake on, when a teammate noticed (its first
team brake, ms after the watchdog's brake; how long depends on how hard
the stop decelerates the object) and the peak from then on.
``--robot-param`` (repeatable, as ``./transport run`` takes it) sets a
robot gain for every case, e.g. ``--robot-param governor_middle_cap=1.0``.
"""
from __future__ import annotations

import argparse
import itertools
import sys
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parent.parent
NOTICE = 0.06   # s after the drives' brake starts: the others have noticed by then
_PLAN: dict[str, tuple] = {}


def _one(args):
    name, at, robot, duration, team_brake, values = args
    from transport_common.scenario import load_scenario
    from transport_planner.decomposition import PlannerConfig, plan_scenario
    from transport_robot.controller import ControlGains
    from transport_system.closed_loop import COMMAND_TIMEOUT, Freeze, run
    if name not in _PLAN:
        s = load_scenario(REPO / 'config' / 'scenarios' / f'{name}.yaml')
        _PLAN[name] = (s, plan_scenario(s, PlannerConfig()).plan)
    s, plan = _PLAN[name]
    gains = ControlGains.from_parameters(
        values if team_brake else {**values, 'mismatch_accel': 0.0})
    freeze = Freeze(at, duration, robot)
    tr, _, _ = run(s, plan, 60.0, period=0.01, freeze=freeze, gains=gains, stop_at_goal=True)
    internal = np.array(tr.internal)
    t = np.array(tr.t)[:len(internal)]
    late = internal[t >= at + COMMAND_TIMEOUT + NOTICE]
    noticed = [s for s, k in tr.team_brakes if k != robot and s >= at]
    since = internal[t > noticed[0]] if noticed else internal[:0]
    return dict(name=name, at=at, robot=robot, team_brake=team_brake,
                goal=tr.goal_time, violations=len(tr.violations), collisions=tr.collisions,
                brakes=tr.brakes, peak=tr.max_internal_force,
                after=float(late.max()) if len(late) else 0.0,
                notice=noticed[0] - at - COMMAND_TIMEOUT if noticed else None,
                noticed=float(since.max()) if len(since) else None)


def _ms(seconds: float | None) -> str:
    return '-' if seconds is None else f'{seconds * 1000:.0f}'


def _newtons(force: float | None) -> str:
    return '-' if force is None else f'{force:.1f}'


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument('--scenarios', nargs='+', default=['open_room', 'pillar_room'])
    parser.add_argument('--at', nargs='+', type=float, default=[2.0, 3.0, 4.0, 5.0, 6.0],
                        help='times the robot is stopped, s simulated')
    parser.add_argument('--duration', type=float, default=0.3, help='how long, s')
    parser.add_argument('--workers', type=int, default=2)
    parser.add_argument('--robot-param', action='append', default=[], metavar='NAME=VALUE',
                        help='a robot gain for every case, as ./transport run takes it')
    args = parser.parse_args(argv)
    from transport_common.scenario import load_scenario
    from transport_system.run import robot_parameters
    values = robot_parameters(args)
    jobs = []
    for name in args.scenarios:
        n = load_scenario(REPO / 'config' / 'scenarios' / f'{name}.yaml').n_robots
        for at, robot, team in itertools.product(args.at, range(n), (True, False)):
            jobs.append((name, at, robot, args.duration, team, values))
    with ProcessPoolExecutor(args.workers) as pool:
        results = list(pool.map(_one, jobs))
    gains_text = f', {", ".join(args.robot_param)}' if args.robot_param else ''
    print(f'A robot stopped for {args.duration * 1000:g} ms (closed loop, 10 ms control'
          f'{gains_text})\n')
    print('| scenario | stopped at (s) | robot | team brake | outcome | invariance violations '
          '| collisions | brakes | peak internal force (N) '
          '| from 60 ms after its drives brake (N) | noticed after its drives brake (ms) '
          '| once noticed (N) |')
    print('|---|---|---|---|---|---|---|---|---|---|---|---|')
    for r in results:
        outcome = f'goal at {r["goal"]:.1f} s' if r['goal'] is not None else 'not reached'
        print(f'| {r["name"]} | {r["at"]:g} | {r["robot"]} | {"on" if r["team_brake"] else "off"} '
              f'| {outcome} | {r["violations"]} | {r["collisions"]} | {r["brakes"]} '
              f'| {r["peak"]:.1f} | {r["after"]:.1f} | {_ms(r["notice"])} '
              f'| {_newtons(r["noticed"])} |')
    for team in (True, False):
        rows = [r for r in results if r['team_brake'] is team]
        print(f'\nteam brake {"on" if team else "off"}: {sum(r["goal"] is not None for r in rows)}'
              f'/{len(rows)} reach the goal; peak {max(r["peak"] for r in rows):.1f} N; from 60 ms '
              f'after the drives brake, at most {max(r["after"] for r in rows):.1f} N, median '
              f'{float(np.median([r["after"] for r in rows])):.1f} N')
        seen = [r for r in rows if r['notice'] is not None]
        if seen:
            print(f'  noticed by a teammate in {len(seen)}/{len(rows)}: after '
                  f'{_ms(min(r["notice"] for r in seen))}-{_ms(max(r["notice"] for r in seen))} '
                  f'ms; once noticed at most {max(r["noticed"] for r in seen):.1f} N')
    return 0


if __name__ == '__main__':
    sys.exit(main())
