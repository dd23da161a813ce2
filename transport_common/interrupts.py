"""Ctrl-C and SIGTERM for the one-shot commands (``check``, ``plan``): one
line saying so and the shell's exit code (130, 143), never a traceback.
Their outputs are written atomically (transport_common.plan.write_atomic),
so an interrupted command leaves no half-written file."""
from __future__ import annotations

import os
import signal
import sys
from typing import Callable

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
