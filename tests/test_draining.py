"""A draining subscription reads a burst in one callback: a flood on /ready
cannot keep a robot's announcement waiting until it is pushed out
(transport_common/ros/draining.py)."""
import time

from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy

from transport_common.ros.draining import create_draining_subscription
from transport_msgs.msg import Ready

BURST = 200
QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=BURST + 50,
                 reliability=ReliabilityPolicy.RELIABLE)


def _burst_then_one_spin(ros_domain, subscribe) -> list[int]:
    """The cell indices one spin of a reader hands its callback after a burst
    of BURST messages has reached its history."""
    sender, reader = ros_domain.node('sender'), ros_domain.node('reader')
    watcher = ros_domain.node('watcher')
    got: list[int] = []
    watched: list[int] = []
    sub = subscribe(reader, lambda m: got.append(m.cell_index))
    watcher.create_subscription(Ready, '/test/burst', lambda m: watched.append(1), QOS)
    pub = sender.create_publisher(Ready, '/test/burst', QOS)
    sender.wait_for(lambda: pub.get_subscription_count() == 2, 30.0, 'both readers to match')
    reader.wait_for(lambda: sub.get_publisher_count() == 1, 30.0, 'the sender to match')
    for k in range(BURST):
        pub.publish(Ready(robot_id=0, cell_index=k))
    # The reader must not spin before the burst is in its history: a second
    # reader of the same writer, spun, tells when the burst has been sent out
    # (the writer is reliable; the reader's own copy follows within moments).
    watcher.wait_for(lambda: len(watched) == BURST, 30.0, 'the burst at the watcher')
    time.sleep(0.2)
    reader.executor_.spin_once(timeout_sec=5.0)
    return got


def test_one_spin_reads_the_whole_burst_in_order(ros_domain):
    got = _burst_then_one_spin(ros_domain, lambda node, cb: create_draining_subscription(
        node, Ready, '/test/burst', cb, QOS, limit=QOS.depth))
    assert got == list(range(BURST))


def test_the_limit_bounds_one_callback(ros_domain):
    got = _burst_then_one_spin(ros_domain, lambda node, cb: create_draining_subscription(
        node, Ready, '/test/burst', cb, QOS, limit=9))
    assert got == list(range(10))


def test_a_plain_subscription_reads_one(ros_domain):
    # What the draining is for: rclpy's executor takes one message per wait.
    got = _burst_then_one_spin(ros_domain, lambda node, cb: node.create_subscription(
        Ready, '/test/burst', cb, QOS))
    assert got == [0]
