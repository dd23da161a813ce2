"""Every transport_msgs type crosses DDS between two separate processes."""
import sys

from helpers.every_message import samples

from ros_harness import REPO
from transport_common.ros.qos import PLAN_QOS


def test_every_custom_message_crosses_processes(ros_domain, tmp_path):
    expected = samples()
    publisher = ros_domain.start([sys.executable, str(REPO / 'tests/helpers/every_message.py')],
                                 'publisher', tmp_path)
    probe = ros_domain.node()
    received = {}
    for name, msg in expected.items():
        probe.create_subscription(type(msg), f'/test/{name}',
                                  lambda m, n=name: received.setdefault(n, m), PLAN_QOS)
    probe.wait_for(lambda: len(received) == len(expected), 30.0,
                   f'all of {sorted(expected)}; got {sorted(received)}')
    for name, msg in expected.items():
        assert received[name] == msg, name
    assert list(received['CellPlan'].cells[0].region[0].holes[0].x) == [0.5, 0.5, 1.0]
    assert publisher.stop() == 0
