"""``./transport serve SCENARIO.yaml [--domain-id N] [--out DIR] [--mode M]``

Starts the whole system as ``./transport run`` does (the planner, the
simulator and one robot per scenario robot, in an isolated ROS domain, with
the recording and the observer), with the planner serving goals (parameter
``serve``): the action ``/transport_object``
(transport_msgs/action/TransportObject) takes goals one after another, each
planned from where the object rests, while every node keeps running. The
scenario's goal is the first. Runs until Ctrl-C (or SIGTERM), then stops
the nodes in order and leaves in DIR (default ``out/serve``) the recording
``run.mcap`` (every topic, every plan) and each node's log in ``logs/``.

Send a goal (another terminal, with the ROS_DOMAIN_ID it prints):
  ros2 action send_goal --feedback /transport_object \\
      transport_msgs/action/TransportObject "{x: 2.0, y: 1.5, theta: 0.0}"

Exit codes: 0 stopped by Ctrl-C or a signal with every node running; 1 a
node exited while serving; 2 invalid input (nothing started).
"""
from __future__ import annotations

import argparse
import sys

from transport_common.authentication import create_key_file
from transport_common.exit_codes import FAILED, INVALID_INPUT, OK
from transport_common.goal import goal_errors
from transport_common.interrupts import StopRequests
from transport_common.outputs import OutputError, check_run_directory
from transport_common.parameters import ParameterError, node_schema
from transport_common.resources import resolve_scenario
from transport_common.scenario import ScenarioError, load_scenario
from transport_common.system import system_nodes
from transport_robot.controller import ControlGains
from transport_system import run as runner

OUTPUTS = ('run.mcap', runner.KEY_FILE)


def _say(text: str) -> None:
    print(f'serve: {text}', file=sys.stderr, flush=True)


def _parser(specs: dict) -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog='./transport serve', description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument('scenario', help='scenario YAML file (or a shipped scenario name)')
    parser.add_argument('--out', default='out/serve',
                        help='directory for the recording and the logs (default out/serve)')
    parser.add_argument('--mode', choices=('lockstep', 'realtime'), default='lockstep',
                        help='simulator mode (default lockstep: exactly reproducible)')
    parser.add_argument('--domain-id', type=int,
                        help='ROS domain to serve in (default: a free one, reserved)')
    parser.add_argument('--no-progress-time', type=float,
                        default=specs['no_progress_time'].default,
                        help='the planner\'s no_progress_time: simulated seconds without '
                             'progress before a goal ends as stalled (default '
                             f'{specs["no_progress_time"].default})')
    runner.add_node_flags(parser, specs)
    parser.add_argument('--quiet', action='store_true', help='no progress on stderr')
    return parser


def progress_text(monitor, procs) -> str:
    """The current plan's cell and the object's distance to its goal."""
    plan = monitor.plan
    if plan is None or monitor.t is None:
        return runner.planner_progress(procs) if plan is None else \
            f'plan {plan.plan_id} {plan.status}; waiting for the first state'
    if not plan.cells:
        return (f'plan {plan.plan_id} {plan.status}: holding still  sim t = {monitor.t:7.2f} s'
                '; waiting for a goal')
    goal = plan.task.goal_object if plan.task is not None else None
    cell = monitor.counted().executing(monitor.t)
    to_goal = '' if goal is None else \
        f'  to goal {goal_errors(monitor.pose, goal)[0][0]:.3f} m'
    return (f'plan {plan.plan_id}: cell {cell + 1}/{len(plan.cells)}  sim t = '
            f'{monitor.t:7.2f} s{to_goal}')


def serve(monitor, procs, progress: runner.Progress, stops: StopRequests) -> str | None:
    """Spin the observer until a node exits (what it says) or a stop signal
    is noted in ``stops`` (None)."""
    while not stops:
        monitor.spin_for(0.05)
        progress.show(progress_text(monitor, procs))
        for p in procs:
            if not p.alive():
                return runner.exit_text(p)
    return None


def main(argv=None) -> int:
    # Noted, never raised (transport_common.interrupts); Ctrl-C stops even
    # where SIGINT was inherited as ignored.
    stops = StopRequests().install()
    specs = node_schema('planner')
    try:
        args = _parser(specs).parse_args(argv)
    except SystemExit as exc:
        return INVALID_INPUT if exc.code else OK
    try:
        if args.domain_id is not None and not 0 <= args.domain_id <= 232:
            raise ParameterError(f'--domain-id: must be in 0..232, got {args.domain_id}')
        planner = runner.planner_parameters(args, specs)
        planner['serve'] = True
        planner['no_progress_time'] = specs['no_progress_time'].check(args.no_progress_time)
        robots = runner.robot_parameters(args)
        ready_delay = ControlGains.from_parameters(robots).ready_delay
        out = check_run_directory(args.out, OUTPUTS)
        scenario_path = resolve_scenario(args.scenario).resolve()
        scenario = load_scenario(scenario_path)
    except (ScenarioError, ParameterError, OutputError) as exc:
        print(f'error: {exc}', file=sys.stderr)
        return INVALID_INPUT
    if stops:
        _say(f'{runner.stopped_by(stops)} before serving began; nothing written')
        return OK
    runner.prepare_run_directory(out, OUTPUTS)
    key_file = create_key_file(out / runner.KEY_FILE).resolve()   # this serving's own
    nodes = system_nodes(str(scenario_path), scenario.n_robots, mode=args.mode,
                          record=str((out / 'run.mcap').resolve()),
                          planner_parameters=planner, robot_parameters=robots,
                          key_file=str(key_file))
    progress = runner.Progress(args.quiet, 'serve')
    code = OK
    try:
        with runner.isolated_domain(args.domain_id, scenario.n_robots, ready_delay, stops,
                                    follow_plans=True, key_file=key_file) as (did, monitor):
            _say(f'{scenario.name}: {scenario.n_robots} robots, {args.mode} mode, ROS domain '
                 f'{did}; logs in {out / "logs"}. Goals: ROS_DOMAIN_ID={did} '
                 'ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST ros2 action send_goal --feedback '
                 '/transport_object transport_msgs/action/TransportObject '
                 '"{x: X, y: Y, theta: THETA}". Ctrl-C stops.')
            procs: list[runner.NodeProcess] = []
            why = runner.stopped_by(stops)
            try:
                if not stops:
                    procs = [runner.NodeProcess(spec, runner.node_environment(did), out / 'logs')
                             for spec in nodes]
                    failed = serve(monitor, procs, progress, stops)
                    why, code = (failed, FAILED) if failed is not None else \
                        (runner.stopped_by(stops), OK)
            finally:
                stops.ignore()
                progress.show(progress_text(monitor, procs), final=True)
                _say(f'{why}: stopping the nodes')
                if runner.stop_all(procs):
                    code = FAILED   # a node had to be killed (said)
    except runner.DomainRefused as exc:
        return exc.code
    runner.salvage_recording(out)
    _say(f'recording in {out / "run.mcap"}, logs in {out / "logs"}')
    return code


if __name__ == '__main__':
    sys.exit(main())
