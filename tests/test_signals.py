"""A signal is never lost: an Interrupted raised where Python cannot propagate it (a garbage-collector callback,
as hypothesis installs one) is delivered again in the code that runs next. Each case runs in a process of its
own, since signal handlers belong to a process's main thread."""

from __future__ import annotations

import subprocess
import sys
import textwrap
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

SWALLOWED = textwrap.dedent("""
    import gc, os, signal, sys, threading, time
    from conformance.commands import signals

    def slow_callback(phase, info):  # the signal lands while this runs: its exception cannot leave it
        if phase == "start":
            time.sleep(1.0)

    {install}
    gc.callbacks.append(slow_callback)
    threading.Timer(0.2, os.kill, (os.getpid(), signal.SIGTERM)).start()
    try:
        gc.collect()
        time.sleep({wait_s})  # only a redelivered signal ends this early
        print("carried on")
    except signals.Interrupted as exc:
        print(f"interrupted by {{signals.name(exc.signum)}}; received {{signals.received}}")
""")


def run_script(install: str, wait_s: float) -> subprocess.CompletedProcess:
    code = SWALLOWED.format(install=install, wait_s=wait_s)
    return subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, timeout=300,
                          env={"PATH": "/usr/bin:/bin", "PYTHONPATH": str(ROOT)})


def test_an_interrupt_swallowed_by_a_gc_callback_is_delivered_again() -> None:
    proc = run_script("previous = signals.install()", wait_s=120)
    assert proc.stdout.strip() == f"interrupted by SIGTERM; received [{15}]", (proc.stdout, proc.stderr[-2000:])
    assert "Exception ignored" not in proc.stderr, proc.stderr[-2000:]


def test_without_the_hook_python_swallows_it() -> None:
    """The case the hook exists for: with the handler alone, the Interrupted vanishes in the callback."""
    proc = run_script("previous = signals.install(); sys.unraisablehook = sys.__unraisablehook__", wait_s=2)
    assert "Exception ignored" in proc.stderr and "Interrupted: SIGTERM" in proc.stderr, proc.stderr[-2000:]
    assert proc.stdout.strip() == "carried on", proc.stdout
