"""shadertoy-cli: render, validate and golden-check Shadertoy shaders headless.

The public Python API is the names in ``__all__``, importable from here::

    import shadertoy_cli as st

    shader = st.load_shader("chapters/04-lighting")      # a .glsl file, a folder or a chapter
    pixels = st.render_frame(shader, (640, 360), st.single_frame(time=2.0))
    report = st.lint_paths(["chapters"])                 # the site's compiler's verdict

They are loaded on first use, so ``import shadertoy_cli`` (and the CLI's start-up) stays cheap.
The core (source assembly, shader model, renderer, output, lint, golden) never imports click;
``shadertoy_cli.cli`` is the thin command-line layer over it. See docs/api.md.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

__version__ = "0.1.0"

#: public name -> the module that owns it
_EXPORTS: dict[str, str] = {
    # the shader model
    "Shader": "shadertoy_cli.shader",
    "load_shader": "shadertoy_cli.shader",
    "Pass": "shadertoy_cli.passes",
    "PassKind": "shadertoy_cli.passes",
    # a frame's explicit inputs and the timelines that make them
    "FrameInputs": "shadertoy_cli.frame",
    "single_frame": "shadertoy_cli.frame",
    "timeline": "shadertoy_cli.frame",
    # rendering
    "render_frame": "shadertoy_cli.render.api",
    "render_frames": "shadertoy_cli.render.api",
    "iter_frames": "shadertoy_cli.render.api",
    "gl_info": "shadertoy_cli.render.api",
    "render_sound": "shadertoy_cli.render.sound",
    "write_still": "shadertoy_cli.media.output",
    "read_image": "shadertoy_cli.media.output",
    # lint
    "lint_paths": "shadertoy_cli.lint.engine",
    "lint_shaders": "shadertoy_cli.lint.engine",
    "LintResult": "shadertoy_cli.lint.engine",
    # golden frames
    "Tolerance": "shadertoy_cli.golden.compare",
    "compare": "shadertoy_cli.golden.compare",
    # errors
    "ShadertoyError": "shadertoy_cli.errors",
    "CompileError": "shadertoy_cli.errors",
    "Diagnostic": "shadertoy_cli.errors",
}
#: (no public name may be a subpackage's: importing ``shadertoy_cli.lint`` binds that name)

__all__ = ["__version__", *_EXPORTS]


def __getattr__(name: str) -> Any:
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'shadertoy_cli' has no attribute {name!r}")
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(__all__)


if TYPE_CHECKING:  # what static checkers and IDEs see
    from shadertoy_cli.errors import CompileError, Diagnostic, ShadertoyError
    from shadertoy_cli.frame import FrameInputs, single_frame, timeline
    from shadertoy_cli.golden.compare import Tolerance, compare
    from shadertoy_cli.lint.engine import LintResult, lint_paths, lint_shaders
    from shadertoy_cli.media.output import read_image, write_still
    from shadertoy_cli.passes import Pass, PassKind
    from shadertoy_cli.render.api import gl_info, iter_frames, render_frame, render_frames
    from shadertoy_cli.render.sound import render_sound
    from shadertoy_cli.shader import Shader, load_shader
