"""The executables start, load their scenario, and stop properly:
exit 0 on SIGINT, exit 2 with one error line for refused input."""
import pytest

from ros_harness import executable
from scenario_fixtures import SCENARIOS

WAREHOUSE = str(SCENARIOS / 'warehouse.yaml')


@pytest.mark.parametrize('exe,args,ready_text', [
    ('robot', ['-p', 'robot_id:=1', '-p', f'scenario:={WAREHOUSE}'], 'robot_1 of scenario'),
    ('sim', ['-p', 'scenario:=warehouse'], "scenario 'warehouse'"),
])
def test_node_exits_0_on_sigint(ros_domain, tmp_path, exe, args, ready_text):
    proc = ros_domain.start([executable(exe), '--ros-args', *args], exe, tmp_path)
    proc.wait_for_output(ready_text, timeout=30)
    assert proc.stop() == 0, proc.output()


@pytest.mark.parametrize('exe,args,error_text', [
    ('robot', ['-p', 'robot_id:=7', '-p', 'scenario:=warehouse'], 'has 2 robots'),
    ('robot', ['-p', 'robot_id:=-1', '-p', 'scenario:=warehouse'],
     'robot_id: -1 is outside the range'),
    ('robot', ['-p', 'scenario:=/no/such/file.yaml'], 'cannot read file'),
    ('sim', [], 'parameter scenario is required'),
    ('sim', ['-p', 'scenario:=warehouse', '-p', 'control_period:=0.0001'],
     'control_period: 0.0001 is outside the range'),
    ('sim', ['-p', 'scenario:=warehouse', '-p', 'mode:=fast'], 'mode'),
    ('planner', ['-p', 'scenario:=warehouse', '-p', 'time_limit:=-1.0'],
     'time_limit: -1.0 is outside the range'),
    ('robot', ['-p', 'scenario:=warehouse', '-p', 'state_timeout:=nan'], 'state_timeout'),
])
def test_node_refuses_bad_input_with_exit_2(ros_domain, tmp_path, exe, args, error_text):
    proc = ros_domain.start([executable(exe), '--ros-args', *args], exe, tmp_path)
    assert proc.wait(timeout=30) == 2, proc.output()
    out = proc.output()
    assert error_text in out, out
    assert 'Traceback' not in out
