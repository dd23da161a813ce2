"""Outputs that cannot destroy anything: ./transport plan and run refuse, before
any work, an output equal to an input, a device or FIFO, a directory where a
file is meant, system and home directories, and directories of other files."""
from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from scenario_fixtures import SCENARIOS
from transport_common.outputs import RUN_MARKER, OutputError, check_output_file, check_run_directory

OUTPUTS = ('metrics.json', 'plan.json', 'run.mcap')


def _plan(*args, cwd=None):
    return subprocess.run([sys.executable, '-m', 'transport_planner.cli', *args, '--quiet'],
                          capture_output=True, text=True, timeout=120, cwd=cwd)


def test_output_file_checks(tmp_path):
    scenario = tmp_path / 's.yaml'
    scenario.write_text('x')
    fifo = tmp_path / 'fifo'
    os.mkfifo(fifo)
    cases = {'': 'an empty path', str(scenario): 'an input of this command',
             str(tmp_path): 'is a directory', str(fifo): 'not a regular file',
             str(tmp_path / 'no' / 'plan.json'): 'does not exist',
             '/proc/self/plan.json': 'under /proc', '/dev/null': 'under /dev'}
    for value, message in cases.items():
        with pytest.raises(OutputError, match=message):
            check_output_file('--out', value, (scenario,))
    assert check_output_file('--out', str(tmp_path / 'plan.json'), (scenario,)).name == 'plan.json'


def test_run_directory_checks(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / 'other').mkdir()
    (tmp_path / 'other' / 'thesis.tex').write_text('precious')
    previous = tmp_path / 'previous'
    previous.mkdir()
    (previous / RUN_MARKER).touch()
    (previous / 'metrics.json').write_text('{}')
    bad_logs = tmp_path / 'bad_logs'
    bad_logs.mkdir()
    (bad_logs / 'logs').write_text('a file')
    metrics_dir = tmp_path / 'metrics_dir'
    (metrics_dir / 'metrics.json').mkdir(parents=True)
    (tmp_path / 'afile').write_text('x')
    cases = {'/': 'the root directory', '.': 'the current directory',
             str(Path.home()): 'the home directory', 'other': 'holds other files',
             'afile': 'not a directory', 'afile/run': 'is not a directory',
             'bad_logs': 'logs there is not a directory',
             'metrics_dir': 'metrics.json there is a directory', '/proc/x': 'under /proc'}
    for value, message in cases.items():
        with pytest.raises(OutputError, match=message):
            check_run_directory(value, OUTPUTS)
    for value in ('new', 'new/deeper', 'previous'):
        check_run_directory(value, OUTPUTS)
    empty = tmp_path / 'empty'
    empty.mkdir()
    check_run_directory('empty', OUTPUTS)


def test_plan_refuses_to_overwrite_its_scenario_and_leaves_it_intact(tmp_path):
    scenario = tmp_path / 'open_room.yaml'
    scenario.write_text((SCENARIOS / 'open_room.yaml').read_text())
    before = scenario.read_bytes()
    proc = _plan(str(scenario), '--out', str(scenario))
    assert proc.returncode == 2 and 'an input of this command' in proc.stderr, proc.stderr
    assert scenario.read_bytes() == before
    assert 'Traceback' not in proc.stderr


@pytest.mark.parametrize('target', ['fifo', 'dir', 'figure-is-out'])
def test_plan_refuses_bad_outputs_before_planning(tmp_path, target):
    # The warehouse would take seconds to plan: the refusal must come first.
    out = tmp_path / 'plan.json'
    extra = []
    if target == 'fifo':
        os.mkfifo(out)
    elif target == 'dir':
        out.mkdir()
    else:
        extra = ['--figure', str(out)]
    proc = _plan(str(SCENARIOS / 'warehouse.yaml'), '--out', str(out), *extra)
    assert proc.returncode == 2, proc.stderr
    assert 'plan:' not in proc.stderr      # no progress line: nothing was planned
    assert 'Traceback' not in proc.stderr


def test_run_refuses_the_current_directory_and_bad_flags_write_nothing(tmp_path):
    run = [sys.executable, '-m', 'transport_system.run', str(SCENARIOS / 'open_room.yaml')]
    proc = subprocess.run(run + ['--out', '.'], capture_output=True, text=True, timeout=120,
                          cwd=tmp_path)
    assert proc.returncode == 2 and 'the current directory' in proc.stderr, proc.stderr
    proc = subprocess.run(run + ['--out', str(tmp_path / 'r'), '--planner-time-limit', '-1'],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2 and not (tmp_path / 'r').exists()


def test_a_short_run_plays_in_real_time_and_a_long_one_lasts_30_s():
    from transport_system.video import VIDEO_LENGTH, speedup_for
    assert speedup_for(4.3) == 1.0 and speedup_for(VIDEO_LENGTH) == 1.0
    assert 90.0 / speedup_for(90.0) == pytest.approx(VIDEO_LENGTH)
