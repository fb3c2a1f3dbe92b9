"""Issue 14's fuzz test: malformed scene and call-stream files, made by hypothesis from valid ones (a value
replaced by one no field takes, an unknown key, the text cut short, a byte that is not UTF-8, NaN, nesting too
deep, a huge value), fed to ``litmus shade`` and ``litmus probe``. Every one must be exit 2 with a short message
whose first line names the file, never a traceback, and all of them run in one process under a fixed
address-space limit (resource.setrlimit), the largest hostile inputs included."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

ROOT = Path(__file__).resolve().parents[1]
FILES = 1200  # malformed files generated; each goes to shade and to probe
MEMORY_LIMIT = 2 << 30  # bytes of address space for the process that reads them all
MAX_MESSAGE = 4000  # characters of stderr, whatever the input

SCENES = [json.loads(p.read_text()) for p in sorted((ROOT / "examples").glob("*.json"))]
STREAMS = [
    {"format": "litmus-calls", "version": 1, "name": "a lit triangle", "calls": [
        ["glViewport", 0, 0, 64, 64], ["glEnable", "GL_LIGHTING"], ["glEnable", "GL_LIGHT0"],
        ["glPushMatrix"], ["glRotatef", 30, 0, 1, 0], ["glLightfv", "GL_LIGHT0", "GL_POSITION", [1, 2, 3, 1]],
        ["glPopMatrix"], ["glBegin", "GL_TRIANGLES"], ["glNormal3f", 0, 0, 1], ["glVertex3f", -0.5, -0.5, 0],
        ["glMaterialfv", "GL_FRONT", "GL_DIFFUSE", [1, 0, 0, 1]], ["glVertex3f", 0.5, -0.5, 0],
        ["glVertex3f", 0, 0.5, 0], ["glEnd"], ["glGetMaterialfv", "GL_FRONT", "GL_DIFFUSE"], ["glGetError"]]},
    {"format": "litmus-calls", "version": 1, "calls": [
        ["glEnable", "GL_LIGHTING"], ["glEnable", "GL_LIGHT0"], ["glEnableClientState", "GL_VERTEX_ARRAY"],
        ["glVertexPointer", 3, "GL_FLOAT", 0, [[0, 0, 0], [1, 0, 0], [0, 1, 0]]],
        ["glDrawElements", "GL_TRIANGLES", 3, "GL_UNSIGNED_INT", [0, 1, 2]], ["glNewList", 1, "GL_COMPILE"],
        ["glBegin", "GL_TRIANGLES"], ["glVertex3f", 0, 0, 0], ["glEnd"], ["glEndList"], ["glCallList", 1],
        ["glMaterialf", "GL_FRONT", "GL_SHININESS", 10], ["glGetLightfv", "GL_LIGHT0", "GL_POSITION"]]},
]
FREE_TEXT = {"name", "comment"}  # a call stream's free-form fields: any string is valid there


def _paths(value: Any, path: tuple = ()) -> list[tuple]:
    """Every place in the JSON data (dict values, list items), each list's first few items only; not a call's
    name (an unknown name is a valid unmodelled call) nor a stream's free text."""
    out = [path] if path else []
    if isinstance(value, dict):
        for k, v in value.items():
            if k not in FREE_TEXT or "calls" not in value:
                out += _paths(v, (*path, k))
    elif isinstance(value, list):
        for i, v in enumerate(value[:4]):
            if not (len(path) == 2 and path[0] == "calls" and i == 0):
                out += _paths(v, (*path, i))
    return out


def _replaced(data: Any, path: tuple, new: Any) -> Any:
    data = json.loads(json.dumps(data))
    node = data
    for key in path[:-1]:
        node = node[key]
    node[path[-1]] = new
    return data


def _nested(depth: int) -> Any:
    value: Any = [1]
    for _ in range(depth):
        value = [value]
    return value


# Values no field of either format takes, wherever they go (not null, a boolean or a plain number: those are
# some field's value). 1e39 is beyond float32 (every scene number is one), not a format error in a stream.
ANY_FIELD_REJECTS = st.one_of(
    st.text(max_size=20).map(lambda t: "\u2603 not a value " + t), st.just({"\u2603": 1}),
    st.integers(10, 900).map(_nested), st.just("x" * 200_000), st.just([["\u2603"]] * 50))
SCENE_FIELD_REJECTS = st.one_of(ANY_FIELD_REJECTS, st.sampled_from([1e39, -1e39, 10**400, 3.5e38]))


@st.composite
def malformed(draw: st.DrawFn) -> tuple[str, bytes]:
    """(how it was broken, the file's bytes)."""
    data = draw(st.sampled_from(SCENES + STREAMS))
    stream = "calls" in data
    how = draw(st.sampled_from(["replace", "replace", "replace", "unknown key", "cut", "not utf-8", "nan", "deep",
                                "arity" if stream else "huge number"]))
    paths = _paths(data)
    if how == "replace":
        path = draw(st.sampled_from(paths))
        data = _replaced(data, path, draw(ANY_FIELD_REJECTS if stream else SCENE_FIELD_REJECTS))
    elif how == "unknown key":
        objects = [()] + [p for p in paths if isinstance(_get(data, p), dict)]
        where = draw(st.sampled_from(objects))
        key = "\u2603" + draw(st.text(max_size=10))
        data = _replaced(data, (*where, key), draw(st.integers())) if where else {**data, key: 1}
    elif how == "nan":
        numbers = [p for p in paths if isinstance(_get(data, p), (int, float)) and not isinstance(_get(data, p), bool)]
        data = _replaced(data, draw(st.sampled_from(numbers)), draw(st.sampled_from([float("nan"), float("inf")])))
    elif how == "arity":
        k = draw(st.integers(0, len(data["calls"]) - 1))
        call = data["calls"][k]
        data = _replaced(data, ("calls", k), call[:-1] if len(call) > 1 and draw(st.booleans()) else [*call, 7])
    elif how == "huge number":
        path = draw(st.sampled_from([p for p in paths if isinstance(_get(data, p), (int, float))]))
        data = _replaced(data, path, HUGE)
    text = json.dumps(data).encode()
    if how == "huge number":  # written as text: past 4300 digits Python will not make the int
        text = text.replace(json.dumps(HUGE).encode(), b"9" * draw(st.integers(310, 6000)))
    if how == "cut":
        text = text[:draw(st.integers(0, len(text) - 1))]
    elif how == "not utf-8":
        at = draw(st.integers(0, len(text)))
        text = text[:at] + draw(st.sampled_from([b"\xff", b"\x80", b"\xc3(", b"\xed\xa0\x80", b"\xf8\x88"])) + text[at:]
    elif how == "deep":
        opener = draw(st.sampled_from([b"[", b'{"a": ', b"[{\"b\": "]))
        text = opener * draw(st.integers(1001, 200_000))
    return how, text


HUGE = "\u2603 a number of hundreds of digits"


def _get(data: Any, path: tuple) -> Any:
    for key in path:
        data = data[key]
    return data


@pytest.fixture(scope="module")
def malformed_files(tmp_path_factory: pytest.TempPathFactory) -> list[tuple[str, Path]]:
    """FILES malformed files, written by hypothesis."""
    folder = tmp_path_factory.mktemp("malformed")
    files: list[tuple[str, Path]] = []

    @settings(max_examples=FILES, database=None, deadline=None,
              suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large, HealthCheck.large_base_example])
    @given(malformed())
    def generate(case: tuple[str, bytes]) -> None:
        how, text = case
        path = folder / f"{len(files)}.json"
        path.write_bytes(text)
        files.append((how, path))

    generate()
    return files


HOSTILE = {  # the largest inputs, each beyond what any scene needs
    "100 MB string under an unknown key": lambda: json.dumps({"version": 1, "junk": "x" * 100_000_000}).encode(),
    "100,000 nested [": lambda: b"[" * 100_000,
    "10 MB of nested objects": lambda: b'{"a": ' * 2_000_000,
    "a number of 100,000 digits": lambda: b'{"version": 1, "lights": [{"index": 0, "spot_exponent": 1'
                                          + b"0" * 100_000 + b"}]}",
    "a million numbers under an unknown key": lambda: json.dumps({"version": 1, "junk": [0.5] * 1_000_000}).encode(),
    "a call with a 20 MB enum": lambda: json.dumps({"format": "litmus-calls", "version": 1,
                                                    "calls": [["glEnable", "GL_" + "X" * 20_000_000]]}).encode(),
}

CHILD = """
import io, json, resource, sys, contextlib
resource.setrlimit(resource.RLIMIT_AS, ({limit}, resource.getrlimit(resource.RLIMIT_AS)[1]))
from conformance.commands import main
out = []
for path in json.load(open(sys.argv[1])):
    for command in (["shade"], ["probe", "--backend", "oracle"]):
        stdout, stderr = io.StringIO(), io.StringIO()
        with contextlib.redirect_stdout(stdout), contextlib.redirect_stderr(stderr):
            try:
                code = main([*command, path])
            except SystemExit as exc:
                code = exc.code
            except BaseException as exc:
                code = "raised " + type(exc).__name__ + ": " + str(exc)[:300]
        out.append({{"path": path, "command": command[0], "code": code, "stdout": stdout.getvalue()[:200],
                    "stderr": stderr.getvalue()[:{max_message} + 1]}})
json.dump(out, open(sys.argv[2], "w"))
"""


def _run_limited(paths: list[Path], tmp_path: Path) -> list[dict[str, Any]]:
    """litmus shade and litmus probe on every file, in one process whose address space is MEMORY_LIMIT."""
    listing, results = tmp_path / "files.json", tmp_path / "results.json"
    listing.write_text(json.dumps([str(p) for p in paths]))
    proc = subprocess.run([sys.executable, "-c", CHILD.format(limit=MEMORY_LIMIT, max_message=MAX_MESSAGE),
                           str(listing), str(results)], cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr[-3000:]
    return json.loads(results.read_text())


def _problems(results: list[dict[str, Any]], how: dict[str, str]) -> list[str]:
    bad = []
    for r in results:
        first = r["stderr"].split("\n", 1)[0]
        ok = (r["code"] == 2 and not r["stdout"] and first.startswith(f"litmus: {r['path']}: ")
              and "Traceback" not in r["stderr"] and len(r["stderr"]) <= MAX_MESSAGE
              and all(len(line) <= 600 for line in r["stderr"].splitlines()))
        if not ok:
            bad.append(f"{how.get(r['path'], '?')}: {r['command']} {r['path']} -> {r['code']!r}: "
                       f"{r['stderr'][:300]!r} {r['stdout'][:100]!r}")
    return bad


def test_every_malformed_file_is_exit_2_with_a_message_under_a_memory_limit(
        malformed_files: list[tuple[str, Path]], tmp_path: Path) -> None:
    assert len(malformed_files) >= 1000
    how = {str(p): h for h, p in malformed_files}
    results = _run_limited([p for _, p in malformed_files], tmp_path)
    assert len(results) == 2 * len(malformed_files)
    bad = _problems(results, how)
    assert not bad, f"{len(bad)} of {len(results)}:\n" + "\n".join(bad[:20])
    kinds = {h for h, _ in malformed_files}
    assert {"replace", "unknown key", "cut", "not utf-8", "nan", "deep"} <= kinds


def test_the_largest_hostile_inputs_are_refused_in_bounded_memory(tmp_path: Path) -> None:
    paths = []
    for k, make in enumerate(HOSTILE.values()):
        paths.append(tmp_path / f"hostile-{k}.json")
        paths[-1].write_bytes(make())
    how = {str(p): name for p, name in zip(paths, HOSTILE, strict=True)}
    bad = _problems(_run_limited(paths, tmp_path), how)
    assert not bad, "\n".join(bad)
