"""The catalogue of deliberate defects: one wrong implementation each, and the features that must catch it.

Each Defect is the oracle with one part of GL 2.1's lighting equation wrong (a DefectBackend): a term left out
or mis-weighted, or a wrong formula a real implementation has shipped (``source`` says where; the table with
links is docs/defects.md). ``owners`` are the features whose tests target that part of the equation: the
mutation score (conformance/measure/mutation.py, ``litmus mutation``) asks that every owner fails.

Every defect is also a backend class of this module, so ``litmus run --backend conformance.defects:NAME`` runs
the suite on it.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, replace

import numpy as np

from conformance.backends.probes import primitives
from conformance.backends.software.defect import (
    DefectBackend,
    OutputTransform,
    SceneTransform,
    each_face,
    edit_terms,
    with_colours,
)
from oracle.geometry import eye_geometry, eye_light
from oracle.lighting import shade
from oracle.matrices import matrix
from oracle.scene import BLACK, ColorMaterial, Light, Material, Materials, Scene, effective_material
from oracle.shading import Shading, Terms, material_colors


@dataclass(frozen=True)
class Defect:
    """One deliberate defect: what it does, who owns it, where a real implementation shipped it."""

    name: str
    does: str
    owners: tuple[str, ...]
    source: str = ""  # "" for a term left out or mis-weighted; else the implementation and the link
    scene: SceneTransform | None = None
    output: OutputTransform | None = None
    specular: str = "blinn"
    deviations: tuple[str, ...] = ()

    @property
    def spec(self) -> str:
        """The backend spec that runs it: ``litmus run --backend conformance.defects:NAME``."""
        return f"{__name__}:{self.name}"

    def backend(self) -> DefectBackend:
        return DefectBackend(self.scene, self.output, name=self.name, defect=self.does, specular=self.specular,
                             deviations=self.deviations)


# --- scene transforms -------------------------------------------------------------------------------------


def _lights(change: Callable[[Light], Light]) -> SceneTransform:
    return lambda scene: replace(scene, lights=tuple(change(li) for li in scene.lights))


def _light_values(**values: object) -> SceneTransform:
    return _lights(lambda li: replace(li, **values))


def _materials(change: Callable[[Material], Material]) -> SceneTransform:
    return lambda scene: replace(scene, material=replace(scene.material, front=change(scene.material.front),
                                                         back=change(scene.material.back)))


def _light_model(**values: object) -> SceneTransform:
    return lambda scene: replace(scene, light_model=replace(scene.light_model, **values))


def _color_material(change: Callable[[str, str], tuple[str, str] | None]) -> SceneTransform:
    """``change(face, mode)`` -> the (face, mode) tracked instead, None for none at all."""

    def transform(scene: Scene) -> Scene:
        cm = scene.color_material
        if not cm.enabled:
            return scene
        stages = []  # the switches through earlier stages, each tracking what the defect tracks instead
        for stage in cm.history:
            if (moved := change(stage.face, stage.mode)) is not None:
                stages.append(replace(stage, face=moved[0], mode=moved[1]))
        got = change(cm.face, cm.mode)
        if got is not None:
            return replace(scene, color_material=replace(cm, face=got[0], mode=got[1], history=tuple(stages)))
        # tracking nothing now: what the earlier stages left in the material stays, colour material is off
        held = replace(scene, color_material=replace(cm, history=tuple(stages)))
        materials = Materials(effective_material(held, "front"), effective_material(held, "back"))
        return replace(scene, material=materials, color_material=ColorMaterial())

    return transform


def _stop_at_first_disabled(scene: Scene) -> Scene:
    seen_off = False
    lights = []
    for li in sorted(scene.lights, key=lambda x: x.index):
        seen_off |= not li.enabled
        lights.append(replace(li, enabled=li.enabled and not seen_off))
    return replace(scene, lights=tuple(lights))


def _spot_direction_untransformed(li: Light) -> Light:
    """The direction that GL's modelview maps onto the one given: in effect, the direction left untransformed."""
    m3 = matrix(li.modelview)[:3, :3]
    if not li.is_spot or abs(np.linalg.det(m3)) < 1e-6:
        return li
    d = np.linalg.solve(m3, np.asarray(li.spot_direction, dtype=np.float64))
    return replace(li, spot_direction=tuple(float(x) for x in d))


def _positional_w_ignored(li: Light) -> Light:
    x, y, z, w = li.position
    return li if w in (0.0, 1.0) else replace(li, position=(x, y, z, 1.0))


def _directional_as_point(li: Light) -> Light:
    x, y, z, w = li.position
    return replace(li, position=(x, y, z, 1.0)) if w == 0.0 else li


def _rescale_from_modelview(scene: Scene) -> Scene:
    """GL_RESCALE_NORMAL's factor from the modelview's third row instead of its inverse's: the object normals
    scaled by (wrong factor / GL's), which GL's rescaling then turns into the wrong one."""
    if not scene.rescale_normal or scene.normalize:
        return scene
    m3 = matrix(scene.modelview)[:3, :3]
    if abs(np.linalg.det(m3)) < 1e-12:
        return scene
    right = 1.0 / np.linalg.norm(np.linalg.inv(m3)[2])
    wrong = 1.0 / np.linalg.norm(m3[2])
    return scene.with_vertices(scene.vertices.position, scene.vertices.normal * (wrong / right), scene.vertices.color)


def _normals_by_modelview(scene: Scene) -> Scene:
    """Normals transformed by M instead of M^-T: object normals M^T M n, which GL's M^-T maps onto M n."""
    m3 = matrix(scene.modelview)[:3, :3]
    return scene.with_vertices(scene.vertices.position, scene.vertices.normal @ (m3.T @ m3).T, scene.vertices.color)


# --- output transforms ------------------------------------------------------------------------------------


def _light_of(scene: Scene, shading: Shading, k: int) -> Light:
    index = shading.light_indices[k]
    return next(li for li in scene.lights if li.index == index)


def _light_vectors(scene: Scene, li: Light) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(N, 3) unit VP, (N,) |VP| (inf for a directional light) and (N,) the spot cosine -VP.s (unit s)."""
    geo = eye_geometry(scene, None)
    v = np.stack([np.asarray(c, dtype=np.float64) for c in geo.vertex], axis=1)
    el = eye_light(li)
    p = np.array([float(np.asarray(c)) for c in el.position])
    if p[3] == 0.0:
        vp = np.broadcast_to(p[:3], v.shape)
        dist = np.full(len(v), np.inf)
    else:
        vp = p[:3] / p[3] - v
        dist = np.linalg.norm(vp, axis=1)
    unit_vp = vp / np.maximum(np.linalg.norm(vp, axis=1, keepdims=True), 1e-300)
    s = np.array([float(np.asarray(c)) for c in el.spot_direction])
    s = s / max(np.linalg.norm(s), 1e-300)
    return unit_vp, dist, -(unit_vp @ s)


def _spot_factor(scene: Scene, li: Light, inside: Callable[[np.ndarray], np.ndarray]) -> np.ndarray:
    _, _, cos = _light_vectors(scene, li)
    return np.where(inside(cos), np.maximum(cos, 0.0) ** li.spot_exponent, 0.0)


def _spot_cutoff_in_radians(scene: Scene, face: str, terms: Terms, shading: Shading) -> Terms:
    spot = terms.spot.copy()
    for k in range(len(spot)):
        li = _light_of(scene, shading, k)
        if li.is_spot:
            spot[k] = _spot_factor(scene, li, lambda cos, c=li.spot_cutoff: cos >= np.cos(c))
    return replace(terms, spot=spot)


def _attenuated_directional(scene: Scene, face: str, terms: Terms, shading: Shading) -> Terms:
    """1 / (k0 + k1 d + k2 d^2) for directional lights too, d the distance to the direction taken as a point."""
    att = terms.attenuation.copy()
    for k in range(len(att)):
        li = _light_of(scene, shading, k)
        if li.position[3] == 0.0 and li.attenuation != (1.0, 0.0, 0.0):
            el = eye_light(li)
            p = np.array([float(np.asarray(c)) for c in el.position[:3]])
            geo = eye_geometry(scene, None)
            v = np.stack([np.asarray(c, dtype=np.float64) for c in geo.vertex], axis=1)
            d = np.linalg.norm(p - v, axis=1)
            k0, k1, k2 = li.attenuation
            att[k] = 1.0 / (k0 + k1 * d + k2 * d * d)
    return replace(terms, attenuation=att)


def _products(scene: Scene, face: str, shading: Shading, prop: str) -> np.ndarray:
    """(L, N, 3) material colour times light colour for ``prop`` (diffuse / specular), glColorMaterial included."""
    colours = material_colors(scene, face, np.float64)
    mat = np.broadcast_to(getattr(colours, prop), (len(scene.vertices), 3))
    return np.stack([mat * np.asarray(getattr(_light_of(scene, shading, k), prop)[:3])
                     for k in range(len(shading.light_indices))]) if shading.light_indices else np.zeros((0, 1, 3))


def _diffuse_unclamped(scene: Scene, face: str, terms: Terms, shading: Shading) -> Terms:
    if not len(terms.diffuse):
        return terms
    return replace(terms, diffuse=terms.n_dot_vp[..., None] * _products(scene, face, shading, "diffuse"))


def _specular_ungated(scene: Scene, face: str, terms: Terms, shading: Shading) -> Terms:
    """(n.h)^s s_cm s_cli also where n.VP <= 0 (f_i left out)."""
    if not len(terms.specular):
        return terms
    s = material_colors(scene, face, np.float64).shininess
    power = np.maximum(terms.n_dot_h, 0.0) ** s
    ungated = power[..., None] * _products(scene, face, shading, "specular")
    return replace(terms, specular=np.where((terms.n_dot_vp <= 0.0)[..., None], ungated, terms.specular))


def _zero_pow_zero_is_zero(scene: Scene, face: str, terms: Terms, shading: Shading) -> Terms:
    """pow(0, 0) = 0: with shininess 0, no specular where n.h <= 0 (GL: 0^0 = 1)."""
    if material_colors(scene, face, np.float64).shininess != 0.0 or not len(terms.specular):
        return terms
    return replace(terms, specular=np.where((terms.n_dot_h <= 0.0)[..., None], 0.0, terms.specular))


def _ambient_unscaled(scene: Scene, face: str, terms: Terms, shading: Shading) -> Terms:
    """Each light's ambient term added without its attenuation and spot factors."""
    return replace(terms, scene_ambient=terms.scene_ambient + terms.ambient.sum(axis=0),
                   ambient=np.zeros_like(terms.ambient))


def _attenuated_emission(scene: Scene, face: str, terms: Terms, shading: Shading) -> Terms:
    if not len(terms.attenuation):
        return terms
    return replace(terms, emission=terms.emission * terms.attenuation[0][:, None])


def _scene_ambient_from_diffuse(scene: Scene, face: str, terms: Terms, shading: Shading) -> Terms:
    d_cm = np.broadcast_to(material_colors(scene, face, np.float64).diffuse, terms.emission.shape)
    return replace(terms, scene_ambient=d_cm * np.asarray(scene.light_model.ambient[:3]))


def _colours(change: Callable[[np.ndarray], np.ndarray]) -> OutputTransform:
    """Both colours' RGB changed by ``change`` after clamping (the framebuffer's view of them)."""

    def face_change(_: str, face) -> object:
        pri, sec = face.primary.copy(), face.secondary.copy()
        pri[:, :3], sec[:, :3] = change(pri[:, :3]), change(sec[:, :3])
        return replace(face, primary=np.clip(pri, 0.0, 1.0), secondary=np.clip(sec, 0.0, 1.0))

    return lambda scene, shading: each_face(shading, face_change)


def _unclamped(scene: Scene, shading: Shading) -> Shading:
    return each_face(shading, lambda _, f: replace(f, primary=f.primary_unclamped, secondary=f.secondary_unclamped))


def _alpha_from_ambient(scene: Scene, shading: Shading) -> Shading:
    def change(face: str, f):
        pri = f.primary_unclamped.copy()
        ambient = (scene.vertices.color[:, 3] if scene.lighting and scene.color_material.tracks(face, "ambient")
                   else effective_material(scene, face).ambient[3])
        pri[:, 3] = ambient if scene.lighting else pri[:, 3]
        return with_colours(f, pri)

    return each_face(shading, change)


def _secondary_dropped(scene: Scene, shading: Shading) -> Shading:
    return each_face(shading, lambda _, f: with_colours(f, f.primary_unclamped, np.zeros_like(f.secondary_unclamped)
                                                        + np.array([0.0, 0.0, 0.0, 1.0])))


def _back_normal_not_flipped(scene: Scene, shading: Shading) -> Shading:
    """The back face lit with the back material but +n: the oracle's back face of the scene with -n."""
    if not (scene.lighting and scene.light_model.two_side):
        return shading
    flipped = shade(scene.with_vertices(scene.vertices.position, -scene.vertices.normal, scene.vertices.color))
    return replace(shading, back=flipped.back)


def _flat_first_vertex(scene: Scene, shading: Shading) -> Shading:
    """Flat shading with the first vertex's colour (D3D's and Metal's convention) instead of the last's."""
    if scene.shade_model != "flat":
        return shading

    def change(_: str, f):
        pri, sec = f.primary.copy(), f.secondary.copy()
        for prim in primitives(scene.primitive, len(scene.vertices)):
            idx = list(prim)
            pri[idx[-1]], sec[idx[-1]] = f.primary[idx[0]], f.secondary[idx[0]]
        return replace(f, primary=pri, secondary=sec)

    return each_face(shading, change)


def _materials_black(prop: str) -> SceneTransform:
    return _materials(lambda m: replace(m, **{prop: BLACK}))


MESA = "Mesa 22.3 (llvmpipe), found by litmus: docs/mesa-findings.md"
SERENITY = "https://github.com/SerenityOS/serenity/pull/"

DEFECTS: dict[str, Defect] = {d.name: d for d in (
    Defect("NoEmission", "material emission e_cm left out", ("emission",), scene=_materials_black("emission")),
    Defect("AttenuatedEmission", "the first light's attenuation applied to the material emission too", ("emission",),
           output=edit_terms(_attenuated_emission)),
    Defect("NoSceneAmbient", "the global ambient a_cm * a_cs left out", ("ambient_scene",),
           scene=_light_model(ambient=BLACK)),
    Defect("SceneAmbientFromDiffuse", "the global ambient weighted by d_cm instead of a_cm", ("ambient_scene",),
           output=edit_terms(_scene_ambient_from_diffuse)),
    Defect("NoLightAmbient", "each light's ambient a_cm * a_cli left out", ("ambient_light",),
           scene=_light_values(ambient=BLACK)),
    Defect("AmbientNotAttenuated", "each light's ambient term added without its attenuation and spot factors",
           ("attenuation_position",), "Ursina-Lighting: https://github.com/Tusnad30/Ursina-Lighting/pull/4",
           output=edit_terms(_ambient_unscaled)),
    Defect("NoDiffuse", "the diffuse term left out", ("diffuse",), scene=_light_values(diffuse=BLACK)),
    Defect("DiffuseNotClamped", "n.VP not clamped at 0: lights behind the surface subtract", ("diffuse",),
           output=edit_terms(_diffuse_unclamped)),
    Defect("NoSpecular", "the specular term left out", ("specular_exponent",), scene=_light_values(specular=BLACK)),
    Defect("SpecularNotGated", "specular added where n.VP <= 0 (f_i left out): highlights on the unlit side",
           ("specular_exponent", "hard_regions"), "vispy: https://github.com/vispy/vispy/issues/1998",
           output=edit_terms(_specular_ungated)),
    Defect("ShininessOnePercentLow", "the specular exponent 1% low", ("specular_exponent", "hard_regions"),
           scene=_materials(lambda m: replace(m, shininess=m.shininess * 0.99))),
    Defect("ZeroPowZeroIsZero", "pow(0, 0) = 0: shininess 0 gives no specular where n.h <= 0 (GL: 0^0 = 1)",
           ("specular_exponent",), output=edit_terms(_zero_pow_zero_is_zero)),
    Defect("PhongInsteadOfBlinn", "the lecture's reflection vector (R.V)^n instead of GL's half vector",
           ("specular_exponent", "specular_local_eye_half_angle"),
           "vispy (moved to Blinn-Phong): https://github.com/vispy/vispy/pull/2091", specular="phong"),
    Defect("LocalViewerIgnored", "GL_LIGHT_MODEL_LOCAL_VIEWER ignored: the eye vector is always (0, 0, 1)",
           ("specular_local_eye_half_angle",),
           f"SerenityOS LibGL (the local / infinite viewer's eye vectors): {SERENITY}11905",
           scene=_light_model(local_viewer=False)),
    Defect("MesaZeroShininessAttenuated", "Mesa's specular factor at shininess 0 where n.h <= 0 < n.VP, attenuated",
           ("specular_exponent",), MESA, deviations=("attenuated_zero_shininess_lit",)),
    Defect("ConstantAttenuationIgnored", "k0 taken as 1", ("attenuation_position",),
           scene=_light_values(constant_attenuation=1.0)),
    Defect("LinearAttenuationIgnored", "k1 taken as 0", ("attenuation_position",),
           scene=_light_values(linear_attenuation=0.0)),
    Defect("QuadraticAttenuationIgnored", "k2 taken as 0", ("attenuation_position", "hard_regions"),
           scene=_light_values(quadratic_attenuation=0.0)),
    Defect("AttenuatedDirectionalLight", "attenuation applied to directional lights, the direction taken as a point",
           ("directional_positional",), output=edit_terms(_attenuated_directional)),
    Defect("PositionalWIgnored", "a positional light's P not divided by its w", ("directional_positional",),
           scene=_lights(_positional_w_ignored)),
    Defect("DirectionalAsPositional", "w = 0 ignored: a directional light lit as a point at (x, y, z)",
           ("directional_positional",), scene=_lights(_directional_as_point)),
    Defect("NoSpotExponent", "spot exponent ignored (treated as 0)", ("spot_exponent_direction",),
           scene=_light_values(spot_exponent=0.0)),
    Defect("SpotOffForDirectional", "the spot cone forced off (cutoff 180) for directional lights",
           ("spot_exponent_direction",),
           scene=_lights(lambda li: replace(li, spot_cutoff=180.0) if li.position[3] == 0.0 else li)),
    Defect("SpotCutoffInRadians", "the spot cutoff's cosine taken of degrees as if radians", ("spot_cutoff",),
           f"SerenityOS LibGL (a fix of the spot cutoff's angle): {SERENITY}11851",
           output=edit_terms(_spot_cutoff_in_radians)),
    Defect("SpotCutoffAsFullAngle", "the cutoff taken as the cone's full angle (half of it used)", ("spot_cutoff",),
           "cubos (spot angle half vs whole): https://github.com/GameDevTecnico/cubos/issues/1310",
           scene=_lights(lambda li: replace(li, spot_cutoff=li.spot_cutoff / 2.0) if li.is_spot else li)),
    Defect("SpotDirectionNotTransformed", "the spot direction left in object coordinates (no modelview)",
           ("light_transform",), scene=_lights(_spot_direction_untransformed)),
    Defect("LightPositionNotTransformed", "the light position taken as eye coordinates (no modelview)",
           ("light_transform",), scene=_lights(lambda li: replace(li, modelview=Light().modelview))),
    Defect("LightUsesDrawModelview", "lights transformed by the modelview current at draw time, not at glLight",
           ("light_transform",), scene=lambda s: replace(s, lights=tuple(replace(li, modelview=s.modelview)
                                                                          for li in s.lights))),
    Defect("StopsAtFirstDisabledLight", "the light loop ends at the first disabled light", ("many_lights",),
           scene=_stop_at_first_disabled),
    Defect("LastLightIgnored", "GL_LIGHT7 never lit (a loop to GL_MAX_LIGHTS - 1)", ("many_lights",),
           scene=_lights(lambda li: replace(li, enabled=False) if li.index == 7 else li)),
    Defect("BackMaterialIgnored", "back faces lit with the front material", ("two_sided",),
           scene=lambda s: replace(s, material=replace(s.material, back=s.material.front))),
    Defect("BackNormalNotFlipped", "back faces lit with +n instead of -n", ("two_sided",),
           "vsgExamples: https://github.com/vsg-dev/vsgExamples/pull/204", output=_back_normal_not_flipped),
    Defect("MesaZeroShininessBackFace", "Mesa's back-face specular factor at shininess 0 where n.h <= 0",
           ("two_sided",), MESA, deviations=("zero_shininess_lit_pow_back",)),
    Defect("AmbientAndDiffuseTracksDiffuse", "GL_AMBIENT_AND_DIFFUSE tracking the diffuse colour only",
           ("color_material",), f"SerenityOS LibGL: {SERENITY}15168",
           scene=_color_material(lambda face, mode: (face, "diffuse" if mode == "ambient_and_diffuse" else mode))),
    Defect("EmissionNotTracked", "glColorMaterial(GL_EMISSION) tracking nothing", ("color_material",),
           "xemu nv2a (colour material ambient / emissive): https://github.com/xemu-project/xemu/pull/17",
           scene=_color_material(lambda face, mode: None if mode == "emission" else (face, mode))),
    Defect("ColorMaterialFaceIgnored", "glColorMaterial's face ignored: both faces track", ("color_material",),
           scene=_color_material(lambda face, mode: ("front_and_back", mode))),
    Defect("NormalizeIgnored", "GL_NORMALIZE ignored", ("rescale_normal",),
           scene=lambda s: replace(s, normalize=False)),
    Defect("RescaleNormalIgnored", "GL_RESCALE_NORMAL ignored", ("rescale_normal",),
           scene=lambda s: replace(s, rescale_normal=False)),
    Defect("RescaleFactorFromModelview", "GL_RESCALE_NORMAL's factor from the modelview's row, not its inverse's",
           ("rescale_normal",), scene=_rescale_from_modelview),
    Defect("NormalsByModelview", "normals transformed by the modelview instead of its inverse transpose",
           ("rescale_normal",), "ByroRedux: https://github.com/matiaszanolli/ByroRedux/issues/16",
           scene=_normals_by_modelview),
    Defect("SeparateSpecularIgnored", "GL_SEPARATE_SPECULAR_COLOR ignored (specular summed before clamping)",
           ("separate_specular",), scene=_light_model(color_control="single")),
    Defect("SecondaryColourDropped", "the secondary colour never added to the colour sum", ("separate_specular",),
           output=_secondary_dropped),
    Defect("AlphaFromAmbient", "alpha taken from a_cm instead of d_cm", ("alpha_clamp",), output=_alpha_from_ambient),
    Defect("ColoursNotClamped", "colours returned unclamped", ("alpha_clamp",), output=_unclamped),
    Defect("VertexWNotDivided", "the eye-space vertex not divided by its w", ("vertex_w",), MESA,
           deviations=("eye_w_undivided",)),
    Defect("FlatFirstVertex", "flat shading with the first vertex's colour, not the provoking (last) one",
           ("shading_interpolation",), "the D3D / Metal convention that ANGLE emulates GL's over "
           "(its ProvokingVertexHelper): https://github.com/WebKit/WebKit/pull/4692", output=_flat_first_vertex),
    Defect("Bias0002", "every colour 0.002 too bright (below an 8-bit image's 1/255)", ("diffuse", "ambient_scene"),
           output=_colours(lambda c: c + 0.002)),
    Defect("TenBitColours", "colours computed at 10 bits", ("diffuse", "emission"),
           output=_colours(lambda c: np.round(c * 1023.0) / 1023.0)),
)}
"""Every defect by name."""


def owned_by(feature: str) -> list[Defect]:
    """The defects ``feature`` owns."""
    return [d for d in DEFECTS.values() if feature in d.owners]


def _backend_class(defect: Defect) -> type[DefectBackend]:
    """The defect as a backend class that builds with no arguments (the registry's ``module:Class`` form)."""

    def __init__(self: DefectBackend, name: str | None = None) -> None:
        DefectBackend.__init__(self, defect.scene, defect.output, name=name or defect.name, defect=defect.does,
                               specular=defect.specular, deviations=defect.deviations)

    return type(defect.name, (DefectBackend,), {"__init__": __init__, "__doc__": defect.does,
                                                "__module__": __name__})


globals().update({name: _backend_class(d) for name, d in DEFECTS.items()})
