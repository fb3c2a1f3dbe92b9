"""The mutation score: every deliberate defect (conformance/defects.py) fails every feature that owns it, in the
ci profile (derandomised, so every run), through ``litmus mutation``; the defect API itself is exact where it
injects nothing, and every feature that lights scenes owns a defect."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np

from conformance.backends import run_probe
from conformance.backends.software.defect import DefectBackend, edit_terms
from conformance.backends.software.oracle import OracleBackend
from conformance.defects import DEFECTS
from conformance.feature_scenes import VIEW
from conformance.vocabulary import FEATURES, STREAM_FEATURES
from oracle.scene import Light, Material, Materials, Scene, Vertices

ROOT = Path(__file__).resolve().parent.parent
SCENE = Scene(lights=(Light(position=(0.3, 0.4, 2.0, 1.0), modelview=VIEW, linear_attenuation=0.3),),
              primitive="points", modelview=VIEW,
              material=Materials(*(Material(emission=(0.1, 0.2, 0.0, 1.0), specular=(1.0, 1.0, 1.0, 1.0),
                                            shininess=12.0),) * 2),
              vertices=Vertices([(0.0, 0.0, 0.0, 1.0), (0.5, -0.2, 0.1, 1.0)], [(0.0, 0.0, 1.0), (0.6, 0.0, 0.8)]))


def test_every_defect_fails_every_owning_feature_in_ci(tmp_path: Path) -> None:
    # about 15 s on the 2-core CI machine: every defect's owners' suite tests, the oracle in-process
    out = tmp_path / "mutation.json"
    proc = subprocess.run([sys.executable, "-m", "conformance.commands", "mutation", "--profile", "ci", "--json",
                           str(out)], cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    rows = {r["feature"]: r for r in json.loads(out.read_text())["features"]}
    owners = {(d.name, f) for d in DEFECTS.values() for f in d.owners}
    assert {(name, f) for f, r in rows.items() for name in r["owned"]} == owners
    missed = {f: [d for d, n in r["caught"].items() if n != 1] for f, r in rows.items()}
    assert not any(missed.values()), missed
    assert "mutation score (ci, 1 run(s)): " in proc.stdout


def test_every_scene_feature_owns_a_defect() -> None:
    owned = {f for d in DEFECTS.values() for f in d.owners}
    assert owned <= set(FEATURES)
    assert set(FEATURES) - owned - set(STREAM_FEATURES) <= {"state_queries", "gl_errors"}


def test_the_defect_api_injects_nothing_by_default() -> None:
    plain, oracle = DefectBackend(), OracleBackend()
    same_terms = DefectBackend(output_transform=edit_terms(lambda scene, face, terms, shading: terms))
    for probe in ("feedback", "point"):
        expected = run_probe(oracle, probe, [SCENE])[0].colors
        for backend in (plain, same_terms):
            np.testing.assert_allclose(run_probe(backend, probe, [SCENE])[0].colors, expected, atol=1e-12)


def test_each_defect_changes_the_colours_of_some_scene_it_applies_to() -> None:
    # a cheap check on the catalogue itself: on the scene above (or its owners' suite, in the test above), the
    # defects that apply to it make a difference, so none is a no-op by mistake
    oracle = run_probe(OracleBackend(), "point", [SCENE])[0].colors
    applies = ("NoEmission", "AttenuatedEmission", "NoDiffuse", "NoSpecular", "PhongInsteadOfBlinn",
               "ShininessOnePercentLow", "LinearAttenuationIgnored", "Bias0002", "TenBitColours")
    for name in applies:
        colours = run_probe(DEFECTS[name].backend(), "point", [SCENE])[0].colors
        assert np.abs(colours - oracle).max() > 1e-4, name
