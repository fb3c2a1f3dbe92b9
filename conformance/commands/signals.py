"""SIGTERM and SIGHUP end a command the way Ctrl-C does: as a KeyboardInterrupt, so every ``finally`` runs
(the backend's worker is closed, the report is written) and the exit status says which signal it was.

``timeout`` and CI runners send SIGTERM, a closed terminal SIGHUP; left to their default action they would end
litmus at once, with no cleanup. The worker dies with litmus in any case (PR_SET_PDEATHSIG, worker.py).

A signal is never lost. Python runs the handler in whatever frame is executing, and where that frame is a
callback whose exceptions Python only prints ("Exception ignored in ..."; hypothesis's garbage-collector
callback is one), the Interrupted it raised would vanish and the command would carry on. ``install`` also
hooks ``sys.unraisablehook``: an Interrupted swallowed there is delivered again, by the same signal sent to
this process once the callback has returned, so it is raised in the ordinary code that runs next.

``on_signal`` callbacks run inside the handler, before the exception is raised: ``litmus run`` uses one to pass
the signal on to its xdist workers at once, so none of them waits on a GL worker while the run shuts down.
"""

from __future__ import annotations

import os
import signal
import sys
import threading
from collections.abc import Callable
from types import FrameType

HANDLED = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)


class Interrupted(KeyboardInterrupt):
    """A command stopped by a signal; ``signum`` says which."""

    def __init__(self, signum: int):
        super().__init__(signal.Signals(signum).name)
        self.signum = signum


received: list[int] = []
"""The signals received by this process, in order (the first is what the run reports)."""


_callbacks: list[Callable[[int], None]] = []
_redelivering = threading.Event()


def on_signal(callback: Callable[[int], None]) -> Callable[[], None]:
    """Call ``callback(signum)`` on each handled signal, before the Interrupted is raised (it must be quick and
    must not raise). Returns the function that removes it again."""
    _callbacks.append(callback)
    return lambda: _callbacks.remove(callback) if callback in _callbacks else None


def _raise(signum: int, frame: FrameType | None) -> None:
    redelivered = _redelivering.is_set()
    _redelivering.clear()
    if not redelivered:  # a signal sent again after a swallowed Interrupted is not a second signal
        received.append(signum)
        for callback in list(_callbacks):
            try:
                callback(signum)
            except Exception as exc:  # a callback's failure must not keep the signal from ending the command
                print(f"litmus: while handling {signal.Signals(signum).name}: {type(exc).__name__}: {exc}",
                      file=sys.stderr)
    raise Interrupted(signum)


def _unraisable(unraisable: sys.UnraisableHookArgs, previous: Callable[[sys.UnraisableHookArgs], object]) -> None:
    """An Interrupted raised inside a callback that cannot propagate it: send the signal again (from a thread, so
    the handler runs in the main thread's next ordinary frame, not in this hook); anything else as before."""
    exc = unraisable.exc_value
    if isinstance(exc, Interrupted):
        _redelivering.set()
        threading.Timer(0.01, os.kill, (os.getpid(), exc.signum)).start()
        return
    previous(unraisable)


def install() -> dict[int, object]:
    """Handle SIGINT, SIGTERM and SIGHUP by raising Interrupted (where a signal is not ignored already: ``nohup``
    leaves SIGHUP ignored, and that choice stands). Returns the handlers replaced, for ``restore``."""
    if threading.current_thread() is not threading.main_thread():
        return {}
    received.clear()  # a new command: signals an earlier main() in this process received are not its own
    _redelivering.clear()
    previous: dict[int, object] = {}
    for signum in HANDLED:
        handler = signal.getsignal(signum)
        if handler is not signal.SIG_IGN:
            previous[signum] = handler
            signal.signal(signum, _raise)
    hook = sys.unraisablehook
    previous[UNRAISABLE] = hook
    sys.unraisablehook = lambda unraisable: _unraisable(unraisable, hook)
    return previous


UNRAISABLE = -1
"""``install``'s key for the ``sys.unraisablehook`` it replaced."""


def restore(previous: dict[int, object]) -> None:
    """Put back the handlers ``install`` replaced (``main`` called in-process, as the tests do, leaves none)."""
    for signum, handler in previous.items():
        if signum == UNRAISABLE:
            sys.unraisablehook = handler  # type: ignore[assignment]
        else:
            signal.signal(signum, handler)  # type: ignore[arg-type]


def first_signal() -> int | None:
    return received[0] if received else None


def exit_status(signum: int | None) -> int:
    """The shell's convention, 128 + the signal's number (130 for SIGINT, 143 for SIGTERM, 129 for SIGHUP)."""
    return 128 + (signum if signum is not None else signal.SIGINT)


def name(signum: int | None) -> str:
    return signal.Signals(signum).name if signum is not None else "SIGINT"
