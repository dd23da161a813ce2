"""The Jazzy node life cycle shared by every executable: init, build the node,
spin, and exit 0 on SIGINT/SIGTERM (further ones while shutting down are
ignored); exit 2 with one logged line for a refused parameter or scenario
(no traceback).

Stop signals are noted, never raised (transport_common.interrupts): rclpy's
handler wakes the executor and the spin loop ends; no KeyboardInterrupt
can land inside rclpy's C++ or half-build an executor.

SIGUSR1 writes every thread's Python stack to stderr (the node's log) and
changes nothing else: ``kill -USR1 PID`` shows where a node that does not
stop, or does not answer, is waiting."""
from __future__ import annotations

import faulthandler
import signal
from typing import Callable

import rclpy
from rclpy._rclpy_pybind11 import RCLError
from rclpy.executors import Executor, ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node

from transport_common.exit_codes import INVALID_INPUT as EXIT_INVALID_INPUT
from transport_common.exit_codes import OK as EXIT_OK
from transport_common.interrupts import StopRequests
from transport_common.parameters import ParameterError
from transport_common.plan import PlanError
from transport_common.scenario import ScenarioError

TAKE_FAILED = 'Unable to convert call argument'

# s: the longest one wait of the spin loop. One SIGINT can leave rclpy's
# executor waiting on a live context with nothing to wake it (a lone idle node
# in 2 of 30 runs here; a second SIGINT then ends it): its handler triggers the
# wait's guard condition and shuts the context down from its own thread, so a
# wait that begins in between sleeps on. Waking this often bounds how late a
# noted stop is acted on (tests/test_stop_requests.py), at a few microseconds
# a wait.
STOP_POLL_PERIOD = 0.25


def spin_once(executor: Executor, node: Node, timeout_sec: float | None = None) -> None:
    """One spin of ``executor``. A message the middleware fails to hand over
    (rclpy raises RuntimeError from the take, seen when a killed peer's
    participant is replaced) is dropped with an error on ``node``'s log: one
    lost sample must not bring a robot, or a run's observer, down."""
    try:
        executor.spin_once(timeout_sec=timeout_sec)
    except RCLError:
        raise
    except RuntimeError as exc:
        if TAKE_FAILED not in str(exc):
            raise
        node.get_logger().error(f'dropped a message that could not be taken: {exc}',
                                throttle_duration_sec=1.0)


def _spin(node: Node, stops: StopRequests, executor: Executor | None = None) -> None:
    """Spin ``executor`` (a new one if None) until shutdown or a stop signal
    (noticed within STOP_POLL_PERIOD)."""
    if stops or not rclpy.ok():
        return
    executor = SingleThreadedExecutor() if executor is None else executor
    executor.add_node(node)
    while rclpy.ok() and not stops:
        try:
            spin_once(executor, node, STOP_POLL_PERIOD)
        except RuntimeError:
            if rclpy.ok():
                raise
            return


def run_node(name: str, make_node: Callable[[], Node], args=None) -> int:
    """Run the node built by ``make_node`` until shutdown; return the exit code."""
    # Before rclpy.init: its handlers (SIGINT, SIGTERM) chain to these.
    stops = StopRequests().install((signal.SIGINT, signal.SIGTERM))
    faulthandler.register(signal.SIGUSR1, all_threads=True)
    rclpy.init(args=args)
    # The executor before the node: built once the node has said it is up, it
    # raced a SIGINT sent on that line (rclpy's handler shuts the context down
    # from its own thread), and its half-built guard conditions printed
    # tracebacks at exit (tests/test_node_signals.py failed so once here).
    executor = SingleThreadedExecutor()
    node = None
    code = EXIT_OK
    try:
        node = make_node()
        _spin(node, stops, executor)
        # A node that ended itself with a result says how (the simulator's
        # end_after_result on a plan not found: 3 or 4, as ./transport run).
        code = getattr(node, 'exit_code', EXIT_OK)
    except ExternalShutdownException:
        pass
    except RCLError:
        # A callback that was running while Ctrl-C shut the context down and then
        # published: part of shutting down, not an error. Anything else is.
        if rclpy.ok():
            raise
    except (ParameterError, ScenarioError, PlanError) as exc:
        rclpy.logging.get_logger(name).error(str(exc))
        code = EXIT_INVALID_INPUT
    finally:
        # Ctrl-C in a terminal reaches the whole process group and ros2 launch
        # forwards one more: a second SIGINT (or a SIGTERM) while the node
        # tears down changes nothing.
        stops.ignore()
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    return code
