"""The run's observer (transport_system/monitor.py) keeps every object state
it receives until the run takes them: ``./transport run`` judges the goal on
each one, not on whichever happens to be the latest when it looks (in real
time the object rings about the 1 cm/s of rest as it arrives, and a run that
looked only at the latest state missed the goal and ended stalled)."""
import time

from nav_msgs.msg import Odometry

from transport_common.ros import interfaces as topics
from transport_common.ros.qos import STATE_QOS
from transport_system.monitor import RunMonitor

BURST = 20     # states published while the monitor is not spinning
PERIOD = 0.01  # s of simulated time between them


def _state(i: int) -> Odometry:
    msg = Odometry()
    msg.header.frame_id = 'map'
    msg.header.stamp.sec, msg.header.stamp.nanosec = 3, int(i * PERIOD * 1e9)
    msg.pose.pose.position.x = 0.01 * i
    msg.pose.pose.orientation.w = 1.0
    return msg


def test_every_state_of_a_burst_is_kept_until_taken(ros_domain):
    monitor = ros_domain.keep(RunMonitor(ros_domain.context(), n_robots=2))
    sim = ros_domain.node('fake_sim')
    publisher = sim.create_publisher(Odometry, topics.OBJECT_ODOM, STATE_QOS)
    sim.wait_for(lambda: publisher.get_subscription_count() >= 1, 30.0, 'the monitor to match')
    for i in range(BURST):
        publisher.publish(_state(i))
    taken = []
    deadline = time.monotonic() + 10.0
    while len(taken) < BURST and time.monotonic() < deadline:
        monitor.spin_for(0.05)
        taken += monitor.take_states()
    assert [round(t - 3.0, 6) for t, _, _ in taken] == [round(i * PERIOD, 6) for i in range(BURST)]
    assert [round(float(pose[0]), 6) for _, pose, _ in taken] == \
        [round(0.01 * i, 6) for i in range(BURST)]
    assert monitor.take_states() == []            # taken once
    assert monitor.t is not None and abs(monitor.t - (3.0 + (BURST - 1) * PERIOD)) < 1e-9
