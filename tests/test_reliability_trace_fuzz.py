"""Issue 21's hostile inputs for ``litmus trace`` and call streams, on real apitrace and Mesa.

- corrupted ``.trace`` files (cut at several lengths, bytes flipped, empty, not a trace, a directory, missing),
  each read under a fixed address-space limit: exit 2 with one line naming the file, and an earlier report
  in ``--report`` left as it was; or, where apitrace still reads a valid trace out of it, a judged run;
- C programs that crash, fail, hang, never swap or draw nothing: one line each, every process they started
  gone (a hang is stopped at ``--trace-timeout`` with its Xvfb), and a trace with nothing judged never a pass;
- a traced program of about 10^5 GL calls judged within generous time and memory bounds;
- call streams of 10^6 calls, display lists chained 10^4 deep, a list that calls itself, a list bomb:
  through ``litmus shade`` and ``litmus probe --backend osmesa-llvmpipe``, bounded or refused with the limit.

Every command runs as its own process (``python -m conformance.commands``), as a user runs it.
"""

from __future__ import annotations

import json
import math
import os
import random
import shutil
import subprocess
import sys
import time
import uuid
from pathlib import Path
from typing import Any

import pytest

from conformance.trace import programs
from oracle.calls import CallStream, call, stream_from_json
from oracle.glstate import (
    MAX_EXECUTED_CALLS,
    MAX_LIST_NESTING,
    MAX_STREAM_CALLS,
    Machine,
    execute,
    executed_calls,
)
from oracle.glstate.state import GLState

ROOT = Path(__file__).resolve().parents[1]
HOSTILE = ROOT / "tests" / "hostile_programs"
QUAD = ROOT / "tests" / "programs" / "quad.c"
MEMORY_LIMIT = 3 << 30  # bytes of address space for litmus reading a corrupted trace (apitrace's own cap: 4 GiB)
COMMAND_TIMEOUT = 600  # seconds: a wedged command fails the test instead of hanging it

pytestmark = pytest.mark.skipif(any(shutil.which(t) is None for t in ("gcc", "apitrace", "xvfb-run", "xauth")),
                                reason="needs gcc, apitrace and xvfb-run (.ci/setup installs them)")

LIMITED = """
import resource, sys
resource.setrlimit(resource.RLIMIT_AS, ({limit}, resource.getrlimit(resource.RLIMIT_AS)[1]))
from conformance.commands import main
sys.exit(main(sys.argv[1:]))
"""


def litmus(*args: str, memory: int | None = None, env: dict[str, str] | None = None) -> subprocess.CompletedProcess:
    """``litmus ARGS`` in a fresh process (under an address-space limit of ``memory`` bytes, if given)."""
    code = LIMITED.format(limit=memory) if memory else "import sys; from conformance.commands import main; " \
        "sys.exit(main(sys.argv[1:]))"
    return subprocess.run([sys.executable, "-c", code, *args], cwd=ROOT, capture_output=True, text=True,
                          timeout=COMMAND_TIMEOUT, env=env)


def one_line_error(proc: subprocess.CompletedProcess, path: Path | str) -> str:
    """The one line a refused input gets: exit 2, nothing on stdout, one line naming the file, no traceback."""
    assert proc.returncode == 2, (proc.returncode, proc.stdout[-500:], proc.stderr[-2000:])
    assert "Traceback" not in proc.stderr, proc.stderr[-3000:]
    lines = proc.stderr.splitlines()
    assert len(lines) == 1 and len(lines[0]) <= 600, proc.stderr[-2000:]
    assert lines[0].startswith((f"litmus trace: {path}: ", f"litmus: {path}: ")), lines[0]
    return lines[0]


def earlier_report(folder: Path) -> dict[str, bytes]:
    """A report folder as an earlier run left it: its results, page and a build; what it holds, by path."""
    (folder / "build" / "old").mkdir(parents=True)
    (folder / "results.jsonl").write_text('{"type": "run", "backend": "earlier"}\n')
    (folder / "index.html").write_text("<html>an earlier run</html>")
    (folder / "build" / "old" / "old.trace").write_bytes(b"at earlier")
    return contents(folder)


def contents(folder: Path) -> dict[str, bytes]:
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()}


# ----------------------------------------------------------------------------------------------------------
# corrupted traces


@pytest.fixture(scope="module")
def quad_trace(tmp_path_factory: pytest.TempPathFactory) -> bytes:
    """tests/programs/quad.c built and traced once: a real two-frame trace to break."""
    out = tmp_path_factory.mktemp("quad")
    return programs.trace(programs.build(QUAD, out), out).read_bytes()


def corrupted(good: bytes) -> dict[str, bytes]:
    """The good trace cut at several lengths and with bytes flipped (a fixed seed), by what was done."""
    rng = random.Random(21)
    out = {f"cut at {n}": good[:n] for n in (2, 64, len(good) // 2, len(good) - 1)}
    for k in range(4):
        data = bytearray(good)
        for _ in range(1 + 4 * k):
            at = rng.randrange(2, len(data))  # the header's magic kept: the rest is apitrace's to read
            data[at] ^= 1 << rng.randrange(8)
        out[f"{1 + 4 * k} byte(s) flipped"] = bytes(data)
    out["random bytes after the magic"] = good[:2] + rng.randbytes(4000)
    return out


def test_corrupted_traces_are_refused_in_one_line_or_judged_never_a_traceback(quad_trace: bytes,
                                                                             tmp_path: Path) -> None:
    cases = corrupted(quad_trace)
    refused = judged = 0
    for k, (how, data) in enumerate(cases.items()):
        path, report = tmp_path / f"case{k}.trace", tmp_path / f"report{k}"
        path.write_bytes(data)
        before = earlier_report(report)
        proc = litmus("trace", str(path), "--backend", "oracle", "--no-frames", "--report", str(report),
                      memory=MEMORY_LIMIT)
        assert "Traceback" not in proc.stderr + proc.stdout, (how, proc.stderr[-3000:])
        if proc.returncode == 2:
            line = one_line_error(proc, path)
            assert contents(report) == before, f"{how}: {line}: the earlier report changed"
            refused += 1
        else:  # apitrace read a valid trace out of it: judged like any, and reported
            assert proc.returncode in (0, 1), (how, proc.returncode, proc.stderr[-2000:])
            assert "litmus trace: 1 trace(s)" in proc.stdout, (how, proc.stdout[-1000:])
            judged += 1
    assert refused >= len(cases) // 2, (refused, judged)  # most corruptions are not a trace any more


@pytest.mark.parametrize("make, why", [
    (lambda p: p.write_bytes(b""), "not an apitrace trace (no trace header) nor a C program (.c)"),
    (lambda p: p.write_bytes(b"#!/bin/sh\necho not a trace\n"), "not an apitrace trace (no trace header) nor a C "
                                                                "program (.c)"),
    (lambda p: p.mkdir(), "is a directory: an apitrace trace or a C program (.c) was expected"),
    (lambda p: None, "no such file"),
])
def test_an_empty_file_a_non_trace_a_directory_and_a_missing_path_are_one_line(tmp_path: Path, make: Any,
                                                                               why: str) -> None:
    path, report = tmp_path / "input.trace", tmp_path / "report"
    make(path)
    before = earlier_report(report)
    assert one_line_error(litmus("trace", str(path), "--report", str(report)), path) == \
        f"litmus trace: {path}: {why}"
    assert contents(report) == before


# ----------------------------------------------------------------------------------------------------------
# programs that crash, fail, hang, never swap, draw nothing


def processes_marked(mark: str) -> list[str]:
    """Every live process whose environment holds ``LITMUS_TEST_MARK=mark``: what a litmus run left behind."""
    found = []
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                if f"LITMUS_TEST_MARK={mark}".encode() in (entry / "environ").read_bytes().split(b"\0"):
                    command = (entry / "cmdline").read_bytes().replace(b"\0", b" ")[:200]
                    found.append(f"{entry.name}: {command!r}")
            except OSError:  # ended meanwhile, or not ours to read
                continue
    return found


def traced(program: str, tmp_path: Path, *extra: str) -> tuple[subprocess.CompletedProcess, dict[str, bytes], Path]:
    """``litmus trace`` of a hostile program with an earlier report in --report; what the report held before;
    asserts that no process the run started outlives it."""
    report = tmp_path / f"report-{program}"
    before = earlier_report(report)
    mark = uuid.uuid4().hex
    proc = litmus("trace", str(HOSTILE / f"{program}.c"), "--backend", "oracle", "--no-frames", "--report",
                  str(report), *extra, env={**os.environ, "LITMUS_TEST_MARK": mark})
    assert processes_marked(mark) == []
    return proc, before, report


@pytest.mark.parametrize("program, says", [
    ("crash", "tracing crash: the program crashed: SIGSEGV (signal 11) before it ended; litmus judges only a "
              "program that runs to its end"),
    ("fails", "tracing fails: the program exited with status 3 (its last words: 'fails: no configuration file'); "
              "litmus judges only a program that ends with status 0"),
])
def test_a_program_that_crashes_or_fails_is_exit_2_in_one_line(program: str, says: str, tmp_path: Path) -> None:
    proc, before, report = traced(program, tmp_path)
    line = one_line_error(proc, HOSTILE / f"{program}.c")
    assert says in line
    assert contents(report) == before


def test_a_program_that_draws_nothing_is_not_a_pass(tmp_path: Path) -> None:
    proc, _, report = traced("nodraw", tmp_path)
    assert proc.returncode == 1, proc.stdout + proc.stderr
    (said,) = [ln for ln in proc.stderr.splitlines() if "nothing to judge" in ln]
    assert "make no draw" in said and "never a pass" in said
    assert "0 of 0 lit draws judged" in proc.stdout
    assert (report / "index.html").is_file()


def test_lit_draws_judged_are_counted_with_their_causes_and_min_judged_fails_partial_coverage(tmp_path: Path) -> None:
    proc, _, report = traced("partial", tmp_path)
    assert proc.returncode == 0, proc.stdout + proc.stderr  # one lit draw judged: a pass, with the rest counted
    assert "1 of 3 lit draws judged (not judged: glColor3ubv" in proc.stdout and ": 2 draws)" in proc.stdout
    (trace,) = [json.loads(ln) for ln in (report / "results.jsonl").read_text().splitlines()
                if json.loads(ln)["type"] == "trace"]
    assert trace["coverage"]["lit"] == 3 and trace["coverage"]["judged"] == 1
    assert list(trace["coverage"]["causes"].values()) == [2]
    page = (report / "traces" / "partial.html").read_text()
    assert 'data-lit="3" data-lit-judged="1"' in page
    strict, _, _ = traced("partial", tmp_path / "strict", "--min-judged", "0.5")
    assert strict.returncode == 1
    assert "1 of 3 lit draws judged (33.3%), below --min-judged 0.5" in strict.stderr
    bad, before, again = traced("partial", tmp_path / "bad", "--min-judged", "1.5")
    assert bad.returncode == 2
    assert bad.stderr.strip() == "litmus trace: --min-judged 1.5: must be a fraction from 0 to 1"
    assert contents(again) == before


def test_a_program_that_hangs_is_stopped_at_the_time_limit_with_its_x_server(tmp_path: Path) -> None:
    limit = 3.0
    start = time.monotonic()
    proc, before, report = traced("hang", tmp_path, "--trace-timeout", f"{limit:g}")  # no process outlives it
    seconds = time.monotonic() - start
    line = one_line_error(proc, HOSTILE / "hang.c")
    assert f"tracing hang: the program did not end within {limit:g} s (does it hang?), so it was stopped with " \
           "its X server" in line
    assert seconds >= limit and contents(report) == before


def test_a_program_that_never_swaps_is_judged_as_one_frame_and_says_it_has_none(tmp_path: Path) -> None:
    proc, _, report = traced("noswap", tmp_path)
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert proc.stderr.splitlines() == [f"litmus trace: {HOSTILE / 'noswap.c'}: no frame: the trace has no frame end "
                                        "(glXSwapBuffers), so its draws are judged as one frame and no pixel is"]
    records = [json.loads(line) for line in (report / "results.jsonl").read_text().splitlines()]
    cases = [r for r in records if r["type"] == "case"]
    assert len(cases) == 2 and {r["status"] for r in cases} == {"pass"}  # the triangle, both vertex probes
    assert (report / "build" / "noswap" / "noswap.trace").is_file()


# ----------------------------------------------------------------------------------------------------------
# a trace of 10^5 calls

# Measured on a 2-core machine (docs/traces.md#limits): the ~10^5-call trace in 17 s wall, its largest process
# at 0.17 GB. The bounds are several times that, so that a machine five times slower still holds them.
MANY_CALLS_SECONDS = 150.0
MANY_CALLS_MAX_RSS = 1 << 30  # bytes, the largest process of the run (litmus, its GL worker, apitrace, Xvfb)
MANY_CALLS_MEMORY_LIMIT = 8 << 30  # address space of each process of the run (llvmpipe reserves much of it)


def timed(args: list[str], memory: int, tmp_path: Path) -> tuple[int, str, str, float, int]:
    """``litmus ARGS`` in a fresh process under an address-space limit: (exit status, stdout, stderr, seconds,
    bytes of the largest process: it or any process it waited for, as wait4 reports)."""
    out, err = tmp_path / "stdout", tmp_path / "stderr"
    start = time.monotonic()
    with out.open("w") as stdout, err.open("w") as stderr:
        proc = subprocess.Popen([sys.executable, "-c", LIMITED.format(limit=memory), *args], cwd=ROOT,
                                stdout=stdout, stderr=stderr)
        _, status, usage = os.wait4(proc.pid, 0)
        proc.returncode = os.waitstatus_to_exitcode(status)
    seconds = time.monotonic() - start
    print(f"\nlitmus {' '.join(args[:3])} ...: {seconds:.1f} s, largest process {usage.ru_maxrss / 1024:.0f} MiB")
    return proc.returncode, out.read_text(), err.read_text(), seconds, usage.ru_maxrss * 1024


@pytest.mark.alone
def test_a_trace_of_10_5_calls_is_judged_within_bounded_time_and_memory(tmp_path: Path) -> None:
    report = tmp_path / "report"
    code, _, err, seconds, rss = timed(["trace", str(HOSTILE / "many_calls.c"), "--backend", "osmesa-llvmpipe",
                                        "--report", str(report)], MANY_CALLS_MEMORY_LIMIT, tmp_path)
    assert code == 0, err[-3000:]
    records = [json.loads(line) for line in (report / "results.jsonl").read_text().splitlines()]
    trace = next(r for r in records if r["type"] == "trace")
    assert 95_000 <= trace["calls"] <= 105_000 and len(trace["frames"]) == 4
    draws = [r for r in records if r["type"] == "case" and r.get("draw") is not None]
    assert len(draws) == 2 * 40 and {r["status"] for r in draws} <= {"pass", "ambiguous"}  # 40 strips
    assert seconds < MANY_CALLS_SECONDS and rss < MANY_CALLS_MAX_RSS, (seconds, rss)


# ----------------------------------------------------------------------------------------------------------
# call streams: 10^6 calls, lists nested 10^4 deep, a list that calls itself, a list bomb


def stream_file(path: Path, calls: list[list[Any]], name: str = "") -> Path:
    path.write_text(json.dumps({"format": "litmus-calls", "version": 1, "name": name, "calls": calls}))
    return path


TRIANGLE = [["glBegin", "GL_TRIANGLES"], ["glNormal3f", 0, 0, 1], ["glVertex3f", -0.5, -0.5, 0],
            ["glVertex3f", 0.5, -0.5, 0], ["glVertex3f", 0, 0.5, 0], ["glEnd"]]
LIT = [["glViewport", 0, 0, 64, 64], ["glEnable", "GL_LIGHTING"], ["glEnable", "GL_LIGHT0"]]
CHAIN = 10_000  # lists in the chain, list k calling list k + 1
DRAWN_IN = (30, 70)  # the chain's lists that draw: list 70 is past GL_MAX_LIST_NESTING (64), so never runs


def nesting_calls() -> list[list[Any]]:
    """Display lists chained CHAIN deep, each turning the modelview 1 degree; a list that calls itself after a
    triangle and a 5 degree turn; glNewList nested CHAIN deep (every one after the first an error, as is every
    glEndList after the first); and the modelview read after each."""
    calls = [*LIT]
    for k in range(1, CHAIN + 1):
        calls += [["glNewList", k, "GL_COMPILE"], ["glRotatef", 1, 0, 0, 1],
                  *(TRIANGLE if k in DRAWN_IN else []), ["glCallList", k + 1], ["glEndList"]]
    calls += [["glCallList", 1], *TRIANGLE, ["glGetFloatv", "GL_MODELVIEW_MATRIX"], ["glLoadIdentity"]]
    selfcall = CHAIN + 1
    calls += [["glNewList", selfcall, "GL_COMPILE"], *TRIANGLE, ["glRotatef", 5, 0, 0, 1], ["glCallList", selfcall],
              ["glEndList"], ["glCallList", selfcall], ["glGetFloatv", "GL_MODELVIEW_MATRIX"], ["glLoadIdentity"]]
    calls += [["glNewList", CHAIN + 2 + k, "GL_COMPILE"] for k in range(CHAIN)]
    calls += [["glEndList"]] * CHAIN + [["glGetError"]]
    return calls


def test_lists_nested_past_the_limit_and_a_list_calling_itself_follow_mesa(tmp_path: Path) -> None:
    calls = nesting_calls()
    path = stream_file(tmp_path / "nesting.json", calls, "display lists nested past GL_MAX_LIST_NESTING")
    shaded = litmus("shade", "--compact", str(path))
    assert shaded.returncode == 0 and "Traceback" not in shaded.stderr, shaded.stderr[-3000:]
    out = json.loads(shaded.stdout)
    # the chain: lists 1..64 run (list 30 draws), list 65 on are ignored; then the top-level triangle; then the
    # list that calls itself runs 64 times, a triangle each
    assert len(out["draws"]) == 1 + 1 + MAX_LIST_NESTING
    turns = [q["value"] for q in out["queries"] if q["query"] == "glGetFloatv"]
    for value, degrees in zip(turns, (MAX_LIST_NESTING * 1, MAX_LIST_NESTING * 5), strict=True):
        assert value[0] == pytest.approx(math.cos(math.radians(degrees)), abs=1e-5)
    assert len(out["errors"]) == 2 * (CHAIN - 1)  # the nested glNewList and the extra glEndList
    probed = litmus("probe", "--backend", "osmesa-llvmpipe", str(path))
    assert "Traceback" not in probed.stderr, probed.stderr[-3000:]
    judged = json.loads(probed.stdout)
    assert probed.returncode == 0 and judged["verdict"] == "pass", (judged["verdict"], judged["detail"][:2000])
    assert len(judged["draws"]) == len(out["draws"])


def test_a_display_list_bomb_is_refused_with_the_limit(tmp_path: Path) -> None:
    calls = [*LIT]
    for k in range(1, MAX_LIST_NESTING + 1):  # list k calls list k + 1 twice: 2^64 runs of the last
        calls += [["glNewList", k, "GL_COMPILE"], ["glCallList", k + 1], ["glCallList", k + 1], ["glEndList"]]
    calls += [["glNewList", MAX_LIST_NESTING + 1, "GL_COMPILE"], *TRIANGLE, ["glEndList"], ["glCallList", 1]]
    path = stream_file(tmp_path / "bomb.json", calls)
    for command in (["shade"], ["probe", "--backend", "osmesa-llvmpipe"]):
        line = one_line_error(litmus(*command, str(path)), path)
        assert f"call stream too large: its display lists would have it execute more than " \
               f"{MAX_EXECUTED_CALLS:,} calls" in line and "MAX_EXECUTED_CALLS" in line


def _random_stream(rng: random.Random, n: int) -> list[Any]:
    """Calls from the alphabet that decides what a stream executes: list commands, Begin/End, a few others."""
    pick = [lambda: call("glNewList", rng.choice([0, 1, 2, 3]), rng.choice(["GL_COMPILE", "GL_COMPILE_AND_EXECUTE",
                                                                            "GL_POINTS"])),
            lambda: call("glEndList"), lambda: call("glCallList", rng.choice([1, 2, 3, 4])),
            lambda: call("glBegin", rng.choice(["GL_TRIANGLES", "GL_POINTS", "0x4008"])), lambda: call("glEnd"),
            lambda: call("glVertex3f", 0, 0, 0), lambda: call("glRotatef", 1, 0, 0, 1), lambda: call("glGetError"),
            lambda: call("glEnableClientState", "GL_VERTEX_ARRAY"), lambda: call("glFogf", 1, 2)]
    return [rng.choice(pick)() for _ in range(n)]


def test_executed_calls_predicts_what_the_machine_executes() -> None:
    machines: list[Machine] = []

    class Counted(Machine):
        def __init__(self, state: GLState) -> None:
            super().__init__(state)
            machines.append(self)

    rng = random.Random(6)
    streams = [stream_from_json({"format": "litmus-calls", "version": 1, "calls": nesting_calls()[:4000]})]
    streams += [CallStream(tuple(_random_stream(rng, rng.randrange(1, 60)))) for _ in range(400)]
    bombs = 0
    for stream in streams:
        if executed_calls(stream, 20_000) > 20_000:  # random lists calling each other: a bomb, refused
            bombs += 1
            with pytest.raises(ValueError, match="MAX_EXECUTED_CALLS"):
                execute(stream, machine_class=Counted)
            continue
        execute(stream, machine_class=Counted)
        assert executed_calls(stream) == machines[-1].executed, stream.calls
    assert bombs < len(streams) // 4
    assert executed_calls(streams[0], limit=10) == 11  # stops as soon as the count passes its limit


def lit_triangles(n: int) -> list[list[Any]]:
    """``n`` calls or a few more: draws of 166 lit triangles each (a glNormal3f and a glVertex3f a vertex), a
    turn between draws."""
    calls = [*LIT]
    while len(calls) < n:
        calls.append(["glBegin", "GL_TRIANGLES"])
        for k in range(166):
            for v in range(3):
                calls += [["glNormal3f", 0, 0, 1], ["glVertex3f", ((k * 7 + v) % 97) / 97 - 0.5, 0.3 * v - 0.4, 0]]
        calls += [["glEnd"], ["glRotatef", 1, 0, 0, 1]]
    return calls


# Measured on a 2-core machine (docs/call-streams.md#limits): 10^5 such calls cost litmus shade 3.9 s and 77 MB,
# litmus probe on osmesa-llvmpipe 9.5 s and 177 MB (10^6: 22 s, 0.47 GB and 58 s, 0.67 GB). The test runs half
# of 10^5 with bounds five or more times the measured cost.
STREAM_CALLS = 50_000
STREAM_BOUNDS = {"shade": (30.0, 1 << 30), "probe": (60.0, 1 << 30)}  # seconds, bytes of the largest process
STREAM_MEMORY_LIMIT = 8 << 30


@pytest.mark.alone
def test_a_stream_of_many_calls_is_shaded_and_probed_within_bounded_time_and_memory(tmp_path: Path) -> None:
    calls = lit_triangles(STREAM_CALLS)
    path = stream_file(tmp_path / "large.json", calls)
    for command in (["shade", "--compact"], ["probe", "--backend", "osmesa-llvmpipe"]):
        code, out, err, seconds, rss = timed([*command, str(path)], STREAM_MEMORY_LIMIT, tmp_path)
        assert code == 0 and "Traceback" not in err, err[-3000:]
        assert len(json.loads(out)["draws"]) == sum(c[0] == "glBegin" for c in calls)
        bound_s, bound_rss = STREAM_BOUNDS[command[0]]
        assert seconds < bound_s and rss < bound_rss, (command[0], seconds, rss)


def test_a_stream_past_the_call_limit_is_refused_naming_it(tmp_path: Path) -> None:
    path = stream_file(tmp_path / "million.json", [["glFlush"]] * (MAX_STREAM_CALLS + 1))
    for command in (["shade"], ["probe", "--backend", "osmesa-llvmpipe"]):
        assert one_line_error(litmus(*command, str(path), memory=MEMORY_LIMIT), path) == \
            f"litmus: {path}: call stream too large: {MAX_STREAM_CALLS + 1:,} calls: litmus runs at most " \
            f"{MAX_STREAM_CALLS:,} (oracle.glstate.MAX_STREAM_CALLS)"
