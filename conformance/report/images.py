"""Pictures of an image-probe failure: the difference heatmap (with one shared colour scale), and the judged
pixel values as a small script the page loads, for the magnifier and the pixel readout.

The values go into a script, not a canvas read of the PNGs, because Chromium taints canvases for file://
images (getImageData fails), and a report must open from disk.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

HEAT_MAX = 2.0  # the heatmap spans 0 .. 2 L: beyond 2 L a pixel fails by itself
COLORMAP = "magma"
UNJUDGED_GREY = (96, 110, 128)


def load_pixels(base: Path, case: dict[str, Any]) -> dict[str, np.ndarray] | None:
    """expected, observed, limit (H, W, 4) and mask (H, W), bottom-up as GL; from the .npz, else the PNGs."""
    images = case.get("images") or {}
    if images.get("pixels") and (base / images["pixels"]).is_file():
        with np.load(base / images["pixels"]) as z:
            return {k: np.asarray(z[k]) for k in ("expected", "observed", "limit", "mask")}
    from PIL import Image

    try:  # results from before the .npz: 8-bit values only, no limit
        exp = np.asarray(Image.open(base / images["expected"]).convert("RGBA"), dtype=np.float64)[::-1] / 255.0
        obs = np.asarray(Image.open(base / images["observed"]).convert("RGBA"), dtype=np.float64)[::-1] / 255.0
        mask = np.asarray(Image.open(base / images["mask"]).convert("L"))[::-1] > 127
    except (KeyError, OSError):
        return None
    return {"expected": exp, "observed": obs, "limit": np.zeros_like(exp), "mask": mask}


def ratio_image(px: dict[str, np.ndarray]) -> np.ndarray:
    """max over channels of |observed - expected| / L on judged pixels, NaN elsewhere (H, W), bottom-up."""
    lim = px["limit"].astype(np.float64)
    diff = np.abs(px["observed"].astype(np.float64) - px["expected"].astype(np.float64))
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = np.where(lim > 0, diff / lim, np.where(diff > 0, np.inf, 0.0)).max(axis=-1)
    return np.where(px["mask"], ratio, np.nan)


def write_heatmap(px: dict[str, np.ndarray], path: Path) -> None:
    """|difference| / L through the colour map (0 .. 2 L), unjudged pixels grey; lossless PNG, native size."""
    import matplotlib
    from PIL import Image

    ratio = ratio_image(px)
    lut = (matplotlib.colormaps[COLORMAP](np.linspace(0.0, 1.0, 256))[:, :3] * 255).astype(np.uint8)
    index = (np.clip(np.nan_to_num(ratio, nan=0.0) / HEAT_MAX, 0.0, 1.0) * 255).astype(np.uint8)
    rgb = lut[index]
    rgb[np.isnan(ratio)] = UNJUDGED_GREY
    path.parent.mkdir(parents=True, exist_ok=True)
    Image.fromarray(rgb[::-1]).save(path)


def write_colour_scale(path: Path) -> None:
    """The heatmap's colour scale, once per report (SVG)."""
    import matplotlib
    from matplotlib.colors import Normalize
    from matplotlib.figure import Figure

    fig = Figure(figsize=(4.2, 0.9))
    fig.subplots_adjust(left=0.03, right=0.97, top=0.93, bottom=0.62)
    ax = fig.add_subplot()
    fig.colorbar(matplotlib.cm.ScalarMappable(Normalize(0.0, HEAT_MAX), COLORMAP), cax=ax, orientation="horizontal",
                 ticks=[0, 0.5, 1, 1.5, 2])
    ax.set_xlabel("|observed − expected| / L per pixel\n(1 = the limit L; 2 and beyond fails alone; grey: not judged)",
                  fontsize=7)
    ax.tick_params(labelsize=7)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, format="svg")


def write_heat_lut(path: Path) -> None:
    """The colour map as a script, so the magnifier draws the heatmap with the PNG's colours."""
    import matplotlib

    lut = (matplotlib.colormaps[COLORMAP](np.linspace(0.0, 1.0, 256))[:, :3] * 255).astype(int)
    colours = [f"#{r:02x}{g:02x}{b:02x}" for r, g, b in lut]
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(f"window.LITMUS_HEAT = {json.dumps(colours)};\n", encoding="utf-8")


def pixel_script(case_id: str, px: dict[str, np.ndarray], worst: Any) -> str:
    """A script defining the case's pixel values, rows top-down (as the PNGs), to the 4 decimals the readout
    shows, each rounded once from the stored value (rounding an already rounded value can move the last digit)."""
    h, w = px["mask"].shape

    def rows(a: np.ndarray) -> list:
        values = np.asarray(a, dtype=np.float64)[::-1]
        return np.array([float(f"{v:.4f}") for v in values.ravel()]).reshape(values.shape).tolist()

    ratio = ratio_image(px)
    data = {"w": w, "h": h, "expected": rows(px["expected"]), "observed": rows(px["observed"]),
            "limit": rows(px["limit"]), "mask": np.asarray(px["mask"])[::-1].astype(int).tolist(),
            "ratio": [[None if not np.isfinite(v) else round(float(v), 4) for v in row] for row in ratio[::-1]]}
    if worst:
        data["worst"] = [int(worst[0]), int(h - 1 - worst[1])]  # (x, row from the top)
    return (f"(window.LITMUS_PIXELS = window.LITMUS_PIXELS || {{}})[{json.dumps(case_id)}] = "
            f"{json.dumps(data, separators=(',', ':'))};\n")


def worst_pixel_values(px: dict[str, np.ndarray], worst: Any) -> dict[str, Any] | None:
    """The worst pixel's values for the page without JavaScript."""
    if not worst:
        return None
    x, y = int(worst[0]), int(worst[1])
    return {"x": x, "y": y, "expected": px["expected"][y, x].tolist(), "observed": px["observed"][y, x].tolist(),
            "limit": px["limit"][y, x].tolist(), "ratio": float(np.nan_to_num(ratio_image(px)[y, x]))}
