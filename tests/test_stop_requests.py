"""Stop signals noted, never raised (transport_common.interrupts.StopRequests):
what every program that spins rclpy relies on to end cleanly on Ctrl-C."""
import os
import signal
import subprocess
import sys

from transport_common.interrupts import StopRequests


def _restoring(signals):
    saved = {sig: signal.getsignal(sig) for sig in signals}

    def restore():
        for sig, handler in saved.items():
            signal.signal(sig, handler)
    return restore


def test_a_stop_signal_is_noted_in_order_and_raises_nothing():
    restore = _restoring((signal.SIGINT, signal.SIGTERM))
    try:
        stops = StopRequests().install((signal.SIGINT, signal.SIGTERM))
        assert not stops and stops.first is None
        os.kill(os.getpid(), signal.SIGTERM)
        os.kill(os.getpid(), signal.SIGINT)
        assert stops and stops.names == ['SIGTERM', 'SIGINT'] and stops.first == 'SIGTERM'
        stops.ignore()
        os.kill(os.getpid(), signal.SIGINT)
        assert stops.names == ['SIGTERM', 'SIGINT']
    finally:
        restore()


# Installed before rclpy.init, rclpy's own handler still shuts the default
# context down (so a blocked spin wakes and rclpy.ok() turns false) and then
# chains to ours: the runner's loop ends with no KeyboardInterrupt anywhere.
CHAINED = """
import os, signal, threading, time
import rclpy
from rclpy._rclpy_pybind11 import RCLError
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from transport_common.interrupts import StopRequests
stops = StopRequests().install((signal.SIGINT, signal.SIGTERM))
rclpy.init()
node = rclpy.create_node('stop_requests_probe')
executor = SingleThreadedExecutor()
executor.add_node(node)
def interrupt():
    time.sleep(0.3)
    for _ in range(3):
        os.kill(os.getpid(), signal.SIGINT)
        time.sleep(0.01)
threading.Thread(target=interrupt, daemon=True).start()
try:
    while rclpy.ok() and not stops:
        executor.spin_once()          # blocks: only the shutdown can wake it
except ExternalShutdownException:
    pass
except RCLError:
    # The signal landed between rclpy.ok() and the wait set's creation: the
    # context was already shut down (runner.py handles it the same way).
    if rclpy.ok():
        raise
print('ended', stops.first, rclpy.ok(), flush=True)
"""


def test_rclpy_still_shuts_down_and_chains_to_the_noting_handler():
    proc = subprocess.run([sys.executable, '-c', CHAINED], capture_output=True, text=True,
                          timeout=60)
    assert proc.returncode == 0, proc.stderr
    assert 'ended SIGINT False' in proc.stdout, proc.stdout + proc.stderr
    assert 'Traceback' not in proc.stderr and 'KeyboardInterrupt' not in proc.stderr


# The stop noted while the executor waits and nothing wakes it: what one SIGINT
# can leave when rclpy's handler wakes the wait before it shuts the context
# down (transport_common/ros/runner.py, STOP_POLL_PERIOD). The runner's loop
# must still end, and soon.
LOST_WAKE = """
import signal, threading, time
import rclpy
from transport_common.interrupts import StopRequests
from transport_common.ros import runner
rclpy.init()
node = rclpy.create_node('lost_wake_probe')
stops = StopRequests()
def note_without_waking():
    time.sleep(0.3)
    stops._note(signal.SIGINT, None)   # noted; no guard condition, no shutdown
threading.Thread(target=note_without_waking, daemon=True).start()
t0 = time.monotonic()
runner._spin(node, stops)
print(f'ended after {time.monotonic() - t0:.2f} s, context up: {rclpy.ok()}', flush=True)
"""


def test_a_stop_noted_while_nothing_wakes_the_wait_still_ends_the_spin():
    proc = subprocess.run([sys.executable, '-c', LOST_WAKE], capture_output=True, text=True,
                          timeout=60)
    assert proc.returncode == 0, proc.stderr
    assert 'context up: True' in proc.stdout, proc.stdout + proc.stderr
    seconds = float(proc.stdout.split('ended after ')[1].split(' s')[0])
    assert seconds < 0.3 + 5.0, proc.stdout
