"""./transport plan: exit codes, outputs, and nothing written on invalid input."""
import json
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
