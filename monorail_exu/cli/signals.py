"""SIGTERM as an interruption: a batch scheduler's or a service manager's stop request ends
a command as Ctrl-C does (nothing half-written, finished study tasks kept, one line), with
the shell's exit status for it, 128 + 15."""
from __future__ import annotations

import contextlib
import signal
import threading


class Terminated(KeyboardInterrupt):
    """Raised in the main thread when the process receives SIGTERM.

    A :class:`KeyboardInterrupt`, so that every place that stops cleanly on Ctrl-C (the
    staged output folders, the study's pool, the solver's pre-step) stops on it too.
    """

    signum = signal.SIGTERM


def _raise_terminated(signum, frame):
    raise Terminated()


@contextlib.contextmanager
def terminate_as_interrupt():
    """Within the block, SIGTERM raises :class:`Terminated` in the main thread (outside the
    main thread, where no handler can be installed, nothing changes); the previous handler
    is restored after it."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.signal(signal.SIGTERM, _raise_terminated)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


def interrupt_status(exc: KeyboardInterrupt) -> int:
    """The exit status of an interruption: 143 for SIGTERM, 130 for Ctrl-C."""
    return 128 + int(exc.signum) if isinstance(exc, Terminated) else 130
