"""Starting the whole system's nodes by hand in a test (in any order, with
faults injected), observed by the same RunMonitor that ``./transport run``
uses, and measured from the simulator's recording with the same metrics."""
from __future__ import annotations

import time
from pathlib import Path

from ros_harness import NodeProcess, RosDomain, executable
from transport_common.authentication import Authenticator, create_key_file, load_key
from transport_common.scenario import Scenario, load_scenario
from transport_common.system import NodeSpec, system_nodes
from transport_robot.controller import ControlGains
from transport_system.metrics import Metrics, at_goal, compute_metrics, measured_span
from transport_system.monitor import RunMonitor
from transport_system.recording import read_recording


class System:
    """The nodes of ``scenario_path`` (recording to ``tmp_path/run.mcap``)."""

    def __init__(self, ros_domain: RosDomain, tmp_path: Path, scenario_path,
                 sim_parameters: dict | None = None, planner_parameters: dict | None = None,
                 keyed: bool = False):
        """``keyed``: with a run key, as ./transport run makes one (/plan and
        /ready authenticated; the monitor and the metrics take only those)."""
        self.domain, self.tmp_path = ros_domain, tmp_path
        self.key_file = create_key_file(tmp_path / 'run.key') if keyed else None
        self.scenario: Scenario = load_scenario(scenario_path)
        self.record = tmp_path / 'run.mcap'
        self.specs: dict[str, NodeSpec] = {
            s.label: s for s in system_nodes(str(scenario_path), self.scenario.n_robots,
                                             record=str(self.record),
                                             sim_parameters=sim_parameters,
                                             planner_parameters=planner_parameters,
                                             key_file=str(self.key_file or ''))}
        self.procs: dict[str, NodeProcess] = {}
        self.monitor = ros_domain.keep(RunMonitor(ros_domain.context(),
                                                  self.scenario.n_robots,
                                                  ControlGains().ready_delay,
                                                  authenticator=self._authenticator()))
        self._starts: dict[str, int] = {}

    def start(self, label: str) -> NodeProcess:
        """Start (or restart) one node; each start logs to its own file."""
        n = self._starts[label] = self._starts.get(label, 0) + 1
        spec = self.specs[label]
        log = label if n == 1 else f'{label}.{n}'
        self.procs[label] = self.domain.start(
            [executable(spec.executable), *spec.ros_arguments()], log, self.tmp_path)
        return self.procs[label]

    def start_in_order(self, order) -> None:
        """Start the nodes in ``order``; 'wait_plan' waits for the plan on /plan."""
        for label in order:
            if label == 'wait_plan':
                self.spin_until(lambda: self.monitor.plan is not None, 120, 'the plan')
            else:
                self.start(label)

    def spin_until(self, condition, timeout: float, what: str) -> None:
        deadline = time.monotonic() + timeout
        while not condition():
            assert time.monotonic() < deadline, f'timed out after {timeout} s waiting for {what}'
            self.monitor.spin_for(0.05)

    def observe(self, seconds: float) -> None:
        """Keep watching for ``seconds`` (to check that something does not happen)."""
        deadline = time.monotonic() + seconds
        while time.monotonic() < deadline:
            self.monitor.spin_for(0.05)

    def sim_time_at_least(self, t: float, timeout: float = 300) -> None:
        self.spin_until(lambda: self.monitor.t is not None and self.monitor.t >= t, timeout,
                        f'simulated time {t} s')

    def at_goal(self) -> bool:
        m, plan = self.monitor, self.monitor.plan
        return (m.t is not None and plan is not None and bool(plan.cells)
                and bool(at_goal(m.pose, m.twist, self.scenario.goal_object)[0]))

    def stop_all(self) -> None:
        """Robots first, then the simulator (which writes the recording), then the rest."""
        rank = {'robot': 0, 'sim': 1}
        for label in sorted(self.procs, key=lambda k: rank.get(self.specs[k].executable, 2)):
            proc = self.procs[label]
            assert proc.stop() == 0, proc.output()

    def _authenticator(self) -> Authenticator | None:
        return None if self.key_file is None else Authenticator(load_key(self.key_file))

    def metrics(self) -> Metrics:
        rec = read_recording(self.record, self.scenario.n_robots, self._authenticator())
        plan = self.monitor.plan
        assert plan is not None, 'no plan was received'
        span = measured_span(rec, plan, self.scenario, ControlGains().ready_delay)
        counted = self.monitor.counted()
        return compute_metrics(rec, plan, self.scenario, span,
                               ready_messages=len(counted.accepted) if counted else 0,
                               wall_time=0.0,
                               mode='lockstep')
