"""Ctrl-C as a terminal and ros2 launch deliver it: the signal reaches the
whole process group and launch forwards one more, so every node gets SIGINT
two or three times in quick succession, some while it is already tearing
down. Each node must still exit 0 without a traceback."""
import os
import signal
import time

import pytest

from ros_harness import executable
from scenario_fixtures import SCENARIOS

SCENARIO = str(SCENARIOS / 'open_room.yaml')
NODES = {
    'planner': ['planner', '-p', f'scenario:={SCENARIO}'],
    'robot': ['robot', '-p', f'scenario:={SCENARIO}', '-p', 'robot_id:=0'],
    # With a recording, tearing down takes a while (the MCAP file is finished).
    'sim': ['sim', '-p', f'scenario:={SCENARIO}', '-p', 'record:={record}'],
}
READY = {'planner': 'plan found', 'robot': 'waiting for the plan', 'sim': 'lockstep: waiting'}


@pytest.mark.parametrize('gaps', [(0.05,), (0.01, 0.01), (0.2, 0.0)],
                         ids=['twice-50-ms-apart', 'thrice-10-ms-apart', 'twice-200-ms-apart'])
@pytest.mark.parametrize('node', sorted(NODES))
def test_repeated_sigint_exits_cleanly(ros_domain, tmp_path, node, gaps):
    exe, *params = NODES[node]
    params = [p.format(record=tmp_path / 'run.mcap') for p in params]
    proc = ros_domain.start([executable(exe), '--ros-args', *params], node, tmp_path)
    proc.wait_for_output(READY[node], timeout=120)
    proc.popen.send_signal(signal.SIGINT)
    for gap in gaps:
        time.sleep(gap)
        if proc.popen.poll() is None:
            os.kill(proc.popen.pid, signal.SIGINT)
    assert proc.wait(timeout=30) == 0, proc.output()
    assert 'Traceback' not in proc.output() and 'KeyboardInterrupt' not in proc.output()
    if node == 'sim':
        assert (tmp_path / 'run.mcap').is_file()   # the recording was finished
