"""The scene format: exact JSON round trip, defaults omitted, errors that name path, value and range."""

from __future__ import annotations

import json

import pytest
from hypothesis import HealthCheck, given, settings

from conformance import strategies as S
from oracle.gl_ranges import check_gl_ranges, gl_range_problems
from oracle.scene import Light, Material, Materials, Scene, SceneError
from oracle.scene_json import scene_from_json, scene_to_json


@settings(max_examples=100, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(S.scenes())
def test_json_round_trip_is_exact(scene: Scene) -> None:
    data = scene_to_json(scene)
    text = json.dumps(data)  # through real JSON text: floats survive repr exactly
    assert scene_from_json(json.loads(text)) == scene


def test_default_scene_writes_only_the_version() -> None:
    assert scene_to_json(Scene()) == {"version": 1}


def test_to_json_omits_defaults_field_by_field() -> None:
    scene = Scene(lights=(Light(index=2, spot_cutoff=30.0),), material=Materials(Material(shininess=5.0)))
    assert scene_to_json(scene) == {"version": 1, "lights": [{"index": 2, "spot_cutoff": 30.0}],
                                    "material": {"front": {"shininess": 5.0}}}


def _problem_text(data: dict, **kw: object) -> str:
    with pytest.raises(SceneError) as info:
        scene_from_json(data, **kw)  # type: ignore[arg-type]
    return str(info.value)


@pytest.mark.parametrize(("data", "path", "value", "allowed"), [
    ({"lights": [{"index": 0}, {"index": 1}, {"index": 2, "spot_cutoff": 95}]}, "lights[2].spot_cutoff", "95",
     "[0, 90] or exactly 180"),
    ({"lights": [{"index": 0, "spot_exponent": 129}]}, "lights[0].spot_exponent", "129", "[0, 128]"),
    ({"lights": [{"index": 0, "linear_attenuation": -1}]}, "lights[0].linear_attenuation", "-1", ">= 0"),
    ({"lights": [{"index": 8}]}, "lights[0].index", "8", "GL_MAX_LIGHTS"),
    ({"material": {"back": {"shininess": 200}}}, "material.back.shininess", "200", "[0, 128]"),
])
def test_gl_range_errors_name_path_value_and_range(data: dict, path: str, value: str, allowed: str) -> None:
    text = _problem_text({"version": 1, **data})
    assert f"{path} = {value}" in text
    assert allowed in text


@pytest.mark.parametrize(("data", "path"), [
    ({"lights": [{"index": 0, "position": [1, 2, 3]}]}, "lights[0].position"),
    ({"light_model": {"color_control": "triple"}}, "light_model.color_control"),
    ({"color_material": {"mode": "shiny"}}, "color_material.mode"),
    ({"modelview": [1, 2, 3]}, "modelview"),
    ({"vertices": {"position": [[0, 0, 0, 0]]}, "primitive": "points"}, "vertices.position[0][3]"),
])
def test_structure_errors_name_the_field(data: dict, path: str) -> None:
    assert f"{path} = " in _problem_text({"version": 1, **data})


def test_unknown_keys_are_rejected_with_their_path() -> None:
    text = _problem_text({"version": 1, "material": {"front": {"shinyness": 3}}})
    assert "material.front.shinyness = 3" in text and "not a known key" in text
    assert "colour = " in _problem_text({"version": 1, "colour": 1})


def test_wrong_version_is_rejected() -> None:
    assert "version = 2" in _problem_text({"version": 2})


def test_gl_ranges_are_separate_from_structure_rules() -> None:
    data = {"version": 1, "lights": [{"index": 0, "spot_cutoff": 95}]}
    scene = scene_from_json(data, gl_ranges=False)  # structure fine, GL's range not checked
    assert scene.lights[0].spot_cutoff == 95
    direct = Scene(lights=(Light(spot_cutoff=95.0),))  # constructing never checks GL's ranges
    assert [p.path for p in gl_range_problems(direct)] == ["lights[0].spot_cutoff"]
    with pytest.raises(SceneError, match=r"lights\[0\]\.spot_cutoff = 95"):
        check_gl_ranges(direct)
    # a structure error is raised whatever gl_ranges says
    with pytest.raises(SceneError):
        scene_from_json({"version": 1, "lights": [{"index": 0, "position": [1]}]}, gl_ranges=False)


def test_every_problem_is_reported_at_once() -> None:
    text = _problem_text({"version": 1, "lights": [{"index": 0, "spot_cutoff": 95, "spot_exponent": -1}]})
    assert "2 problem(s)" in text


def test_color_material_history_round_trips_and_is_validated() -> None:
    from oracle.scene import ColorMaterialStage, effective_material

    data = {"version": 1, "color_material": {"enabled": True, "mode": "ambient", "history": [
        {"face": "front", "mode": "diffuse", "color": [1.0, 0.0, 0.0, 1.0]}]},
        "primitive": "points", "vertices": {"position": [[0.0, 0.0, 0.0, 1.0]]}}
    scene = scene_from_json(data)
    assert scene.color_material.history == (ColorMaterialStage("front", "diffuse", (1.0, 0.0, 0.0, 1.0)),)
    assert scene_from_json(scene_to_json(scene)) == scene
    # the stage's colour stays in what it tracked (front diffuse), the back face is untouched
    assert effective_material(scene, "front").diffuse == (1.0, 0.0, 0.0, 1.0)
    assert effective_material(scene, "back").diffuse == (0.8, 0.8, 0.8, 1.0)
    bad = {**data, "color_material": {"history": [{"face": "front", "mode": "shiny", "color": [1, 0, 0]}]}}
    with pytest.raises(SceneError) as err:
        scene_from_json(bad)
    text = str(err.value)
    assert "needs color_material.enabled = true" in text
    assert "color_material.history[0].mode = 'shiny'" in text
    assert "color_material.history[0].color" in text
