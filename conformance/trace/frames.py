"""A trace's frames as images: ``apitrace replay --snapshot=frame`` (glretrace) under Xvfb, on llvmpipe.

glretrace opens its window small and grows it to the size the trace's first glViewport (apitrace's fake one,
recorded at the first glXMakeCurrent) asks for, and Mesa 22.3's software GLX (drisw) evidently takes up the new size
only at the next glXSwapBuffers: the first frame of a replay is drawn into a 32x32 buffer and the rest of its
snapshot is uninitialised memory (frames 1 and later are right). So ``snapshots`` replays the trace twice in one
glretrace process, which keeps the window (and its size) from the first pass, and takes the second pass's images;
the second pass's contexts are made afresh by the trace's own glXCreateContext, so each frame starts from the same
state as in the program.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
from PIL import Image

from .programs import TraceToolError, require, under_xvfb

_SNAPSHOT = re.compile(r"(\d{10})\.png")


def replay_images(trace: Path, out_dir: Path, passes: int = 1) -> list[Path]:
    """Every frame's snapshot, in order, of replaying the trace ``passes`` times in one glretrace process."""
    require("apitrace", "glretrace")
    trace = Path(trace).resolve()
    out_dir.mkdir(parents=True, exist_ok=True)
    prefix = out_dir.resolve() / f"{trace.stem}-replay-"
    for old in prefix.parent.glob(prefix.name + "*.png"):
        old.unlink()
    under_xvfb(["apitrace", "replay", "--call-nos=no", "--snapshot=frame", f"--snapshot-prefix={prefix}",
                *[str(trace)] * passes], f"replaying {trace.name}")
    found = sorted(prefix.parent.glob(prefix.name + "*.png"))
    return sorted(found, key=lambda p: int(_SNAPSHOT.search(p.name).group(1)))  # type: ignore[union-attr]


def snapshots(trace: Path, out_dir: Path) -> dict[int, Path]:
    """Frame index -> PNG of that frame as glretrace draws it (the second of two passes: module docstring)."""
    images = replay_images(trace, out_dir, passes=2)
    if len(images) % 2:
        raise TraceToolError(f"replaying {Path(trace).name} twice gave {len(images)} frames, not an even number")
    frames = len(images) // 2
    out = {}
    for k, image in enumerate(images):
        if k < frames:
            image.unlink()
        else:
            out[k - frames] = image.rename(out_dir.resolve() / f"{Path(trace).stem}-frame{k - frames}.png")
    return out


def read_frame(png: Path) -> np.ndarray:
    """A snapshot as an (H, W, 4) float64 array of RGBA in [0, 1], row 0 the window's bottom row (GL's y = 0).

    glretrace writes PNGs top row first, so the rows are turned over; its snapshots carry no alpha channel,
    which reads as 1."""
    with Image.open(png) as image:
        rgba = np.asarray(image.convert("RGBA"), dtype=np.float64) / 255.0
    return np.ascontiguousarray(rgba[::-1])
