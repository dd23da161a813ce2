"""./transport plan: exit codes, outputs, and nothing written on invalid input."""
import json
import signal
import subprocess
import sys

import pytest

from scenario_fixtures import REPO, SCENARIOS, variant, write


def _plan(*args):
    return subprocess.run([sys.executable, '-m', 'transport_planner.cli', *map(str, args)],
                          capture_output=True, text=True, cwd=REPO, timeout=600)


def test_found_writes_plan_and_figure(tmp_path):
    out, fig = tmp_path / 'plan.json', tmp_path / 'plan.png'
    r = _plan(SCENARIOS / 'open_room.yaml', '--out', out, '--figure', fig)
    assert r.returncode == 0, r.stderr
    data = json.loads(out.read_text())
    assert data['format'] == 'cell-plan/1' and data['status'] == 'found'
    assert data['stats']['cells'] == len(data['cells']) > 0
    assert fig.read_bytes()[:8] == b'\x89PNG\r\n\x1a\n'
    assert 'iteration' in r.stderr          # progress on stderr
    assert 'status: found' in r.stdout      # summary on stdout


def test_infeasible_exits_3_with_explanation(tmp_path):
    out = tmp_path / 'plan.json'
    r = _plan(SCENARIOS / 'corridor_infeasible.yaml', '--out', out, '--figure',
              tmp_path / 'p.png')
    assert r.returncode == 3, r.stderr
    data = json.loads(out.read_text())
    assert data['status'] == 'infeasible' and data['cells'] == []
    assert 'goal position' in data['reason']


def test_limit_exits_4(tmp_path):
    r = _plan(SCENARIOS / 'warehouse.yaml', '--out', tmp_path / 'p.json', '--time-limit', 0.2)
    assert r.returncode == 4, r.stderr
    assert json.loads((tmp_path / 'p.json').read_text())['status'] == 'limit'


@pytest.mark.parametrize('args,words', [
    (['--time-limit', '-1'], 'time_limit: -1.0 is outside the range'),
    (['--time-limit', 'soon'], 'invalid float value'),
    (['--safety-margin', '5'], 'safety_margin'),
])
def test_bad_flags_exit_2_and_write_nothing(tmp_path, args, words):
    out = tmp_path / 'plan.json'
    r = _plan(SCENARIOS / 'open_room.yaml', '--out', out, *args)
    assert r.returncode == 2
    assert words in r.stderr and 'Traceback' not in r.stderr
    assert not out.exists()


def test_bad_scenario_exits_2_and_writes_nothing(tmp_path):
    bad = write(tmp_path, variant(lambda d: d['robots'].pop()))
    out = tmp_path / 'plan.json'
    r = _plan(bad, '--out', out, '--figure', tmp_path / 'p.png')
    assert r.returncode == 2
    assert r.stderr.strip().count('\n') == 0 and 'robots' in r.stderr
    assert not out.exists() and not (tmp_path / 'p.png').exists()
    assert list(tmp_path.iterdir()) == [bad]


def _check(*args):
    return subprocess.run([sys.executable, '-m', 'transport_common.cli', 'check',
                           *map(str, args)], capture_output=True, text=True, cwd=REPO, timeout=60)


def test_a_loop_of_symbolic_links_is_refused_in_one_line(tmp_path):
    loop = tmp_path / 'loop.yaml'
    loop.symlink_to(loop)
    for r in (_check(loop), _plan(loop, '--out', tmp_path / 'plan.json')):
        assert r.returncode == 2 and 'Traceback' not in r.stderr, r.stderr
        assert r.stderr.strip().count('\n') == 0 and 'loop of symbolic links' in r.stderr
    r = _plan(SCENARIOS / 'open_room.yaml', '--out', loop)
    assert r.returncode == 2 and r.stderr.strip().count('\n') == 0, r.stderr
    assert 'loop of symbolic links' in r.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ['loop.yaml']


ODD_NAME = 'open: room #1 ü.yaml'


def test_file_names_with_colons_hashes_spaces_and_unicode_work(tmp_path):
    scenario = tmp_path / ODD_NAME
    scenario.write_text((SCENARIOS / 'open_room.yaml').read_text())
    assert _check(scenario).returncode == 0
    out = tmp_path / "plan: #1 'a'.json"
    r = _plan(scenario, '--out', out, '--quiet')
    assert r.returncode == 0, r.stderr
    assert json.loads(out.read_text())['status'] == 'found'


def test_a_node_reads_an_odd_scenario_name_from_its_ros_arguments(ros_domain, tmp_path):
    """./transport run and launch hand the scenario's path to every node as a
    parameter; a name YAML would read as a mapping or a comment still arrives."""
    from ros_harness import executable
    from transport_common.ros.qos import PLAN_QOS
    from transport_common.system import system_nodes
    from transport_msgs.msg import CellPlan
    scenario = tmp_path / ODD_NAME
    scenario.write_text((SCENARIOS / 'open_room.yaml').read_text())
    planner = system_nodes(str(scenario), 2)[0]
    proc = ros_domain.start([executable('planner'), *planner.ros_arguments()], 'planner',
                            tmp_path)
    probe = ros_domain.node()
    plans = []
    probe.create_subscription(CellPlan, '/plan', plans.append, PLAN_QOS)
    probe.wait_for(lambda: plans, 120, 'the plan')
    assert plans[0].status == CellPlan.STATUS_FOUND and plans[0].scenario == 'open_room'
    assert proc.stop() == 0, proc.output()


@pytest.mark.parametrize('sig,code', [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_an_interrupted_plan_says_so_in_one_line_and_writes_nothing(tmp_path, sig, code):
    out = tmp_path / 'plan.json'
    # The warehouse by the paper's search alone: seconds of work to interrupt.
    proc = subprocess.Popen([sys.executable, '-m', 'transport_planner.cli',
                             str(SCENARIOS / 'warehouse.yaml'), '--out', str(out),
                             '--figure', str(tmp_path / 'plan.png'), '--witness-attempts', '0'],
                            cwd=REPO, stderr=subprocess.PIPE, text=True)
    first = proc.stderr.readline()          # the limits line: planning has begun
    assert first.startswith('plan: warehouse'), first
    proc.stderr.readline()                  # and a progress line: inside the search
    proc.send_signal(sig)
    rest = proc.stderr.read()
    assert proc.wait(timeout=60) == code
    assert 'Traceback' not in rest, rest
    lines = [ln for ln in rest.splitlines() if not ln.startswith('plan: ') or 'interrupted' in ln]
    assert lines == [lines[0]] and 'interrupted' in lines[0], rest
    assert list(tmp_path.iterdir()) == []


def test_run_interruptible_gives_the_shells_codes(capsys):
    import os

    from transport_common.interrupts import run_interruptible

    def terminated():
        os.kill(os.getpid(), signal.SIGTERM)
        raise AssertionError('not reached: the signal interrupts')

    def interrupted():
        raise KeyboardInterrupt
    assert run_interruptible(terminated, 'check') == 143
    assert run_interruptible(interrupted, 'check') == 130
    assert run_interruptible(lambda: 0, 'check') == 0

    def reader_gone():
        raise BrokenPipeError
    assert run_interruptible(reader_gone, 'check') == 141
    assert capsys.readouterr().err.count('check: interrupted') == 2


def test_paths_are_relative_to_the_callers_directory(tmp_path):
    """./transport works from the project's directory, but a user's relative
    paths are read and written relative to their own."""
    (tmp_path / 'mine.yaml').write_text((SCENARIOS / 'open_room.yaml').read_text())
    r = subprocess.run([str(REPO / 'transport'), 'check', 'mine.yaml'], cwd=tmp_path,
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 0 and "scenario 'open_room' (mine.yaml)" in r.stdout, r.stderr


def test_env_runs_its_command_in_the_callers_directory(tmp_path):
    """`./transport env -- python analyse.py` finds the user's own file."""
    (tmp_path / 'analyse.py').write_text('import os, transport_common\nprint(os.getcwd())\n')
    r = subprocess.run([str(REPO / 'transport'), 'env', '--', 'python', 'analyse.py'],
                       cwd=tmp_path, capture_output=True, text=True, timeout=600)
    assert r.returncode == 0 and r.stdout.strip() == str(tmp_path), r.stderr
