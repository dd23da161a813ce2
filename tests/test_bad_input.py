"""Every invalid scenario is refused alike by ``./transport plan``,
``./transport run`` and each node: one line naming file, field and value,
exit code 2, no traceback, nothing written."""
from __future__ import annotations

import re

import pytest

from ros_harness import executable
from scenario_fixtures import BAD_CASES, variant, write
from transport_planner import cli as plan_cli
from transport_system import run as run_cli

# Fast DDS's own log, e.g. "[RTPS_TRANSPORT_SHM Error] Failed init_port ...:
# open_and_lock_file failed" when participants started at the same instant
# race for a shared-memory port (eProsima/Fast-DDS#6117; it then takes the
# next port). It is the middleware's line, not the node's: the node's refusal
# must still be the one line left.
_MIDDLEWARE_LOG = re.compile(r'\[RTPS_[A-Z_]+ (Error|Warning|Info)\]')


def _one_line(text: str) -> str:
    lines = [ln for ln in text.strip().splitlines()
             if ln.strip() and not _MIDDLEWARE_LOG.search(_strip_colour(ln))]
    assert len(lines) == 1, text
    assert 'Traceback' not in text
    return lines[0]


def _strip_colour(line: str) -> str:
    return re.sub(r'\x1b\[[0-9;]*m', '', line)


@pytest.mark.parametrize('case,mutate,field,words', BAD_CASES, ids=[c[0] for c in BAD_CASES])
def test_plan_and_run_refuse_it(tmp_path, capsys, case, mutate, field, words):
    path = write(tmp_path, variant(mutate))
    for main, out in ((plan_cli.main, tmp_path / 'plan.json'), (run_cli.main, tmp_path / 'run')):
        assert main([str(path), '--out', str(out), '--quiet']) == 2
        line = _one_line(capsys.readouterr().err)
        assert f'{path}: {field}:' in line and words in line, line
        assert not out.exists()


# Every node validates with the one loader the CLIs use (transport_common.scenario),
# which test_plan_and_run_refuse_it checks on every case; the nodes on every third.
NODE_CASES = BAD_CASES[::3]


@pytest.mark.parametrize('case,mutate,field,words', NODE_CASES, ids=[c[0] for c in NODE_CASES])
def test_every_node_refuses_it(ros_domain, tmp_path, case, mutate, field, words):
    path = write(tmp_path, variant(mutate))
    procs = {exe: ros_domain.start([executable(exe), '--ros-args', '-p', f'scenario:={path}'],
                                   exe, tmp_path)
             for exe in ('planner', 'robot', 'sim')}
    for exe, proc in procs.items():
        assert proc.wait(timeout=60) == 2, proc.output()
        line = _one_line(proc.output())
        assert '[ERROR]' in line and f'{path}: {field}:' in line and words in line, line
