"""The processes a ``litmus run`` started, read from /proc (Linux): what a signal must reach at once.

pytest-xdist starts its workers through execnet, which runs each as ``python -c "<execnet's bootstrap line>"``
and keeps no public handle on the process. A run stopped by a signal ends them itself, at once: left to xdist,
the controller asks each worker to finish its current test and waits up to 10 s before it kills it, and a test
waiting on a hung GL worker does not finish.
"""

from __future__ import annotations

import contextlib
import os
import signal
from pathlib import Path

EXECNET_BOOTSTRAP = b"import sys;exec(eval(sys.stdin.readline()))"
"""What execnet's popen gateways run (execnet.gateway_io.popen_bootstrapline): how an xdist worker is told."""


def children(pid: int) -> list[int]:
    """The running processes whose parent is ``pid`` (none where /proc is not there)."""
    found = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except (OSError, IndexError):
            continue
        if len(fields) > 1 and fields[1] == str(pid) and fields[0] != "Z":
            found.append(int(stat.parent.name))
    return found


def xdist_workers(pid: int) -> list[int]:
    """The xdist workers ``pid`` started (its children that run execnet's bootstrap)."""
    workers = []
    for child in children(pid):
        with contextlib.suppress(OSError):
            if EXECNET_BOOTSTRAP in Path(f"/proc/{child}/cmdline").read_bytes():
                workers.append(child)
    return workers


def kill_xdist_workers(signum: int) -> None:
    """``signals.on_signal`` callback of a run's controller: SIGKILL every xdist worker of this process. Each
    worker's GL workers die with it (PR_SET_PDEATHSIG), and every record a worker wrote is already on disk (a
    torn last line is skipped when the results are read)."""
    for worker in xdist_workers(os.getpid()):
        with contextlib.suppress(ProcessLookupError, PermissionError):
            os.kill(worker, signal.SIGKILL)
