"""Stop signals, two ways.

- The one-shot commands (``check``, ``plan``) are interrupted where they
  are: one line saying so and the shell's exit code (130, 143), never a
  traceback. Their outputs are written atomically
  (transport_common.plan.write_atomic), so an interrupted command leaves no
  half-written file.
- Whatever spins rclpy (the nodes, ``run``, ``serve``) only notes them
  (StopRequests) and acts between spins: an exception raised from a signal
  handler lands wherever the main thread is, and inside rclpy's C++ it comes
  out as a pybind11 RuntimeError from a take of a message, or as an executor
  half built, with a traceback either way (each seen in CI)."""
from __future__ import annotations

import os
import signal
import sys
from typing import Callable, Sequence

from transport_common.exit_codes import INTERRUPTED, TERMINATED

BROKEN_PIPE = 141     # 128 + SIGPIPE, as a shell reports a tool whose reader left


class Terminated(BaseException):
    """SIGTERM, raised where the main thread is (as KeyboardInterrupt is for SIGINT)."""


def _raise_terminated(signum, frame) -> None:
    raise Terminated()


def run_interruptible(main: Callable[[], int], prog: str) -> int:
    """``main()``'s exit code, or 130 / 143 with ``prog: interrupted`` on stderr."""
    previous = signal.signal(signal.SIGTERM, _raise_terminated)
    # Ctrl-C interrupts even where SIGINT was inherited as ignored (a command
    # started in the background by a script): Python then installs no handler.
    signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        return main()
    except BrokenPipeError:
        # The reader went away (`./transport check ... | head -1`): as a shell
        # tool, quietly, with the code a SIGPIPE would give; stdout is pointed
        # at /dev/null so that the interpreter's final flush cannot fail again.
        try:
            devnull = os.open(os.devnull, os.O_WRONLY)
            os.dup2(devnull, sys.stdout.fileno())
        except (OSError, ValueError, AttributeError):
            pass
        return BROKEN_PIPE
    except KeyboardInterrupt:
        code, why = INTERRUPTED, 'Ctrl-C'
    except Terminated:
        code, why = TERMINATED, 'SIGTERM'
    finally:
        signal.signal(signal.SIGTERM, previous)
    print(f'{prog}: interrupted ({why}); nothing more written', file=sys.stderr, flush=True)
    return code


STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)


class StopRequests:
    """The stop signals received, in order, by name ('SIGINT', ...).

    ``install`` replaces the handlers of ``signals`` by one that only notes
    them (Ctrl-C then stops even where SIGINT was inherited as ignored).
    Installed before ``rclpy.init`` of the default context, rclpy's own
    handler (which shuts the context down) still runs first and chains to
    this one. ``ignore`` makes further ones change nothing, for tearing
    down."""

    def __init__(self) -> None:
        self.names: list[str] = []
        self._signals: tuple[int, ...] = ()

    def install(self, signals: Sequence[int] = STOP_SIGNALS) -> 'StopRequests':
        self._signals = tuple(signals)
        for sig in self._signals:
            signal.signal(sig, self._note)
        return self

    def _note(self, signum: int, _frame) -> None:
        self.names.append(signal.Signals(signum).name)

    @property
    def first(self) -> str | None:
        """The first stop signal's name, or None while there was none."""
        return self.names[0] if self.names else None

    def __bool__(self) -> bool:
        return bool(self.names)

    def ignore(self) -> None:
        for sig in self._signals:
            signal.signal(sig, signal.SIG_IGN)
