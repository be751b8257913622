"""The GL side: one context, the compiled passes, frames in and pixel arrays out.

``Renderer`` owns every GL object it creates and releases them all in ``close()``. It runs in
whatever process creates it; the public API in :mod:`shadertoy_cli.render` runs it in a worker
process so a runaway shader can be killed.
"""

from __future__ import annotations

import os
import re
from typing import Any

import numpy as np

from shadertoy_cli.errors import CompileError, Diagnostic, GLUnavailable
from shadertoy_cli.frame import FrameInputs
from shadertoy_cli.passes import PassKind
from shadertoy_cli.shader import Shader
from shadertoy_cli.source import VERTEX_SHADER, Assembled, assemble, check_entry_point
from shadertoy_cli.uniforms import PassContext, values_for

#: Debian packages that provide EGL + Mesa's llvmpipe.
GL_PACKAGES = "libegl1 libegl-mesa0 libgl1-mesa-dri libgbm1"

# Mesa: "0:12(5): error: ..."; also NVIDIA "0(12) : error C0000: ..."
_MESA_RE = re.compile(r"^\s*(\d+):(\d+)\((\d+)\):\s*(error|warning)\s*:\s*(.*)$")
_NV_RE = re.compile(r"^\s*(\d+)\((\d+)\)\s*:\s*(error|warning)\s*\w*\s*:\s*(.*)$")


def create_context(backend: str | None = None) -> Any:
    """A standalone GL 3.3+ context: EGL by default, ``$SHADERTOY_GL_BACKEND`` may choose another."""
    import moderngl

    backend = backend or os.environ.get("SHADERTOY_GL_BACKEND", "egl")
    kwargs: dict[str, Any] = {"require": 330}
    if backend and backend != "default":
        kwargs["backend"] = backend
    try:
        return moderngl.create_standalone_context(**kwargs)
    except Exception as e:  # glcontext raises plain Exceptions with the loader's words
        raise GLUnavailable(
            f"error: cannot create an OpenGL context with the {backend!r} backend ({e}); "
            f"install Mesa's EGL and llvmpipe: apt-get install {GL_PACKAGES}"
        ) from None


def gl_info(ctx: Any) -> dict[str, str]:
    info = ctx.info
    return {k: str(info.get(k, "")) for k in ("GL_VENDOR", "GL_RENDERER", "GL_VERSION")}


def mesa_column(text: str, mesa_col: int) -> int:
    """Mesa's column as a real 1-based column of ``text``: Mesa counts 1-based, but a run of
    whitespace as one column (measured on Mesa 22.3)."""
    col = 1
    i = 0
    while i < len(text) and col < mesa_col:
        if text[i] in " \t":
            while i < len(text) and text[i] in " \t":
                i += 1
        else:
            i += 1
        col += 1
    return i + 1


def parse_gl_log(log: str, assembled: Assembled) -> list[Diagnostic]:
    """A driver's compile log as diagnostics at the user's own file and line."""
    out: list[Diagnostic] = []
    for raw in log.splitlines():
        m = _MESA_RE.match(raw)
        if m:
            line, sev, msg = int(m.group(2)), m.group(4), m.group(5)
            col = mesa_column(assembled.source_line(line), int(m.group(3)))
        else:
            m2 = _NV_RE.match(raw)
            if not m2:
                if re.search(r"\berror\b", raw, re.I) and raw.strip() and not out:
                    out.append(Diagnostic(assembled.wrapper_path, None, None, "error",
                                          raw.strip()))
                continue
            line, col, sev, msg = int(m2.group(2)), None, m2.group(3), m2.group(4)
        path, uline, ucol = assembled.locate(line, col)
        src = assembled.user_source_line(path, uline) if uline else None
        out.append(Diagnostic(path, uline, ucol, sev, msg.strip(), None, src))
    return out


class Renderer:
    """Compiled passes of one shader at one size, ready to draw frames.

    Only the Image pass is drawn for now; the structure (one program per pass, targets per
    pass) is where Buffers A-D and Cube A slot in."""

    def __init__(self, shader: Shader, size: tuple[int, int], *, float_output: bool = False,
                 zero_init: bool = True, ctx: Any = None):
        self.shader = shader
        self.width, self.height = size
        self.float_output = float_output
        self._objects: list[Any] = []
        self._own_ctx = ctx is None
        self.ctx = ctx or create_context()
        try:
            self._build(zero_init)
        except BaseException:
            self.close()
            raise

    # -- construction ------------------------------------------------------------------------
    def _keep(self, obj: Any) -> Any:
        self._objects.append(obj)
        return obj

    def _compile(self, assembled: Assembled) -> Any:
        import moderngl

        try:
            return self._keep(self.ctx.program(vertex_shader=VERTEX_SHADER,
                                               fragment_shader=assembled.source))
        except moderngl.Error as e:
            diags = parse_gl_log(str(e), assembled)
            if not diags:
                diags = [Diagnostic(assembled.wrapper_path, None, None, "error",
                                    str(e).strip().splitlines()[-1] if str(e).strip() else
                                    "compile failed")]
            raise CompileError(diags) from None

    def _build(self, zero_init: bool) -> None:
        image = self.shader.image
        problem = check_entry_point(image)
        if problem is not None:
            raise CompileError([problem])
        self.assembled = assemble(image, self.shader.common, zero_init=zero_init)
        self.program = self._compile(self.assembled)
        quad = np.array([-1, -1, 1, -1, -1, 1, 1, 1], dtype="f4")
        self.vbo = self._keep(self.ctx.buffer(quad.tobytes()))
        self.vao = self._keep(self.ctx.vertex_array(self.program, [(self.vbo, "2f", "pos")]))
        dtype = "f4" if self.float_output else "f1"
        self.color = self._keep(self.ctx.texture((self.width, self.height), 4, dtype=dtype))
        self.fbo = self._keep(self.ctx.framebuffer(color_attachments=[self.color]))
        self.pass_ctx = PassContext(self.width, self.height)

    # -- frames ------------------------------------------------------------------------------
    def _set_uniforms(self, prog: Any, kind: PassKind, inputs: FrameInputs) -> None:
        for name, value in values_for(kind, inputs, self.pass_ctx).items():
            if name not in prog:
                continue
            u = prog[name]
            if isinstance(value, tuple) and value and isinstance(value[0], tuple):
                u.write(np.array(value, dtype="f4").tobytes())
            else:
                u.value = value

    def draw(self, inputs: FrameInputs) -> None:
        """Draw one frame into the target (no readback)."""
        import moderngl

        self._set_uniforms(self.program, PassKind.IMAGE, inputs)
        self.fbo.use()
        self.ctx.viewport = (0, 0, self.width, self.height)
        self.vao.render(moderngl.TRIANGLE_STRIP)

    def read(self) -> np.ndarray:
        """The target as an (h, w, 4) array, row 0 = top of the image."""
        dtype = "f4" if self.float_output else "f1"
        data = self.fbo.read(components=4, dtype=dtype)
        arr = np.frombuffer(data, dtype=np.float32 if self.float_output else np.uint8)
        return arr.reshape(self.height, self.width, 4)[::-1].copy()

    def render(self, inputs: FrameInputs) -> np.ndarray:
        self.draw(inputs)
        return self.read()

    def finish(self) -> None:
        self.ctx.finish()

    def close(self) -> None:
        for obj in reversed(self._objects):
            try:
                obj.release()
            except Exception:
                pass
        self._objects.clear()
        if self._own_ctx and getattr(self, "ctx", None) is not None:
            try:
                self.ctx.release()
            except Exception:
                pass
            self.ctx = None

    def __enter__(self) -> "Renderer":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
