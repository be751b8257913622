"""Golden-frame references: the reference PNGs and their JSON sidecars, read and written.

A sidecar records the case, the frame's inputs and the renderer that made the reference (so a
check can say when a difference may come from a different renderer). Writes are atomic: a
reference is never half-written.
"""

from __future__ import annotations

import json
import re
from pathlib import Path
from typing import Any

import numpy as np

from shadertoy_cli import __version__

from shadertoy_cli.media import output
from shadertoy_cli.errors import InputError, OutputError, ShadertoyError
from shadertoy_cli.golden.manifest import Case, FrameSpec

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def read_reference(path: Path) -> np.ndarray:
    """A reference PNG as an (h, w, c) uint8 array; raises InputError when it is not one."""
    try:
        with open(path, "rb") as f:
            head = f.read(8)
    except OSError as e:
        raise InputError(f"cannot read the reference: {e.strerror or e}", path=path) from None
    if head != PNG_SIGNATURE:
        raise InputError("the reference is not a PNG file", path=path)
    try:
        arr = output.read_image(path)
    except ShadertoyError as e:
        raise InputError(f"the reference is a corrupt PNG ({e.message})", path=path) from None
    if arr.dtype != np.uint8:
        raise InputError("the reference is not an 8-bit PNG", path=path)
    return arr


def sidecar_path(reference: Path) -> Path:
    return reference.with_suffix(".json")


def read_sidecar(reference: Path) -> dict[str, Any] | None:
    try:
        data = json.loads(sidecar_path(reference).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    return data if isinstance(data, dict) else None


def renderer_name(gl: dict[str, str]) -> str:
    return f"{gl.get('GL_RENDERER', '?')}, {gl.get('GL_VERSION', '?')} ({gl.get('GL_VENDOR', '?')})"


def write_reference(case: Case, frame: FrameSpec, arr: np.ndarray, gl: dict[str, str]) -> Path:
    """Write one reference and its sidecar, each atomically (never half-written)."""
    ref = case.reference(frame)
    try:
        ref.parent.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise OutputError(f"cannot create the references folder: {e.strerror or e}",
                          path=ref.parent) from None
    output.write_still(ref, arr)
    inputs = frame.inputs(case.mouse)
    meta = {
        "case": case.name, "size": list(case.size), "iTime": inputs.time,
        "iFrame": inputs.frame, "fps": frame.fps, "mouse": list(case.mouse),
        "renderer": {k: gl.get(k, "") for k in ("GL_VENDOR", "GL_RENDERER", "GL_VERSION")},
        "tool": f"shadertoy-cli {__version__}",
    }
    with output.atomic_path(sidecar_path(ref)) as tmp:
        text = json.dumps(meta, indent=2)
        text = re.sub(r"\[\s+([^\[\]{}]*?)\s+\]", lambda m: "[" + re.sub(r",\s+", ", ",
                      m.group(1)) + "]", text)  # short lists on one line
        Path(tmp).write_text(text + "\n", encoding="utf-8")
    return ref
