"""Checks beyond the compiler: what the site rejects or treats differently.

Shared by ``shadertoy lint`` and ``shadertoy render`` (which fails early with the same messages).
"""

from __future__ import annotations

from shadertoy_cli.errors import CompileError, Diagnostic
from shadertoy_cli.passes import Pass
from shadertoy_cli.shader import Shader
from shadertoy_cli.source import check_entry_point


def site_checks(pass_: Pass) -> list[Diagnostic]:
    """Diagnostics for one pass's own code (before compiling)."""
    out = []
    d = check_entry_point(pass_)
    if d is not None:
        out.append(d)
    return out


def precheck(shader: Shader) -> None:
    """Raise :class:`CompileError` with every site-check error of the shader's passes."""
    diags = [d for p in shader.passes.values() for d in site_checks(p) if d.severity == "error"]
    if diags:
        raise CompileError(diags)
