"""Golden-frame references: the reference PNGs and their JSON sidecars, read and written.

A sidecar records the case, the frame's inputs and the renderer that made the reference (so a
check can say when a difference may come from a different renderer). Writes are atomic: a
reference is never half-written.
"""

from __future__ import annotations

import json
import os
import re
from pathlib import Path
from typing import Any

import numpy as np

from shadertoy_cli import __version__

from shadertoy_cli.media import output, reading
from shadertoy_cli.errors import InputError, OutputError, ShadertoyError
from shadertoy_cli.golden.manifest import Case, FrameSpec

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def read_reference(path: Path) -> np.ndarray:
    """A reference PNG as an (h, w, c) uint8 array; raises InputError when it is not one."""
    with reading.open_regular(path, "the reference") as (f, _size):
        head = f.read(8)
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


#: a sidecar is a few hundred bytes; one over this is not ours
MAX_SIDECAR_BYTES = 1 << 20


def _load_sidecar(reference: Path) -> tuple[dict[str, Any] | None, str | None]:
    """(the sidecar's data, None), (None, None) when there is none, or (None, what is wrong)."""
    path = sidecar_path(reference)
    if not os.path.lexists(path):
        return None, None
    try:
        data = json.loads(reading.read_regular(path, MAX_SIDECAR_BYTES, "the sidecar"
                                               ).decode("utf-8"))
    except ShadertoyError as e:
        return None, e.message
    except UnicodeDecodeError:
        return None, "the sidecar is not UTF-8 text"
    except ValueError as e:
        return None, f"the sidecar is not valid JSON ({e})"
    if not isinstance(data, dict):
        return None, "the sidecar is not a JSON object"
    return data, None


def read_sidecar(reference: Path) -> dict[str, Any] | None:
    """The reference's sidecar, or None when it has none or it cannot be read (see
    :func:`sidecar_problem`)."""
    return _load_sidecar(reference)[0]


def sidecar_problem(reference: Path) -> str | None:
    """What is wrong with the reference's sidecar (a corrupt or unreadable JSON), or None when
    it is fine or absent (a hand-made reference may have none)."""
    return _load_sidecar(reference)[1]


def renderer_name(gl: dict[str, str]) -> str:
    return f"{gl.get('GL_RENDERER', '?')}, {gl.get('GL_VERSION', '?')} ({gl.get('GL_VENDOR', '?')})"


def _check_stays_inside(path: Path, folder: Path) -> None:
    """An update writes through a reference that is a symlink (as every output does) only when
    it leads to a file inside the references folder: a cloned repository whose
    ``golden/x.png`` links to ``~/.bashrc`` must not have ``golden update`` overwrite it."""
    if not path.is_symlink():
        return
    target = os.path.realpath(path)
    inside = os.path.realpath(folder)
    if os.path.commonpath([target, inside]) != inside:
        raise OutputError(f"is a symlink to {target}, outside the references folder "
                          f"{folder}; golden update writes only inside it (remove the link to "
                          "make a new reference)", path=path)


def write_reference(case: Case, frame: FrameSpec, arr: np.ndarray, gl: dict[str, str]) -> Path:
    """Write one reference and its sidecar, each atomically (never half-written)."""
    ref = case.reference(frame)
    try:
        ref.parent.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise OutputError(f"cannot create the references folder: {e.strerror or e}",
                          path=ref.parent) from None
    for path in (ref, sidecar_path(ref)):
        _check_stays_inside(path, ref.parent)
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
