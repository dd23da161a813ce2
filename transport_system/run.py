"""``./transport run SCENARIO.yaml --out DIR [--mode lockstep|realtime]``

Starts the real nodes as separate processes (the planner, the simulator and
one ``robot`` per scenario robot, exactly those of transport_common.system)
in an isolated ROS domain, watches the object being transported, stops them
all, and writes into DIR: ``metrics.json``, ``plan.json``, ``run.mcap`` (every
topic), the plots ``path.png``, ``object.png``, ``joints.png``,
``forces.png``, the video ``run.mp4``, and each node's log in ``logs/``.

Exit codes: 0 the object reached the goal with no collision and no
invariance violation; 1 it did not (or a node failed, or the run stalled);
2 invalid input (nothing written); 3 the plan is infeasible (no robot
moved). Progress (cell i of N, simulated time) goes to stderr.
"""
from __future__ import annotations

import argparse
import contextlib
import enum
import os
import signal
import subprocess
import sys
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import yaml

from transport_common import exit_codes
from transport_common.authentication import Authenticator, create_key_file, load_key
from transport_common.interrupts import StopRequests
from transport_common.outputs import RUN_MARKER, OutputError, check_run_directory
from transport_common.parameters import ParameterError, node_schema
from transport_common.plan import CellPlan, PlanStatus
from transport_common.progress import PROGRESS_STEP, ProgressWatch
from transport_common.resources import resolve_scenario
from transport_common.scenario import Scenario, ScenarioError, load_scenario
from transport_common.system import NodeSpec, system_nodes
from transport_planner.cli import FLAGS as PLANNER_CLI_FLAGS
from transport_robot.controller import ControlGains

EXIT_REACHED, EXIT_FAILED = exit_codes.OK, exit_codes.FAILED
EXIT_INVALID_INPUT, EXIT_INFEASIBLE = exit_codes.INVALID_INPUT, exit_codes.INFEASIBLE
OUTPUTS = ('metrics.json', 'plan.json', 'run.mcap', 'path.png', 'object.png', 'joints.png',
           'forces.png', 'run.mp4', 'run.gif', 'run.key')
KEY_FILE = 'run.key'   # the run's key (transport_common/authentication.py), mode 0600
STOP_TIMEOUT = 20.0    # s a node has to stop after SIGINT before it is SIGKILLed
PROMPT_STOP = 2.0      # s: a node that takes longer to stop is named
HOLD_STILL_CHECK = 0.5  # s of simulated time watched after an infeasible plan
# Until simulated time first moves the robots are preparing the plan's cells
# (harmonic maps, routes: tens of CPU seconds each on a large floor, more
# wall time on a loaded machine), so the stall timeout is this many times longer.
PREPARE_STALL_FACTOR = 10.0
DISCOVERY_WAIT = 1.0    # s of wall time to see whether a domain has live participants
# ... when the user named the domain: its refusal is the answer, so look longer
# (discovery of another host's or a loaded machine's nodes can take seconds;
# Fast DDS announces a participant again every 3 s, so a first exchange lost
# on a loaded machine is made up only then: 3 s missed a live node once in CI).
REQUESTED_DISCOVERY_WAIT = 5.0
DOMAIN_ATTEMPTS = 10
# The planner's flags passed through (the planner's time_limit is --planner-time-limit,
# since --time-limit is the run's limit of simulated time).
PLANNER_FLAGS = {name: flag for name, flag in PLANNER_CLI_FLAGS.items() if name != 'time_limit'}


def _say(text: str) -> None:
    print(f'run: {text}', file=sys.stderr, flush=True)


class OutcomeKind(enum.StrEnum):
    """metrics.json's ``outcome`` values (docs/usage.md, "metrics.json")."""

    GOAL = 'goal'
    INFEASIBLE = 'infeasible'    # the planner proved there is no route
    LIMIT = 'limit'              # the planner's work limit
    TIME_LIMIT = 'time_limit'    # not at the goal within --time-limit
    STALLED = 'stalled'          # no progress, or simulated time stuck
    CRASHED = 'crashed'          # a node exited
    BAD_PLAN = 'bad_plan'        # the plan on /plan was malformed
    INTERRUPTED = 'interrupted'  # Ctrl-C or a signal


@dataclass
class Outcome:
    """How the watched run ended (``kind``, metrics.json's ``outcome``);
    ``detail`` says more in words."""

    kind: OutcomeKind
    detail: str = ''


# ------------------------------------------------------------------ processes


def _die_with_parent() -> None:
    """In the child, before exec: the kernel sends it SIGTERM when the runner
    dies, however it dies (SIGKILL included), so no node outlives its run
    (rclpy shuts down on SIGTERM). Linux only; elsewhere a no-op."""
    try:
        import ctypes
        libc = ctypes.CDLL('libc.so.6', use_errno=True)
        PR_SET_PDEATHSIG = 1
        libc.prctl(PR_SET_PDEATHSIG, signal.SIGTERM, 0, 0, 0)
        if os.getppid() == 1:          # the runner died before prctl took effect
            os.kill(os.getpid(), signal.SIGTERM)
    except OSError:
        pass


class NodeProcess:
    """One node started as ``ros2 run`` would start it, logging to a file."""

    def __init__(self, spec: NodeSpec, env: dict[str, str], log_dir: Path):
        from ament_index_python.packages import get_package_prefix
        self.spec = spec
        self.log_path = log_dir / f'{spec.label}.log'
        exe = os.path.join(get_package_prefix('coop_transport'), 'lib', 'coop_transport',
                           spec.executable)
        self._log = open(self.log_path, 'w')
        # Own session: a Ctrl-C on the terminal reaches only this command, which
        # then stops the nodes in order (robots first, so nothing moves unattended).
        self.popen = subprocess.Popen([exe, *spec.ros_arguments()], env=env, stdout=self._log,
                                      stderr=subprocess.STDOUT, start_new_session=True,
                                      preexec_fn=_die_with_parent)

    killed = False   # it did not stop when asked, and was SIGKILLed

    def alive(self) -> bool:
        return self.popen.poll() is None

    def last_line(self) -> str:
        lines = self.log_path.read_text(errors='replace').strip().splitlines()
        return lines[-1] if lines else '(no output)'

    def interrupt(self) -> None:
        if self.alive():
            self.popen.send_signal(signal.SIGINT)

    def wait(self, timeout: float) -> int:
        """Its exit status, SIGKILLing it (``killed``) after ``timeout`` s."""
        try:
            self.popen.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            os.killpg(self.popen.pid, signal.SIGKILL)
            self.popen.wait()
            self.killed = True
        self._log.close()
        return self.popen.returncode


def exit_text(p: NodeProcess) -> str:
    """How a node's process ended, in words: the signal that killed it (its
    log's last line would be stale), or its exit code and last line (its
    error, for a node that refused to go on)."""
    code = p.popen.returncode
    if code is not None and code < 0:
        try:
            name = signal.Signals(-code).name
        except ValueError:
            name = f'signal {-code}'
        return f'{p.spec.label} was killed by {name}'
    return f'{p.spec.label} exited with code {code}: {p.last_line()}'


def stop_all(procs: list[NodeProcess]) -> list[str]:
    """SIGINT the robots, then the simulator (which finishes its recording),
    then the planner; SIGKILL what does not exit within STOP_TIMEOUT s, and
    say so: the labels of the nodes killed. The caller ignores further stop
    signals first (StopRequests.ignore): one more Ctrl-C must not leave a
    node half-stopped."""
    order = sorted(procs, key=lambda p: {'robot': 0, 'sim': 1}.get(p.spec.executable, 2))
    for group in (0, 1, 2):
        members = [p for p in order
                   if {'robot': 0, 'sim': 1}.get(p.spec.executable, 2) == group]
        t0 = time.monotonic()
        for p in members:
            p.interrupt()
        for p in members:
            if p.alive():
                p.wait(STOP_TIMEOUT)
                took = time.monotonic() - t0
                if took > PROMPT_STOP and not p.killed:
                    _say(f'{p.spec.label} took {took:.1f} s to stop after SIGINT')
            else:
                p.wait(0.0)
    killed = [p.spec.label for p in procs if p.killed]
    for label in killed:
        _say(f'{label} did not stop within {STOP_TIMEOUT:.0f} s of SIGINT: killed (SIGKILL)')
    return killed


# ------------------------------------------------------------------ watching


class Progress:
    """One line every second on a terminal (rewritten), every 5 s otherwise."""

    def __init__(self, quiet: bool, prefix: str = 'run'):
        self.quiet, self.prefix = quiet, prefix
        self.tty = sys.stderr.isatty()
        self.last = -1e9
        self.t0 = time.monotonic()

    def show(self, text: str, final: bool = False) -> None:
        now = time.monotonic()
        if self.quiet or (not final and now - self.last < (1.0 if self.tty else 5.0)):
            return
        self.last = now
        end = '\n' if final or not self.tty else ''
        print(f'\r{self.prefix}: {text}\033[K' if self.tty else f'{self.prefix}: {text}', end=end,
              file=sys.stderr, flush=True)


def planner_progress(procs: Sequence[NodeProcess]) -> str:
    """The planner's latest progress line from its log (iterations, slices,
    unclassified volume, how close to the goal the start reaches so far)."""
    for p in procs:
        if p.spec.executable == 'planner':
            line = p.last_line()
            if 'planning: ' in line:
                return 'planning: ' + ' '.join(line.split('planning: ', 1)[1].split())
    return 'planning'


def _progress_text(monitor, scenario: Scenario, ready_delay: float, wall: float,
                   procs: Sequence[NodeProcess] = ()) -> str:
    from transport_system.metrics import goal_errors
    plan = monitor.plan
    if plan is None or monitor.t is None:
        return f'{planner_progress(procs)} ({wall:.0f} s wall)' if plan is None else \
            f'plan {plan.status} with {len(plan.cells)} cells; waiting for the first state'
    n = len(plan.cells)
    cell = monitor.counted().executing(monitor.t)
    pos, ori = goal_errors(monitor.pose, scenario.goal_object)
    return (f'cell {cell + 1}/{n}  sim t = {monitor.t:7.2f} s  to goal {pos[0]:.3f} m, '
            f'{ori[0]:.3f} rad  ({wall:.0f} s wall)')


def stopped_by(stops: StopRequests) -> str:
    """How a stopped run or service says why: 'stopped by Ctrl-C' for SIGINT
    (or no signal yet), else 'stopped by SIGTERM' or 'stopped by SIGHUP'."""
    return 'stopped by ' + ('Ctrl-C' if stops.first in (None, 'SIGINT') else str(stops.first))


def watch(monitor, procs, scenario: Scenario, args, progress: Progress,
          stops: StopRequests) -> Outcome:
    """Spin the observer until the run is over or a stop signal is noted in
    ``stops``; say how it ended."""
    from transport_system.metrics import at_goal
    ready_delay = args.ready_delay
    t0 = time.monotonic()
    last_t, last_change = None, time.monotonic()
    moved = False   # simulated time has advanced since the plan came
    hold_from = None
    watcher = None
    left: set[NodeProcess] = set()   # nodes whose exit does not end the run
    while True:
        monitor.spin_for(0.05)
        if stops:
            return Outcome(OutcomeKind.INTERRUPTED, stopped_by(stops))
        wall = time.monotonic() - t0
        progress.show(_progress_text(monitor, scenario, ready_delay, wall, procs))
        for p in procs:
            if p.alive() or p in left:
                continue
            if p.spec.executable == 'planner' and monitor.plan is not None:
                # Its work is done: every robot holds the plan (a restarted
                # planner's copy would change nothing either).
                left.add(p)
                _say(f'the planner left ({exit_text(p)}) after publishing the plan; '
                     'the robots keep it')
                continue
            return Outcome(OutcomeKind.CRASHED, exit_text(p))
        if monitor.plan_error and monitor.plan is None:
            return Outcome(OutcomeKind.BAD_PLAN, monitor.plan_error)
        plan = monitor.plan
        if plan is None:
            # The planner's own limits end its search (work limits by default;
            # a crashed planner is caught above): wait for its answer.
            if 0.0 < args.planner_time_limit and wall > args.planner_time_limit + 60.0:
                return Outcome(OutcomeKind.STALLED, f'no plan after {wall:.0f} s')
            continue
        stall_timeout = args.stall_timeout * (1.0 if moved else PREPARE_STALL_FACTOR)
        if monitor.t != last_t:
            moved = moved or last_t is not None
            last_t, last_change = monitor.t, time.monotonic()
        elif time.monotonic() - last_change > stall_timeout:
            return Outcome(OutcomeKind.STALLED, f'simulated time stuck at {last_t} s for '
                                      f'{stall_timeout:.0f} s '
                                      f'(see {procs[0].log_path.parent})')
        if monitor.t is None:
            continue
        if plan.status != PlanStatus.FOUND:
            hold_from = monitor.t if hold_from is None else hold_from
            if monitor.t - hold_from >= HOLD_STILL_CHECK:
                return Outcome(OutcomeKind.INFEASIBLE if plan.status == PlanStatus.INFEASIBLE
                               else OutcomeKind.LIMIT,
                               plan.reason)
            continue
        n = len(plan.cells)
        counted = monitor.counted()
        # Every state received, not only the latest: the goal as metrics.json
        # counts it (the first state at it), up to the states never published.
        for t, pose, twist in monitor.take_states():
            if counted.executing(t) == n - 1 and at_goal(pose, twist, scenario.goal_object)[0]:
                return Outcome(OutcomeKind.GOAL)
        cell = counted.executing(monitor.t)
        if watcher is None:
            watcher = ProgressWatch(plan, scenario.start_object, scenario.goal_object,
                                    args.no_progress_time)
        stalled = watcher.update(monitor.t, int(cell), monitor.pose)
        if stalled:
            return Outcome(OutcomeKind.STALLED, stalled)
        if monitor.t >= args.time_limit:
            return Outcome(OutcomeKind.TIME_LIMIT,
                           f'not at the goal after {args.time_limit} s of simulated time')


# ------------------------------------------------------------------ main


def add_node_flags(parser: argparse.ArgumentParser, specs: dict) -> None:
    """The planner's flags (--planner-time-limit, --max-iterations, ...) and
    --robot-param: what ``run`` and ``serve`` pass to the nodes."""
    parser.add_argument('--planner-time-limit', type=float,
                        default=specs['time_limit'].default,
                        help=f'the planner\'s time_limit parameter, s; 0 is none (default '
                             f'{specs["time_limit"].default}: the work limits decide)')
    kinds = {'double': float, 'integer': int}
    for name, flag in PLANNER_FLAGS.items():
        spec = specs[name]
        parser.add_argument(flag, dest=f'planner_{name}', type=kinds[spec.type],
                            default=spec.default,
                            help=f'the planner\'s {name} parameter (default {spec.default})')
    parser.add_argument('--robot-param', action='append', default=[], metavar='NAME=VALUE',
                        help='a robot node parameter for every robot (repeatable), e.g. '
                             '--robot-param damping=0.5; see config/parameters.yaml')


def _parser(specs: dict) -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog='./transport run', description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument('scenario', help='scenario YAML file (or a shipped scenario name)')
    parser.add_argument('--out', required=True, help='directory to write the results into')
    parser.add_argument('--mode', choices=('lockstep', 'realtime'), default='lockstep',
                        help='simulator mode (default lockstep: exactly reproducible)')
    parser.add_argument('--time-limit', type=float, default=120.0,
                        help='simulated seconds before the run counts as failed (default 120)')
    add_node_flags(parser, specs)
    parser.add_argument('--control-period', type=float, default=None, metavar='S',
                        help='the simulator\'s control_period, s (default: the mode\'s own, '
                             '0.01 in both; 0.001 is the paper\'s 1 kHz)')
    parser.add_argument('--command-delay', type=float, default=None, metavar='S',
                        help='in realtime mode, how long after the state it answers a command '
                             'takes effect, s: the simulator\'s command_delay and the robots\' '
                             'command_lead (default 0.04; 0 applies each command on arrival)')
    parser.add_argument('--no-progress-time', type=float, default=60.0,
                        help='simulated seconds with neither a transition nor the object '
                             f'coming {PROGRESS_STEP * 100:.0f} cm closer to its current target '
                             'before the run ends as stalled (default 60)')
    parser.add_argument('--stall-timeout', type=float, default=60.0,
                        help='wall seconds without simulated time advancing before the '
                             'run counts as stalled (default 60; ten times that until it '
                             'first advances, while the robots prepare the plan)')
    parser.add_argument('--domain-id', type=int,
                        help='ROS domain to run in (default: a free one, reserved)')
    parser.add_argument('--quiet', action='store_true', help='no progress on stderr')
    parser.add_argument('--no-video', action='store_true',
                        help='write no run.mp4 (its rendering takes about as long as the '
                             'simulated time; the plots and metrics are written as always)')
    return parser


ROBOT_FIXED = ('scenario', 'robot_id', 'use_sim_time')   # set by the runner itself


def robot_parameters(args) -> dict:
    """The robot nodes' parameters from --robot-param NAME=VALUE, checked
    against config/parameters.yaml."""
    specs = node_schema('robot')
    values = {}
    for item in args.robot_param:
        name, sep, text = item.partition('=')
        if not sep or name not in specs or name in ROBOT_FIXED:
            allowed = ', '.join(n for n in specs if n not in ROBOT_FIXED)
            raise ParameterError(f'--robot-param: {item!r}: expected NAME=VALUE with NAME one '
                                 f'of {allowed}')
        try:
            value = yaml.safe_load(text)
        except yaml.YAMLError:
            value = text
        values[name] = specs[name].check(value)
    return values


def sim_parameters(args) -> dict:
    """The simulator's parameters from --control-period and --command-delay, checked."""
    specs = node_schema('sim')
    values = {}
    if args.control_period is not None:
        period = float(args.control_period)
        try:
            if 0.0 < period < 0.001:   # below the physics step (the simulator refuses it too)
                raise ParameterError(f'{period!r} is below the 1 ms physics step')
            values['control_period'] = specs['control_period'].check(period)
        except ParameterError as exc:
            raise ParameterError(f'--control-period: {exc}') from None
    if getattr(args, 'command_delay', None) is not None:
        try:
            values['command_delay'] = specs['command_delay'].check(float(args.command_delay))
        except ParameterError as exc:
            raise ParameterError(f'--command-delay: {exc}') from None
    return values


def planner_parameters(args, specs: dict) -> dict:
    """The planner node's parameters from the command line, checked."""
    values = {'time_limit': specs['time_limit'].check(float(args.planner_time_limit))}
    for name in PLANNER_FLAGS:
        values[name] = specs[name].check(getattr(args, f'planner_{name}'))
    return values


def _check_args(args, planner_spec) -> None:
    if not 0.0 < args.time_limit <= 86400.0:
        raise ParameterError(f'--time-limit: must be in (0, 86400] s, got {args.time_limit}')
    if not 0.0 < args.no_progress_time <= 86400.0:
        raise ParameterError(f'--no-progress-time: must be in (0, 86400] s, got '
                             f'{args.no_progress_time}')
    if not 0.0 < args.stall_timeout <= 3600.0:
        raise ParameterError(f'--stall-timeout: must be in (0, 3600] s, got '
                             f'{args.stall_timeout}')
    if args.domain_id is not None and not 0 <= args.domain_id <= 232:
        raise ParameterError(f'--domain-id: must be in 0..232, got {args.domain_id}')
    planner_spec.check(args.planner_time_limit)
    check_run_directory(args.out, OUTPUTS)


class DomainBusy(Exception):
    """The requested ROS domain is held by another ``./transport run`` on this host."""


@contextlib.contextmanager
def _run_lock(did: int):
    """Hold ROS domain ``did`` for this run on this host (a lock file in the
    temporary directory, released when the process ends, however it ends):
    two runs started at once with the same ``--domain-id`` see no node of
    each other yet, but the second cannot take the lock. DomainBusy names
    the holder."""
    import fcntl
    import tempfile
    path = Path(tempfile.gettempdir()) / f'coop_transport-domain-{did}.lock'
    try:
        lock_file = open(path, 'a+')
    except OSError:   # another user's lock file: the discovery check still applies
        yield did
        return
    with lock_file as lock:
        try:
            fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            lock.seek(0)
            holder = lock.read().strip() or 'unknown'
            raise DomainBusy(f'ROS domain {did} is in use by another ./transport run '
                             f'(pid {holder})') from None
        lock.seek(0)
        lock.truncate()
        lock.write(f'{os.getpid()}\n')
        lock.flush()
        try:
            yield did
        finally:
            fcntl.flock(lock, fcntl.LOCK_UN)


@contextlib.contextmanager
def _domain(requested: int | None):
    if requested is not None:
        with _run_lock(requested):
            yield requested
        return
    from domain_coordinator import domain_id
    with contextlib.ExitStack() as stack:
        for _ in range(DOMAIN_ATTEMPTS):   # one no other run on this host holds
            did = stack.enter_context(domain_id())
            try:
                stack.enter_context(_run_lock(did))
                break
            except DomainBusy:
                continue
        else:
            raise DomainBusy(f'no free ROS domain after {DOMAIN_ATTEMPTS} attempts')
        yield did


def main(argv=None) -> int:
    # Ctrl-C stops the run even where SIGINT was inherited as ignored (a
    # command started in the background by a script): the nodes must not be
    # left running unattended.
    stops = StopRequests().install()
    specs = node_schema('planner')
    try:
        args = _parser(specs).parse_args(argv)
    except SystemExit as exc:
        return EXIT_INVALID_INPUT if exc.code else 0
    try:
        _check_args(args, specs['time_limit'])
        args.planner_parameters = planner_parameters(args, specs)
        args.robot_parameters = robot_parameters(args)
        # Cells start ready_delay after the last announcement: the metrics follow the robots.
        gains = ControlGains.from_parameters(args.robot_parameters)
        args.ready_delay = gains.ready_delay
        # A way with less room than this slows the governor: the metrics name it.
        args.free_room = gains.governor.free_clearance
        args.sim_parameters = sim_parameters(args)
        scenario_path = resolve_scenario(args.scenario).resolve()
        scenario = load_scenario(scenario_path)
    except (ScenarioError, ParameterError, OutputError) as exc:
        print(f'error: {exc}', file=sys.stderr)
        return EXIT_INVALID_INPUT
    out = Path(args.out)
    if stops:
        _say(f'{stopped_by(stops)} before the run began; nothing written')
        return EXIT_FAILED
    prepare_run_directory(out, OUTPUTS)
    create_key_file(out / KEY_FILE)   # a new key per run: another run's messages are not this one's
    return _run(args, scenario, scenario_path, out, stops)


def prepare_run_directory(out: Path, outputs: Sequence[str]) -> None:
    """``out`` made (checked before: check_run_directory), marked as a run's,
    without a previous run's ``outputs`` or node logs next to this one's."""
    out.mkdir(parents=True, exist_ok=True)
    (out / RUN_MARKER).touch()
    for name in outputs:
        (out / name).unlink(missing_ok=True)
        (out / f'{name}.part').unlink(missing_ok=True)
    (out / 'logs').mkdir(exist_ok=True)
    for old in (out / 'logs').glob('*.log'):
        old.unlink()


class DomainRefused(Exception):
    """No ROS domain for this run; ``code`` is the exit code (the message was said)."""

    def __init__(self, code: int):
        super().__init__(code)
        self.code = code


@contextlib.contextmanager
def isolated_domain(requested: int | None, n_robots: int, ready_delay: float,
                    stops: StopRequests, follow_plans: bool = False, key_file: Path | None = None):
    """A ROS domain no other participant is alive in (the nodes of another
    run would take this run's /ready and states, and its ours), held for
    this run, with the run's observer in it: yields (domain id, monitor).
    DomainRefused when there is none (said on stderr). A stop signal ends
    the wait for other participants at once (the caller then starts no
    node). With ``key_file`` the observer takes only what that key
    authenticates."""
    import rclpy
    from rclpy.context import Context

    from transport_system.monitor import RunMonitor
    with contextlib.ExitStack() as domains:
        for _ in range(DOMAIN_ATTEMPTS):
            try:
                did = domains.enter_context(_domain(requested))
            except DomainBusy as exc:
                _say(f'{exc}: choose another --domain-id (or none, for a free one)'
                     if requested is not None else str(exc))
                raise DomainRefused(EXIT_INVALID_INPUT if requested is not None
                                    else EXIT_FAILED) from None
            os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'  # the observer's too
            context = Context()
            rclpy.init(context=context, domain_id=did)
            monitor = RunMonitor(context, n_robots, ready_delay, follow_plans,
                                 None if key_file is None else Authenticator(load_key(key_file)))
            others = monitor.other_nodes(DISCOVERY_WAIT if requested is None
                                         else REQUESTED_DISCOVERY_WAIT,
                                         stopped=lambda: bool(stops))
            if not others:
                break
            monitor.destroy_node()
            rclpy.try_shutdown(context=context)
            if requested is not None:
                _say(f'ROS domain {did} is in use by {", ".join(others)}: choose another '
                     '--domain-id (or none, for a free one)')
                raise DomainRefused(EXIT_INVALID_INPUT)
            _say(f'ROS domain {did} is in use by {", ".join(others)}: trying another')
        else:
            _say(f'no free ROS domain after {DOMAIN_ATTEMPTS} attempts')
            raise DomainRefused(EXIT_FAILED)
        try:
            yield did, monitor
        finally:
            monitor.destroy_node()
            rclpy.try_shutdown(context=context)


def node_environment(did: int) -> dict[str, str]:
    """The nodes' environment: this run's domain, this host only."""
    env = dict(os.environ, ROS_DOMAIN_ID=str(did), ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST',
               PYTHONUNBUFFERED='1')
    env.pop('ROS_STATIC_PEERS', None)
    return env


def _run(args, scenario: Scenario, scenario_path: Path, out: Path,
         stops: StopRequests) -> int:
    specs = system_nodes(str(scenario_path), scenario.n_robots, mode=args.mode,
                         record=str((out / 'run.mcap').resolve()),
                         planner_parameters=args.planner_parameters,
                         robot_parameters=args.robot_parameters,
                         sim_parameters=args.sim_parameters,
                         key_file=str((out / KEY_FILE).resolve()))
    progress = Progress(args.quiet)
    t0 = time.monotonic()
    try:
        with isolated_domain(args.domain_id, scenario.n_robots, args.ready_delay,
                             stops, key_file=out / KEY_FILE) as (did, monitor):
            _say(f'{scenario.name}: {scenario.n_robots} robots, {args.mode} mode, ROS domain '
                 f'{did} (to look: ROS_DOMAIN_ID={did} ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST '
                 f'ros2 topic list); logs in {out / "logs"}')
            procs = []
            outcome = Outcome(OutcomeKind.INTERRUPTED, stopped_by(stops))
            try:
                if not stops:
                    procs = [NodeProcess(spec, node_environment(did), out / 'logs')
                             for spec in specs]
                    outcome = watch(monitor, procs, scenario, args, progress, stops)
            finally:
                stops.ignore()
                progress.show(_progress_text(monitor, scenario, args.ready_delay,
                                             time.monotonic() - t0, procs), final=True)
                _say(f'{outcome.kind}: stopping the nodes')
                killed = stop_all(procs)
                counted = monitor.counted()
                ready_messages = len(counted.accepted) if counted is not None else 0
                if counted is not None and counted.refused:
                    _say(f'{counted.refused} of {len(monitor.ready)} announcements on /ready did '
                         'not count (no robot could have made them: see docs/robustness.md)')
                dropped = monitor.dropped.total
                if dropped:
                    _say(f'{dropped} messages on /plan and /ready were not authentic (no, a '
                         'wrong or a replayed authenticator): dropped, as the robots drop them')
                plan = monitor.plan
    except DomainRefused as exc:
        return exc.code
    wall = time.monotonic() - t0
    code = _report(scenario, plan, outcome, ready_messages, wall, args.mode, out,
                   args.ready_delay, args.free_room, dropped, video=not args.no_video)
    if killed and code == EXIT_REACHED:
        _say('failed: ' + ', '.join(killed) + ' had to be killed at the end')
        return EXIT_FAILED
    return code


def _write_video(scenario: Scenario, plan: CellPlan, rec, span, out: Path) -> None:
    """run.mp4 from the recording; a failure to encode costs the video only."""
    from transport_system.video import write_video
    try:
        write_video(scenario, plan, rec, span.cell, span.stop, out)
    except Exception as exc:   # the run's results are already written
        _say(f'no video: {exc}')


def salvage_recording(out: Path) -> None:
    """run.mcap from run.mcap.part when the simulator could not close it."""
    part = out / 'run.mcap.part'
    if part.exists() and not (out / 'run.mcap').exists():
        from transport_common.ros.recorder import salvage
        kept = salvage(part, out / 'run.mcap')
        _say(f'the recording was not closed (the simulator stopped early): kept the '
             f'{kept} messages written before that in run.mcap')


def _report(scenario: Scenario, plan: CellPlan | None, outcome: Outcome, ready_messages: int,
            wall: float, mode: str, out: Path, ready_delay: float, free_room: float,
            dropped: int = 0, video: bool = True) -> int:
    from transport_system.metrics import compute_metrics, measured_span
    from transport_system.plots import draw_all
    from transport_system.recording import RecordingError, read_recording

    if outcome.kind not in (OutcomeKind.GOAL, OutcomeKind.TIME_LIMIT, OutcomeKind.INFEASIBLE,
                            OutcomeKind.LIMIT):
        _say(f'failed: {outcome.kind}: {outcome.detail}')
    if plan is None:
        _say('no plan was received; nothing to measure')
        return EXIT_FAILED
    plan.write(out / 'plan.json')
    salvage_recording(out)
    try:
        rec = read_recording(out / 'run.mcap', scenario.n_robots,
                             Authenticator(load_key(out / KEY_FILE)))
    except RecordingError as exc:
        _say(f'cannot measure the run: {exc}')
        return EXIT_FAILED
    span = measured_span(rec, plan, scenario, ready_delay)
    metrics = compute_metrics(rec, plan, scenario, span, ready_messages=ready_messages,
                              wall_time=wall, mode=mode, free_room=free_room,
                              dropped_messages=dropped)
    metrics.outcome, metrics.outcome_detail = outcome.kind, outcome.detail
    metrics.write(out / 'metrics.json')
    _say('drawing the plots' + (' and the video' if video else ''))
    if plan.cells:
        draw_all(scenario, plan, rec, span.cell, span.stop, out)
        if video:
            _write_video(scenario, plan, rec, span, out)
    else:
        from transport_planner.figure import draw_plan
        draw_plan(scenario, plan, str(out / 'path.png'))
    _say(summary(metrics, outcome, out))
    if plan.status == PlanStatus.INFEASIBLE:
        return EXIT_INFEASIBLE
    ok = metrics.reached_goal and metrics.collisions == 0 and metrics.invariance_violations == 0
    return EXIT_REACHED if ok and outcome.kind == OutcomeKind.GOAL else EXIT_FAILED


def _reached_text(m, outcome: Outcome) -> str:
    """Whether the run reached the goal, in words; a recording at the goal
    (metrics.json's reached_goal, from every 1 ms state) in a run that ended
    otherwise says both, since the exit status follows the outcome."""
    if not m.reached_goal:
        return f'did not reach the goal ({outcome.kind}: {outcome.detail})'
    if outcome.kind != OutcomeKind.GOAL:
        return f'at the goal once in the recording, but the run ended {outcome.kind}: ' \
               f'{outcome.detail}'
    return 'reached the goal'


def summary(m, outcome: Outcome, out: Path) -> str:
    lines = [f'{m.scenario}: plan {m.plan_status} ({m.cells} cells, {m.planner_seconds:.1f} s); '
             + _reached_text(m, outcome),
             f'  sim time {m.sim_time:.2f} s, wall time {m.wall_time:.1f} s, position error '
             f'{m.position_error:.4f} m, orientation error {m.orientation_error:.4f} rad',
             f'  collisions {m.collisions}, invariance violations {m.invariance_violations}, '
             f'ready messages {m.ready_messages}, max internal force {m.max_internal_force:.2f} N, '
             f'max grasp violation {m.max_grasp_violation * 1000:.2f} mm',
             f'  results in {out}/: '
             + ', '.join([name for name in OUTPUTS if (out / name).exists()] + ['logs/'])]
    return '\n'.join(lines)


if __name__ == '__main__':
    sys.exit(main())
