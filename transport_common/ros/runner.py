"""The Jazzy node life cycle shared by every executable: init, build the node,
spin, and exit 0 on SIGINT/SIGTERM (further ones while shutting down are
ignored); exit 2 with one logged line for a refused parameter or scenario
(no traceback)."""
from __future__ import annotations

import signal
from typing import Callable

import rclpy
from rclpy._rclpy_pybind11 import RCLError
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node

from transport_common.exit_codes import INVALID_INPUT as EXIT_INVALID_INPUT
from transport_common.exit_codes import OK as EXIT_OK
from transport_common.parameters import ParameterError
from transport_common.plan import PlanError
from transport_common.scenario import ScenarioError


def _spin(node: Node) -> None:
    """Spin until shutdown. A message the middleware fails to hand over (rclpy
    raises RuntimeError from the take, seen when a killed peer's participant
    is replaced) is dropped with an error: one lost sample must not bring a
    robot down."""
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    while rclpy.ok():
        try:
            executor.spin_once()
        except RCLError:
            raise
        except RuntimeError as exc:
            if not rclpy.ok():
                return
            if 'Unable to convert call argument' not in str(exc):
                raise
            node.get_logger().error(f'dropped a message that could not be taken: {exc}',
                                    throttle_duration_sec=1.0)


def run_node(name: str, make_node: Callable[[], Node], args=None) -> int:
    """Run the node built by ``make_node`` until shutdown; return the exit code."""
    rclpy.init(args=args)
    node = None
    code = EXIT_OK
    try:
        node = make_node()
        _spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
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
        # forwards one more: a second SIGINT (or a SIGTERM) while the node tears
        # down must not interrupt it with a KeyboardInterrupt traceback.
        _ignore_stop_signals()
        try:
            if node is not None:
                node.destroy_node()
            rclpy.try_shutdown()
        except KeyboardInterrupt:   # raised before the handlers were replaced
            pass
    return code


def _ignore_stop_signals() -> None:
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, signal.SIG_IGN)
