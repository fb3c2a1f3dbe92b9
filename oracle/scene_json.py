"""The scene's JSON form: GL's names in lower case without ``GL_``, every value equal to GL's default left out.

``scene_to_json`` / ``scene_from_json`` convert between a Scene and JSON-ready data; ``json_text`` lays such
data out for people (one key per line, each vector, matrix or vertex row on one line) and ``dumps_scene`` is
the two together. The reader reports every bad field at once (SceneError), and by default also refuses
values GL would reject (``oracle.gl_ranges``).
"""

from __future__ import annotations

import json
from collections.abc import Iterable, Mapping
from dataclasses import fields, is_dataclass
from typing import Any

import numpy as np

from oracle.gl_ranges import check_gl_ranges
from oracle.scene import (
    DEFAULT_COLOR,
    DEFAULT_NORMAL,
    FORMAT_VERSION,
    MAX_LIGHTS,
    ColorMaterial,
    ColorMaterialStage,
    Light,
    LightModel,
    Material,
    Materials,
    Problem,
    Scene,
    SceneError,
    Vertices,
)

FLOAT32_MAX = float(np.finfo(np.float32).max)
"""GL receives every lighting number as a float (the ``f``/``fv`` entry points): a larger one has no value."""
QUOTE_CHARS = 60
"""How much of a value a problem quotes: a 100 MB string under an unknown key is not echoed whole."""
_QUOTE_DEPTH = 6

# GL's spelling of values that the format writes shorter; accepted on reading.
_ALIASES = {"single_color": "single", "separate_specular_color": "separate_specular"}


def _plain(value: Any) -> Any:
    if isinstance(value, (tuple, list)):
        return [_plain(x) for x in value]
    if isinstance(value, (np.floating, float)):
        return float(value)
    if isinstance(value, (np.integer, int)) and not isinstance(value, bool):
        return int(value)
    return value


def _diff_fields(obj: Any, default: Any, skip: tuple[str, ...] = ()) -> dict[str, Any]:
    out = {}
    for f in fields(obj):
        if f.name in skip:
            continue
        value, base = getattr(obj, f.name), getattr(default, f.name)
        if value != base:
            out[f.name] = _plain(value)
    return out


def scene_to_json(scene: Scene) -> dict[str, Any]:
    """The scene as a JSON-ready dict, every value equal to GL's default left out."""
    out: dict[str, Any] = {"version": FORMAT_VERSION}
    default = Scene()
    if not scene.lighting:
        out["lighting"] = False
    if scene.lights:
        lights = []
        for light in scene.lights:
            entry = {"index": int(light.index)}
            entry.update(_diff_fields(light, Light(index=light.index), skip=("index",)))
            lights.append(entry)
        out["lights"] = lights
    lm = _diff_fields(scene.light_model, LightModel())
    if lm:
        out["light_model"] = lm
    mat = {face: _diff_fields(getattr(scene.material, face), Material()) for face in ("front", "back")}
    mat = {k: v for k, v in mat.items() if v}
    if mat:
        out["material"] = mat
    cm = _diff_fields(scene.color_material, ColorMaterial(), skip=("history",))
    if scene.color_material.history:
        cm["history"] = [{"face": st.face, "mode": st.mode, "color": _plain(st.color)}
                         for st in scene.color_material.history]
    if cm:
        out["color_material"] = cm
    for name in ("normalize", "rescale_normal", "modelview", "projection", "viewport", "shade_model",
                 "front_face", "primitive"):
        if getattr(scene, name) != getattr(default, name):
            out[name] = _plain(getattr(scene, name))
    v = scene.vertices
    if len(v):
        verts: dict[str, Any] = {"position": v.position.tolist()}
        if not np.all(v.normal == DEFAULT_NORMAL):
            verts["normal"] = v.normal.tolist()
        if not np.all(v.color == DEFAULT_COLOR):
            verts["color"] = v.color.tolist()
        out["vertices"] = verts
    return out


class Quoted(str):
    """A value already quoted for a message (``quote``): its repr is itself, so a Problem holding it prints it as
    it is, and the whole of a huge value is never rendered."""

    def __repr__(self) -> str:
        return str(self)


def quote(value: Any, limit: int = QUOTE_CHARS) -> str:
    """``repr(value)`` cut to about ``limit`` characters, built piece by piece: a huge or deeply nested value is
    never rendered whole (nor recursed into beyond a few levels). A cut value ends in ``...``."""
    if isinstance(value, Quoted):  # quoted already
        return str(value)
    out: list[str] = []
    room = [limit]

    def put(text: str) -> bool:
        """Add text while there is room; False once the quote is full (the caller stops)."""
        out.append(text[:max(room[0], 0)])
        room[0] -= len(text)
        return room[0] >= 0

    def walk(v: Any, depth: int) -> bool:
        if isinstance(v, Quoted):
            return put(str(v))
        if isinstance(v, str):
            return put(repr(v) if len(v) <= limit else repr(v[:limit + 1]))
        if not isinstance(v, (list, tuple, dict)):
            return put(repr(v)[:limit + 1])
        if depth >= _QUOTE_DEPTH:
            return put("{...}" if isinstance(v, dict) else "[...]")
        opening, closing = ("{", "}") if isinstance(v, dict) else ("(", ")") if isinstance(v, tuple) else ("[", "]")
        if not put(opening):
            return False
        pairs = v.items() if isinstance(v, dict) else ((None, x) for x in v)
        for k, (key, item) in enumerate(pairs):
            if k and not put(", "):
                return False
            if isinstance(v, dict) and not (walk(key, depth + 1) and put(": ")):
                return False
            if not walk(item, depth + 1):
                return False
        return put(closing)

    whole = walk(value, 0)
    text = "".join(out)
    if whole:
        return text
    size = f" ({len(value)} characters)" if isinstance(value, str) else \
        f" ({len(value)} items)" if isinstance(value, (list, tuple, dict)) else ""
    return text + "..." + size


def _quoted(value: Any) -> Any:
    """A value for a Problem: itself when short, else its quoted excerpt."""
    if isinstance(value, (bool, int, float, type(None))):
        return value
    text = quote(value)
    return value if len(text) < QUOTE_CHARS and not text.endswith("...") else Quoted(text)


def _key(key: Any) -> str:
    text = str(key)
    return text if len(text) <= QUOTE_CHARS else f"{text[:QUOTE_CHARS]}...({len(text)} characters)"


class _Reader:
    """Reads the JSON form, collecting problems with their paths instead of stopping at the first."""

    def __init__(self) -> None:
        self.problems: list[Problem] = []

    def obj(self, path: str, value: Any, allowed: Iterable[str]) -> Mapping[str, Any]:
        if not isinstance(value, Mapping):
            self.problems.append(Problem(path or "scene", _quoted(value), "must be a JSON object"))
            return {}
        allowed = tuple(allowed)
        for key in value:
            if key not in allowed:
                where = f"{path}.{_key(key)}" if path else _key(key)
                self.problems.append(Problem(where, _quoted(value[key]),
                                             "is not a known key; known: " + ", ".join(allowed)))
        return value

    def word(self, value: Any) -> Any:
        return _ALIASES.get(value, value) if isinstance(value, str) else value

    def dataclass(self, path: str, cls: type, value: Any, extra: Mapping[str, Any] | None = None) -> Any:
        names = {f.name: f for f in fields(cls)}
        data = self.obj(path, value, names)
        kwargs: dict[str, Any] = dict(extra or {})
        for key, raw in data.items():
            if key not in names:
                continue
            item = raw
            if isinstance(raw, list):
                item = tuple(raw)
            kwargs[key] = self.word(item)
        return kwargs


_TOP_KEYS = ("version", *tuple(f.name for f in fields(Scene)))


def scene_from_json(data: Mapping[str, Any], *, gl_ranges: bool = True, max_lights: int = MAX_LIGHTS) -> Scene:
    """Read a scene from its JSON form, defaults filled in.

    Raises SceneError naming every bad field. With ``gl_ranges=False``, values GL would reject (a cutoff
    of 95, shininess 200) are accepted, for tests of GL's own error handling.
    """
    r = _Reader()
    top = r.obj("", data, _TOP_KEYS)
    version = top.get("version", FORMAT_VERSION)
    if version != FORMAT_VERSION:
        raise SceneError([Problem("version", _quoted(version),
                                  f"must be {FORMAT_VERSION} (the format this litmus reads)")])
    kwargs: dict[str, Any] = {}
    for key in ("lighting", "normalize", "rescale_normal", "shade_model", "front_face", "primitive"):
        if key in top:
            kwargs[key] = r.word(top[key])
    for key in ("modelview", "projection", "viewport"):
        if key in top:
            kwargs[key] = tuple(top[key]) if isinstance(top[key], list) else top[key]
    if "lights" in top:
        if not isinstance(top["lights"], list):
            r.problems.append(Problem("lights", _quoted(top["lights"]), "must be a list of light objects"))
        else:
            lights = []
            for k, raw in enumerate(top["lights"]):
                lk = r.dataclass(f"lights[{k}]", Light, raw)
                try:
                    lights.append(Light(**lk))
                except TypeError as exc:  # pragma: no cover - guarded by obj()
                    r.problems.append(Problem(f"lights[{k}]", _quoted(raw), str(exc)))
            kwargs["lights"] = tuple(lights)
    if "light_model" in top:
        kwargs["light_model"] = LightModel(**r.dataclass("light_model", LightModel, top["light_model"]))
    if "material" in top:
        mats = r.obj("material", top["material"], ("front", "back"))
        kwargs["material"] = Materials(**{
            face: Material(**r.dataclass(f"material.{face}", Material, mats[face])) for face in mats
            if face in ("front", "back")
        })
    if "color_material" in top:
        cm_kwargs = r.dataclass("color_material", ColorMaterial, top["color_material"])
        if "history" in cm_kwargs:
            raw = cm_kwargs["history"]
            if not isinstance(raw, tuple):
                r.problems.append(Problem("color_material.history", _quoted(raw),
                                          "must be a list of {face, mode, color}"))
                raw = ()
            cm_kwargs["history"] = tuple(
                ColorMaterialStage(**r.dataclass(f"color_material.history[{k}]", ColorMaterialStage, stage))
                for k, stage in enumerate(raw))
        kwargs["color_material"] = ColorMaterial(**cm_kwargs)
    if "vertices" in top:
        verts = r.obj("vertices", top["vertices"], ("position", "normal", "color"))
        try:
            kwargs["vertices"] = Vertices(verts.get("position", ()), verts.get("normal"), verts.get("color"))
        except (ValueError, TypeError) as exc:
            r.problems.append(Problem("vertices", "...", f"must be rectangular lists of numbers ({exc})"))
    if r.problems:
        raise SceneError(r.problems)
    scene = Scene(**kwargs)  # raises SceneError with the structure problems
    beyond = float32_problems(scene)
    if beyond:
        raise SceneError(beyond)
    if gl_ranges:
        check_gl_ranges(scene, max_lights)
    return scene


_NOT_FLOATS = ("index", "viewport")
_BEYOND = f"is beyond float32's range (|x| <= {FLOAT32_MAX:.8g}): GL receives every lighting number as a float"


def _float32_fields(path: str, obj: Any, out: list[Problem]) -> None:
    """The fields of a dataclass (and those nested in it) beyond float32, with their paths."""
    for name, value in vars(obj).items():
        where = f"{path}.{name}" if path else name
        if name in _NOT_FLOATS or isinstance(value, (bool, str)) or value is None:
            continue
        if is_dataclass(value):
            _float32_fields(where, value, out)
        elif isinstance(value, tuple) and value and is_dataclass(value[0]):
            for k, item in enumerate(value):
                _float32_fields(f"{where}[{k}]", item, out)
        elif isinstance(value, tuple):
            out += [Problem(f"{where}[{k}]", x, _BEYOND) for k, x in enumerate(value) if abs(x) > FLOAT32_MAX]
        elif isinstance(value, (int, float)) and abs(value) > FLOAT32_MAX:
            out.append(Problem(where, value, _BEYOND))


def _largest(scene: Scene) -> float:
    """The largest magnitude among the scene's numbers outside the vertex arrays: the quick check before the walk
    that names the fields (every scene read, the worker's included, pays for this one; keep it in step with the
    Scene model's number fields)."""
    numbers = [*scene.modelview, *scene.projection, *scene.light_model.ambient]
    for light in scene.lights:
        numbers += [*light.ambient, *(light.diffuse or ()), *(light.specular or ()), *light.position,
                    *light.spot_direction, *light.modelview, light.spot_exponent, light.spot_cutoff,
                    light.constant_attenuation, light.linear_attenuation, light.quadratic_attenuation]
    for m in (scene.material.front, scene.material.back):
        numbers += [*m.ambient, *m.diffuse, *m.specular, *m.emission, m.shininess]
    for stage in scene.color_material.history:
        numbers += stage.color
    return max(map(abs, numbers))


def float32_problems(scene: Scene) -> list[Problem]:
    """Numbers the scene holds that no float32 can: GL would receive an infinity (the format's rules have
    already made every number finite in float64). The lights are numbered as the file lists them."""
    out: list[Problem] = []
    if _largest(scene) > FLOAT32_MAX:
        for name in ("lights", "light_model", "material", "color_material", "modelview", "projection"):
            value = getattr(scene, name)
            if isinstance(value, tuple) and value and is_dataclass(value[0]):
                for k, item in enumerate(value):
                    _float32_fields(f"{name}[{k}]", item, out)
            elif is_dataclass(value):
                _float32_fields(name, value, out)
            else:
                out += [Problem(f"{name}[{k}]", x, _BEYOND) for k, x in enumerate(value) if abs(x) > FLOAT32_MAX]
    v = scene.vertices
    for name in ("position", "normal", "color"):
        arr = getattr(v, name)
        if len(arr) and np.abs(arr).max() > FLOAT32_MAX:
            i, j = np.argwhere(np.abs(arr) > FLOAT32_MAX)[0]
            out.append(Problem(f"vertices.{name}[{i}][{j}]", float(arr[i, j]), _BEYOND))
    return out


def json_text(data: Any) -> str:
    """JSON text for people: one key per line, each vector, matrix or vertex row on one line."""

    def write(value: Any, indent: str) -> str:
        inner = indent + "  "
        if isinstance(value, dict):
            items = [f"{inner}{json.dumps(k)}: {write(v, inner)}" for k, v in value.items()]
            return "{\n" + ",\n".join(items) + "\n" + indent + "}"
        if isinstance(value, list) and value and isinstance(value[0], (list, dict)):
            return "[\n" + ",\n".join(inner + write(v, inner) for v in value) + "\n" + indent + "]"
        return json.dumps(value)

    return write(data, "") + "\n"


def dumps_scene(scene: Scene) -> str:
    """The scene's JSON text (defaults left out), laid out by json_text."""
    return json_text(scene_to_json(scene))
