"""SIGTERM and SIGHUP end a command the way Ctrl-C does: as a KeyboardInterrupt, so every ``finally`` runs
(the backend's worker is closed, the report is written) and the exit status says which signal it was.

``timeout`` and CI runners send SIGTERM, a closed terminal SIGHUP; left to their default action they would end
litmus at once, with no cleanup. The worker dies with litmus in any case (PR_SET_PDEATHSIG, worker.py).
"""

from __future__ import annotations

import signal
from types import FrameType

HANDLED = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)


class Interrupted(KeyboardInterrupt):
    """A command stopped by a signal; ``signum`` says which."""

    def __init__(self, signum: int):
        super().__init__(signal.Signals(signum).name)
        self.signum = signum


received: list[int] = []
"""The signals received by this process, in order (the first is what the run reports)."""


def _raise(signum: int, frame: FrameType | None) -> None:
    received.append(signum)
    raise Interrupted(signum)


def install() -> dict[int, object]:
    """Handle SIGINT, SIGTERM and SIGHUP by raising Interrupted (where a signal is not ignored already: ``nohup``
    leaves SIGHUP ignored, and that choice stands). Returns the handlers replaced, for ``restore``."""
    import threading

    if threading.current_thread() is not threading.main_thread():
        return {}
    received.clear()  # a new command: signals an earlier main() in this process received are not its own
    previous = {}
    for signum in HANDLED:
        handler = signal.getsignal(signum)
        if handler is not signal.SIG_IGN:
            previous[signum] = handler
            signal.signal(signum, _raise)
    return previous


def restore(previous: dict[int, object]) -> None:
    """Put back the handlers ``install`` replaced (``main`` called in-process, as the tests do, leaves none)."""
    for signum, handler in previous.items():
        signal.signal(signum, handler)  # type: ignore[arg-type]


def first_signal() -> int | None:
    return received[0] if received else None


def exit_status(signum: int | None) -> int:
    """The shell's convention, 128 + the signal's number (130 for SIGINT, 143 for SIGTERM, 129 for SIGHUP)."""
    return 128 + (signum if signum is not None else signal.SIGINT)


def name(signum: int | None) -> str:
    return signal.Signals(signum).name if signum is not None else "SIGINT"
