"""The reference fixtures: deterministic, equal to the committed set, agreeing with the oracle, judged the same
by litmus and by the numpy-only reference checker (on the oracle's outputs, perturbed ones and real Mesa's),
and bad fixtures are clear errors that lose nothing else."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from conformance.deviations.expectations import load_expectations
from conformance.fixtures.catalogue import catalogue
from conformance.fixtures.check import check_fixtures, compare_with_fresh, fresh_generation, obtained_path, write_set
from conformance.fixtures.store import FixtureError, load_fixture, read_index, round_up, sha256
from conformance.verdict.scene import expected_image, oracle_shading

ROOT = Path(__file__).resolve().parent.parent
COMMITTED = ROOT / "fixtures"
CHECKER = COMMITTED / "check_fixtures.py"
# a few fixtures of each kind: vertex and image, points and two-sided triangles, a flagged region, a deviation
SMALL = ("lecture/lit_sphere", "spot_cutoff/example-1", "two_sided/example-1", "two_sided/mesa-back-face-zero-"
         "shininess-lit-pow", "shading_interpolation/example-1", "hard_regions/spot_edge-0")


@pytest.fixture(scope="module")
def fresh() -> dict[str, bytes]:
    return fresh_generation()


def _run_checker(fixtures: Path, observed: Path) -> tuple[int, dict[tuple[str, str], str], str]:
    proc = subprocess.run([sys.executable, str(CHECKER), str(fixtures), str(observed), "--json"],
                          capture_output=True, text=True, timeout=120, env={**os.environ, "PYTHONPATH": ""},
                          cwd="/")
    verdicts = {}
    for line in proc.stdout.splitlines():
        r = json.loads(line)
        verdicts[(r["id"], r.get("probe", ""))] = r["status"] if "probe" in r else "bad fixture: " + r["detail"]
    return proc.returncode, verdicts, proc.stderr


def _litmus_verdicts(report: Path) -> dict[tuple[str, str], str]:
    out = {}
    for line in (report / "results.jsonl").read_text().splitlines():
        r = json.loads(line)
        if r.get("type") == "case":
            out[(r["test"].removeprefix("fixtures/"), r["probe"])] = r["status"]
    return out


_SMALL_FILES: dict[str, bytes] = {}


def _small_set(tmp: Path) -> Path:
    if not _SMALL_FILES:
        _SMALL_FILES.update(fresh_generation(SMALL))
    root = tmp / "fx"
    write_set(root, _SMALL_FILES)
    return root


def test_committed_fixtures_equal_a_fresh_generation(fresh) -> None:
    problems = compare_with_fresh(COMMITTED, fresh, write_obtained=False)
    assert not problems, "the committed fixtures differ from a fresh generation (see `litmus fixtures verify`):\n" + \
        "\n".join(problems[:20])


def test_generation_is_byte_identical_in_another_process(fresh) -> None:
    code = ("import sys, hashlib; from conformance.fixtures.check import fresh_generation; "
            f"f = fresh_generation({SMALL!r}); "
            "print('\\n'.join(k + ' ' + hashlib.sha256(v).hexdigest() for k, v in sorted(f.items())))")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, timeout=120,
                          env={**os.environ, "PYTHONHASHSEED": "12345"})
    assert proc.returncode == 0, proc.stderr
    theirs = dict(line.split(" ") for line in proc.stdout.splitlines())
    ours = fresh_generation(SMALL)
    assert theirs == {k: sha256(v) for k, v in ours.items()}
    assert all(fresh[k] == v for k, v in ours.items() if k != "index.json")  # a subset is the same bytes too


@pytest.mark.parametrize("ulps", [4, -4])
def test_a_few_ulps_of_float64_oracle_difference_change_no_stored_byte(fresh, monkeypatch, ulps: int) -> None:
    """What another CPU or libm may do to the float64 oracle (an ulp or a few in exp/log/pow, BLAS sums):
    simulated by moving every bound and envelope it returns by 4 ulps up or down; the outward rounding
    keeps every stored byte."""
    from dataclasses import replace

    import conformance.verdict.scene as judge

    real = judge.oracle_shading

    def nudged(scene):
        sh = real(scene)

        def face(f):
            keys = ("primary_error", "secondary_error", "primary_lo", "primary_hi", "secondary_lo", "secondary_hi")
            moved = {}
            for k in keys:
                x = getattr(f, k)
                # a value that is a short decimal in binary (0, 1 from clamping, 0.5 ...) comes from exact
                # arithmetic, the same on every machine: only the others move
                exact = round_up(np.nan_to_num(x), 6) == x
                moved[k] = np.where(exact, x, x * (1 + ulps * 2.0 ** -52))
            return replace(f, **moved)

        front = face(sh.front)
        return replace(sh, front=front, back=front if sh.back is sh.front else face(sh.back))

    monkeypatch.setattr(judge, "oracle_shading", nudged)
    nudged_files = fresh_generation()
    changed = [k for k in fresh if nudged_files[k] != fresh[k]]
    assert not changed, changed[:10]
    scene = catalogue()[1].scene
    assert np.any(nudged(scene).front.primary_error != real(scene).front.primary_error)  # the nudge is real


def test_index_lists_every_fixture_with_versions_and_the_set_stays_small() -> None:
    index = read_index(COMMITTED)
    assert [e["id"] for e in index["fixtures"]] == [s.id for s in catalogue()]
    total = sum(f["bytes"] for e in index["fixtures"] for f in e["files"].values())
    assert total < 5_000_000
    features = {e["feature"] for e in index["fixtures"]}
    from conformance.vocabulary import FEATURES, STREAM_FEATURES

    # every colour feature of scenes has fixtures; the fixture format holds no call streams yet
    assert set(FEATURES) - features == {"state_queries", "gl_errors", *STREAM_FEATURES}
    assert {"lecture/" + n for n in ("unlit_disk", "lit_sphere", "shiny_sphere", "emissive_sphere", "moving_light")} \
        <= {e["id"] for e in index["fixtures"]}


def test_float64_oracle_agrees_with_the_stored_mpmath_values() -> None:
    from oracle.bounds import FLOAT64
    from oracle.lighting import shade

    index = read_index(COMMITTED)
    checked = 0
    for entry in index["fixtures"]:
        data = load_fixture(COMMITTED, entry)
        sh = shade(data.scene, error_model=FLOAT64)
        flagged = np.zeros(len(data.expected), dtype=bool)
        for idx in (*data.flags.values(), *data.undefined.values()):
            flagged[idx] = True
        for f, face in enumerate(("front", "back")):
            of = sh.face(face)
            for c, (value, bound) in enumerate(((of.primary, of.primary_error), (of.secondary, of.secondary_error))):
                stored = data.expected[~flagged, f, c]
                allowed = bound[~flagged] + 4 * np.spacing(np.abs(stored))
                assert np.all(np.abs(value[~flagged] - stored) <= allowed), (data.id, face, c)
                checked += stored.size
        assert np.all(data.bound[~flagged] >= 0)
    assert checked > 10_000


def test_stored_images_are_the_judges_expected_images() -> None:
    for entry in read_index(COMMITTED)["fixtures"]:
        if "image" not in entry["probes"]:
            continue
        data = load_fixture(COMMITTED, entry)
        height, width = data.image.shape[:2]
        exp, lim, mask = expected_image(data.scene, width, height, data.shading(oracle_shading(data.scene)))
        assert np.array_equal(mask[::-1], data.mask), data.id
        assert np.allclose(exp[::-1], data.image, rtol=0, atol=1e-7), data.id
        assert np.all(data.limit >= lim[::-1]) and np.allclose(lim[::-1], data.limit, rtol=1e-6, atol=0), data.id


def test_reference_checker_passes_the_oracles_outputs_and_names_perturbed_ones(tmp_path: Path) -> None:
    fx = _small_set(tmp_path)
    observed = tmp_path / "observed"
    code = check_fixtures(fx, "oracle", tmp_path / "report", ("feedback", "point", "image"),
                          save_observed_dir=observed)
    assert code == 0
    rc, verdicts, err = _run_checker(fx, observed)
    assert rc == 0, err
    assert verdicts == _litmus_verdicts(tmp_path / "report")
    assert set(verdicts.values()) <= {"pass", "ambiguous", "unsupported"} and "pass" in verdicts.values()

    point = observed / "spot_cutoff/example-1.point.npy"
    np.save(point, np.load(point) + np.array([0.01, 0, 0, 0]))  # a red error 1000 times the tolerance
    fb = observed / "two_sided/example-1.feedback.npy"
    rows = np.load(fb)
    rows[:, 5:9] = 1.0 - rows[:, 5:9]
    np.save(fb, rows)
    from PIL import Image

    png = observed / "lecture/lit_sphere.image.png"
    Image.fromarray((np.asarray(Image.open(png)) // 2).astype(np.uint8)).save(png)  # half as bright, Pillow-written
    rc, perturbed, err = _run_checker(fx, observed)
    assert rc == 1
    changed = {k for k in verdicts if perturbed[k] != verdicts[k]}
    assert changed == {("spot_cutoff/example-1", "point"), ("two_sided/example-1", "feedback"),
                       ("lecture/lit_sphere", "image")}
    assert all(perturbed[k] == "fail" for k in changed)


def test_reference_checker_gives_litmus_verdicts_on_mesa(tmp_path: Path) -> None:
    """Real Mesa (OSMesa llvmpipe, installed by .ci/setup), never skipped."""
    observed = tmp_path / "observed"
    report = tmp_path / "report"
    features = ("lecture", "two_sided", "vertex_w", "color_material", "specular_exponent", "shading_interpolation")
    code = check_fixtures(COMMITTED, "osmesa-llvmpipe", report, ("feedback", "point", "image"), features, observed)
    assert code == 1  # Mesa 22.3.6 has known deviations
    ours = _litmus_verdicts(report)
    rc, theirs, _ = _run_checker(COMMITTED, observed)
    assert rc == 1
    assert {k: v for k, v in theirs.items() if v != "not-observed"} == ours
    deviations = {k: v for k, v in ours.items() if "/mesa-" in k[0]}
    known = [d for d in load_expectations("osmesa-llvmpipe")["deviations"] if "scene" in d]  # scene fixtures
    assert len({k[0] for k in deviations}) == len(known) and set(deviations.values()) == {"fail"}
    assert {k[0] for k, v in ours.items() if k[1] == "image" and v == "pass"} >= {"lecture/lit_sphere",
                                                                                   "shading_interpolation/example-1"}
    assert (report / "index.html").exists() and "finished" in json.loads((report / "run.json").read_text())


def _rehash(root: Path, rel: str) -> None:
    """Update the index after a hand edit, so the checkers get past the hash to the content."""
    index_path = root / "index.json"
    index = json.loads(index_path.read_text())
    for e in index["fixtures"]:
        for f in e["files"].values():
            if f["path"] == rel:
                data = (root / rel).read_bytes()
                f["sha256"], f["bytes"] = sha256(data), len(data)
    index_path.write_text(json.dumps(index))


@pytest.mark.parametrize("damage", ["hash", "bad_json", "truncated_npy", "wrong_shape", "unknown_version"])
def test_a_bad_fixture_is_a_clear_error_and_the_rest_is_checked(tmp_path: Path, damage: str) -> None:
    fx = _small_set(tmp_path)
    victim = "spot_cutoff/example-1"
    if damage == "hash":
        path, expect = fx / f"{victim}.scene.json", "SHA-256"
        path.write_text(path.read_text().replace("45.0", "46.0"))
    elif damage == "bad_json":
        path, expect = fx / f"{victim}.fixture.json", "not valid JSON"
        path.write_text(path.read_text()[:-10])
        _rehash(fx, f"{victim}.fixture.json")
    elif damage == "truncated_npy":
        path, expect = fx / f"{victim}.expected.npy", "readable .npy"
        path.write_bytes(path.read_bytes()[:100])
        _rehash(fx, f"{victim}.expected.npy")
    elif damage == "wrong_shape":
        path, expect = fx / f"{victim}.bound.npy", "expected <f8 (2, 2, 2, 4)"
        np.save(path, np.zeros((2, 2, 2, 3)))
        _rehash(fx, f"{victim}.bound.npy")
    else:
        path, expect = fx / "index.json", "format_version 2"
        index = json.loads(path.read_text())
        index["format_version"] = 2
        path.write_text(json.dumps(index))
    report = tmp_path / "report"
    import io

    err = io.StringIO()
    code = check_fixtures(fx, "oracle", report, ("feedback", "point", "image"), save_observed_dir=tmp_path / "obs",
                          out=io.StringIO(), err=err)
    assert code == 2
    assert str(path) in err.getvalue() and expect in err.getvalue()
    rc, verdicts, checker_err = _run_checker(fx, tmp_path / "obs")
    assert rc == 2
    if damage == "unknown_version":
        assert str(path) in checker_err and "version 2" in checker_err
        return
    assert verdicts[(victim, "")].startswith("bad fixture") and str(path) in verdicts[(victim, "")]
    others = {k[0] for k in _litmus_verdicts(report)}
    assert others == set(SMALL) - {victim}  # nothing else lost, by litmus or by the reference checker
    assert {k[0] for k in verdicts if k[1]} == others
    if damage == "hash":  # pytest-regressions style: the obtained file beside the changed one
        assert '"spot_cutoff": 45.0' in obtained_path(path).read_text()


def test_generate_refuses_a_changed_set_without_regen_and_verify_writes_obtained_files(tmp_path: Path) -> None:
    from conformance.commands import main

    fx = _small_set(tmp_path)
    args = [a for i in SMALL for a in ("--only", i)]
    assert main(["fixtures", "generate", "--out", str(fx), *args]) == 0  # equal: up to date, nothing written
    target = fx / "lecture/lit_sphere.expected.npy"
    original = target.read_bytes()
    target.write_bytes(original[:-8] + np.float64(0.5).tobytes())
    assert main(["fixtures", "verify", "--fixtures", str(fx), *args]) == 1
    assert obtained_path(target).read_bytes() == original
    assert main(["fixtures", "generate", "--out", str(fx), *args]) == 1  # refuses
    assert target.read_bytes() != original
    assert main(["fixtures", "generate", "--out", str(fx), "--regen", *args]) == 0
    assert target.read_bytes() == original and not obtained_path(target).exists()
    assert main(["fixtures", "verify", "--fixtures", str(fx), *args]) == 0


def test_loader_names_the_file_for_a_missing_one(tmp_path: Path) -> None:
    fx = _small_set(tmp_path)
    (fx / "two_sided/example-1.bound.npy").unlink()
    entry = next(e for e in read_index(fx)["fixtures"] if e["id"] == "two_sided/example-1")
    with pytest.raises(FixtureError, match=r"two_sided/example-1\.bound\.npy: cannot be read"):
        load_fixture(fx, entry)
    shutil.rmtree(fx)


def test_a_crashing_backend_is_a_verdict_for_litmus_and_for_the_reference_checker(tmp_path: Path) -> None:
    from dataclasses import replace

    from conformance.backends.software import faulty
    from conformance.fixtures.catalogue import FixtureSpec
    from conformance.fixtures.store import generate_files
    from oracle.scene import Material, Materials

    base = next(s for s in catalogue() if s.id == "spot_cutoff/example-1")
    crashing = replace(base.scene, material=Materials(Material(shininess=faulty.SEGFAULT)))
    specs = [base, FixtureSpec("spot_cutoff/segfault", "spot_cutoff", "test", crashing, ("point",))]
    fx = tmp_path / "fx"
    write_set(fx, generate_files(specs))
    report, observed = tmp_path / "report", tmp_path / "observed"
    code = check_fixtures(fx, "conformance.backends.software.faulty:FaultyBackend", report, ("feedback", "point"),
                          save_observed_dir=observed)
    assert code == 1
    verdicts = _litmus_verdicts(report)
    assert verdicts == {("spot_cutoff/example-1", "feedback"): "pass", ("spot_cutoff/example-1", "point"): "pass",
                        ("spot_cutoff/segfault", "point"): "crash"}
    rc, theirs, _ = _run_checker(fx, observed)
    assert rc == 1 and theirs == verdicts
