"""A subscription that empties its history each time it is served.

rclpy's executors take one message per subscription per wait: a node that
waits a few hundred times a second reads a topic at most that often. A
flood faster than that on /ready (docs/robustness.md, "Hostile inputs")
keeps the reader's KEEP_LAST history full, and the oldest message, which
may be a robot's one genuine announcement, is pushed out before it is read.
Measured here: the simulator's recorder lost 151 of 6860 flooded messages
with the machine idle, and under load a robot's announcement with them.
Taking every waiting message in one callback reads the topic as fast as
the callback runs."""
from __future__ import annotations

import inspect
from typing import Any, Callable

from rclpy.node import Node
from rclpy.qos import QoSProfile
from rclpy.subscription import Subscription

from transport_common.ros.interfaces import READY
from transport_common.ros.qos import ready_sub_qos
from transport_msgs.msg import Ready


def create_draining_subscription(node: Node, msg_type: Any, topic: str,
                                 callback: Callable[..., None], qos: QoSProfile,
                                 limit: int) -> Subscription:
    """A subscription of ``node`` on ``topic`` whose callback, once the
    executor hands it a message, also takes up to ``limit`` more already
    waiting in its history, in order of arrival. The bound keeps a flood
    from starving the node's other callbacks; a ``limit`` of the history's
    depth empties it. ``callback`` takes the message, or, as with rclpy,
    the message and its info when it has two parameters."""
    subscription: Subscription | None = None
    with_info = len(inspect.signature(callback).parameters) >= 2

    def take_more() -> None:
        for _ in range(limit):
            assert subscription is not None
            with subscription.handle:
                taken = subscription.handle.take_message(subscription.msg_type,
                                                         subscription.raw)
            if taken is None:
                return
            if with_info:
                callback(*taken)
            else:
                callback(taken[0])

    def on_message(msg) -> None:
        callback(msg)
        take_more()

    def on_message_info(msg, info) -> None:
        callback(msg, info)
        take_more()

    # The take is the one the executor itself makes (Executor._take_subscription);
    # rclpy, like take_more, passes the info to a callback of two parameters.
    served: Callable[..., None] = on_message_info if with_info else on_message
    subscription = node.create_subscription(msg_type, topic, served, qos)
    return subscription


def create_ready_subscription(node: Node, callback: Callable[[Any], None],
                              n_robots: int) -> Subscription:
    """/ready as every reader takes it (robots, the simulator's recording,
    the planner serving goals, a run's observer): ``ready_sub_qos`` and
    drained to its depth at each callback."""
    qos = ready_sub_qos(n_robots)
    return create_draining_subscription(node, Ready, READY, callback, qos, limit=qos.depth)
