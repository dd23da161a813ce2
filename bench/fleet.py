"""Benchmark: several teams on one floor against the same teams one after another.

    ./transport env -- python bench/fleet.py [FLEET.yaml ...] [--duration 120] [--figures DIR]

Each fleet (default: config/fleets/*.yaml) is planned team by team with the
defaults, each plan cut into lanes (transport_fleet/lanes.py), and run in
closed loop with the traffic rule between the teams
(transport_system/fleet_loop.py: every team's agents on the MuJoCo model,
10 ms control, lock-step), then each team alone on the same floor. Printed
per team: its arrival together and alone (s of simulated time), the time
it waited for reservations and for whom, its cells and ready messages;
per fleet: the last arrival against the sum of the solo times (the teams
one after another), collisions (between teams and with the floor), states
outside their cells, the least distance between two teams and the
reservation messages. Exit 1 if a team missed its goal or anything
touched.
"""
from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent


def measure_fleet(fleet, duration: float, figures: Path | None = None) -> bool:
    """Plan, run together and alone, print the fleet's table (and draw its
    run into ``figures``/NAME.png); whether every team arrived with nothing
    touched and every state in its cell."""
    from transport_fleet.lanes import lane_plan
    from transport_planner.decomposition import PlannerConfig, plan_scenario
    from transport_system.fleet_loop import run_fleet, solo_times

    plans = []
    for team in fleet.teams:
        plan = plan_scenario(team, PlannerConfig()).plan
        if plan.status != 'found':
            print(f'{fleet.name}: team {team.name} not planned ({plan.status}: {plan.reason})')
            return False
        plans.append(lane_plan(plan, team.start_object, team.goal_object))
    trace = run_fleet(fleet, plans, duration)
    if figures is not None:
        from transport_system.fleet_figure import draw_fleet
        from transport_system.fleet_loop import fleet_traffic
        figures.mkdir(parents=True, exist_ok=True)
        draw_fleet(fleet, fleet_traffic(fleet, plans), trace, figures / f'{fleet.name}.png')
    alone = solo_times(fleet, plans, duration)
    print(f'\n### {fleet.name} ({len(fleet.teams)} teams)\n')
    print('| team | at the goal together [s] | alone [s] | waited [s] | waited for | '
          'cells | ready messages | states outside their cell |')
    print('|---|---|---|---|---|---|---|---|')
    for tt, solo in zip(trace.teams, alone):
        waited = ', '.join(f'{k} {v:.2f} s' for k, v in tt.waited_for.items()) or '-'
        print(f'| {tt.name} | {_s(tt.goal_time)} | {_s(solo)} | {tt.waiting:.2f} | '
              f'{waited} | {tt.cells} | {tt.ready_messages} | {len(tt.violations)} |')
    last = max((t.goal_time or float('inf')) for t in trace.teams)
    total = sum(s or float('inf') for s in alone)
    print(f'\nlast arrival {_s(last)} s against {_s(total)} s one after another '
          f'({_ratio(last, total)}); collisions {trace.collisions} '
          f'({len(trace.between)} between teams); closest teams {trace.closest:.2f} m; '
          f'reservation messages {trace.reservation_messages}', flush=True)
    return trace.reached_goal and trace.collisions == 0 and \
        not any(t.violations for t in trace.teams)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument('fleets', nargs='*',
                        default=sorted(str(p) for p in (REPO / 'config' / 'fleets').glob('*.yaml')))
    parser.add_argument('--duration', type=float, default=120.0, help='s simulated at most')
    parser.add_argument('--figures', type=Path, help="draw each fleet's run here (NAME.png)")
    args = parser.parse_args()
    from transport_common.fleet import load_fleet
    good = True
    for path in args.fleets:
        good &= measure_fleet(load_fleet(path), args.duration, args.figures)
    return 0 if good else 1


def _ratio(a: float, b: float) -> str:
    return f'{a / b:.2f}x' if math.isfinite(a) and math.isfinite(b) else '-'


def _s(t: float | None) -> str:
    return '-' if t is None or t == float('inf') else f'{t:.2f}'


if __name__ == '__main__':
    sys.exit(main())
