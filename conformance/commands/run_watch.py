"""The watcher of a ``litmus run``: when the run dies without finishing (SIGKILL, the OOM killer, a power cut of
the process), it brings the report up to date with everything recorded and marks the run as killed.

A run's own process cannot write its report after SIGKILL, so without this the report on disk would show the
last rewrite, possibly far behind ``results.jsonl``. ``start`` spawns ``python -m
conformance.commands.run_watch DIR`` in a session of its own (a kill of the run's process group does not reach
it), holding the read end of a pipe and the report directory's lock. A run that ends (finished, failed,
interrupted) says so with ``done``; when the pipe closes without that, the run is dead: the watcher waits until
no process is still appending to the results (xdist workers), sets run.json's state to "killed" (where it still
says "running"), rewrites the report and exits, which releases the lock. It costs one idle process per run.
"""

from __future__ import annotations

import contextlib
import json
import os
import subprocess
import sys
import time
from pathlib import Path

DONE = b"d"
SETTLE_S = 0.6  # the results unchanged this long: nothing is writing to them any more
SETTLE_LIMIT_S = 10.0


class Watcher:
    """The parent's end: the watcher process and the pipe it waits on."""

    def __init__(self, proc: subprocess.Popen, fd: int):
        self.proc = proc
        self.fd: int | None = fd

    def done(self) -> None:
        """The run has ended and written its own report: the watcher exits without touching it."""
        if self.fd is None:
            return
        with contextlib.suppress(OSError):
            os.write(self.fd, DONE)
        with contextlib.suppress(OSError):
            os.close(self.fd)
        self.fd = None
        with contextlib.suppress(subprocess.TimeoutExpired):
            self.proc.wait(timeout=5)


def start(report_dir: Path, lock_fd: int | None = None) -> Watcher | None:
    """Start the watcher of a run writing into ``report_dir`` (None where it cannot start: the run goes on)."""
    read_end, write_end = os.pipe()
    keep = (read_end,) if lock_fd is None else (read_end, lock_fd)
    try:
        proc = subprocess.Popen([sys.executable, "-m", "conformance.commands.run_watch", str(report_dir),
                                 "--fd", str(read_end)], pass_fds=keep, start_new_session=True,
                                stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL)
    except OSError:
        os.close(read_end)
        os.close(write_end)
        return None
    os.close(read_end)
    return Watcher(proc, write_end)


def _results_size(report_dir: Path) -> tuple[int, ...]:
    sizes = []
    for path in sorted(report_dir.glob("results*.jsonl")):
        with contextlib.suppress(OSError):
            sizes.append(path.stat().st_size)
    return tuple(sizes)


def _settle(report_dir: Path) -> None:
    """Wait until no process has appended to the results for SETTLE_S (at most SETTLE_LIMIT_S)."""
    deadline = time.monotonic() + SETTLE_LIMIT_S
    last, since = _results_size(report_dir), time.monotonic()
    while time.monotonic() < deadline:
        time.sleep(0.1)
        now = _results_size(report_dir)
        if now != last:
            last, since = now, time.monotonic()
        elif time.monotonic() - since >= SETTLE_S:
            return


def mark_killed(report_dir: Path) -> None:
    """run.json's state "running" becomes "killed", with when the last result was written."""
    path = report_dir / "run.json"
    try:
        meta = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return
    if not isinstance(meta, dict) or meta.get("state") not in (None, "running"):
        return
    stamps = [p.stat().st_mtime for p in report_dir.glob("results*.jsonl")]
    meta.update(state="killed", ended=max(stamps) if stamps else time.time(), killed_seen=time.time())
    tmp = path.with_name(f".run.json.{os.getpid()}.tmp")
    tmp.write_text(json.dumps(meta, indent=1), encoding="utf-8")
    os.replace(tmp, path)


def watch(report_dir: Path, fd: int) -> int:
    """Wait for the run to say it is done; if it dies first, bring its report up to date."""
    try:
        said = os.read(fd, 1)
    except OSError:
        said = b""
    if said == DONE:
        return 0
    _settle(report_dir)
    mark_killed(report_dir)
    from conformance.report import write_report

    try:
        write_report(report_dir)
    except Exception as exc:  # nobody is left to tell but the terminal, if it is still there
        print(f"litmus: the run in {report_dir} was killed and its report could not be rewritten: "
              f"{type(exc).__name__}: {exc}", file=sys.stderr)
        return 1
    return 0


def main(argv: list[str] | None = None) -> int:
    import argparse

    parser = argparse.ArgumentParser(description="litmus run's watcher (started by litmus run, not by hand)")
    parser.add_argument("report_dir", type=Path)
    parser.add_argument("--fd", type=int, required=True)
    args = parser.parse_args(argv)
    return watch(args.report_dir, args.fd)


if __name__ == "__main__":
    sys.exit(main())
