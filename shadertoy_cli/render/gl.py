"""The GL side: one context, the compiled passes, frames in and pixel arrays out.

``Renderer`` owns every GL object it creates and releases them all in ``close()``. It runs in
whatever process creates it; the public API in :mod:`shadertoy_cli.render.api` runs it in a worker
process so a runaway shader can be killed.

Each frame runs the passes in the site's order (Buffer A-D, Cube A, Image). Buffers are RGBA32F
and double-buffered: a pass drawing into a buffer writes its back texture, which then becomes
the front. A pass reading a buffer samples its front texture, so a buffer drawn earlier this
frame gives this frame's data, and itself or a later one gives the previous frame's.
"""

from __future__ import annotations

import ctypes
import os
import re
from dataclasses import dataclass, field
from typing import Any, Callable, cast

import numpy as np

from shadertoy_cli.errors import CompileError, Diagnostic, GLUnavailable, InputError
from shadertoy_cli.frame import FrameInputs
from shadertoy_cli.passes import (BUFFER_PASSES, CUBE_A, CUBE_SIZE, SOUND_BLOCK, ChannelInput,
                                  InputKind, Pass, PassKind, sound_input_problem)
from shadertoy_cli.render.channels import (detach, load_texture, make_sampler, read_key,
                                           site_samplers, texture_key, unbound_texture)
from shadertoy_cli.shader import Shader
from shadertoy_cli.source import (FRAG_OFFSET_UNIFORM, VERTEX_SHADER, Assembled, assemble,
                                  check_entry_point)
from shadertoy_cli.uniforms import BY_NAME, PassContext, values_for

#: Debian packages that provide EGL + Mesa's llvmpipe.
GL_PACKAGES = "libegl1 libegl-mesa0 libgl1-mesa-dri libgbm1"

# Mesa: "0:12(5): error: ..."; also NVIDIA "0(12) : error C0000: ..."
_MESA_RE = re.compile(r"^\s*(\d+):(\d+)\((\d+)\):\s*(preprocessor\s+)?(error|warning)\s*:\s*(.*)$")
_NV_RE = re.compile(r"^\s*(\d+)\((\d+)\)\s*:\s*(error|warning)\s*\w*\s*:\s*(.*)$")

# Cube faces in GL order +X -X +Y -Y +Z -Z: (major axis, s axis, t axis) of GL's face mapping
_FACES = (
    ((1, 0, 0), (0, 0, -1), (0, -1, 0)),
    ((-1, 0, 0), (0, 0, 1), (0, -1, 0)),
    ((0, 1, 0), (1, 0, 0), (0, 0, 1)),
    ((0, -1, 0), (1, 0, 0), (0, 0, -1)),
    ((0, 0, 1), (1, 0, 0), (0, -1, 0)),
    ((0, 0, -1), (-1, 0, 0), (0, -1, 0)),
)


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
            f"cannot create an OpenGL context with the {backend!r} backend ({e}); "
            f"install Mesa's EGL and llvmpipe: apt-get install {GL_PACKAGES}"
        ) from None


def gil_free_finish(ctx: Any) -> Callable[[], None]:
    """``glFinish`` for ``ctx`` called through ctypes, which lets go of the GIL while the GL
    work finishes (moderngl's ``ctx.finish()`` holds it: the worker's sending thread would
    stand still for as long as a frame takes). ``ctx.finish`` where the address is not found."""
    try:
        address = ctx.mglo._context.load("glFinish")
        if address:
            return ctypes.CFUNCTYPE(None)(address)
    except Exception:  # another moderngl or backend: the GIL is held, nothing else changes
        pass
    return ctx.finish


def context_info(ctx: Any) -> dict[str, str]:
    """The vendor, renderer and version of ``ctx``."""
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
            line = assembled.physical_line(int(m.group(2)), int(m.group(1)))
            sev, msg = m.group(5), m.group(6)
            col: int | None = mesa_column(assembled.source_line(line), int(m.group(3)))
            if m.group(4):  # Mesa's preprocessor gives the directive's end: find the name
                named = re.search(r"\bmacro (\w+)", msg)
                at = assembled.source_line(line).find(named.group(1)) if named else -1
                col = at + 1 if at >= 0 else None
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


def _write_uniform(u: Any, name: str, value: object) -> None:
    """Set a uniform. Arrays (``Uniform.array`` in the table) are written as raw floats, cut to
    the elements the compiler kept: it drops trailing elements a shader never reads."""
    if BY_NAME[name].array:
        n = max(1, getattr(u, "array_length", 1))
        u.write(np.array(value, dtype="f4")[:n].tobytes())
    else:
        u.value = value


#: Mesa's line-less link error for a function in a call cycle
_RECURSION_RE = re.compile(r"function `[^`']*?\b([A-Za-z_]\w*)\s*\([^`']*' has static recursion")


def map_recursion(diags: list[Diagnostic], passes: list[Pass]) -> list[Diagnostic]:
    """Mesa's "function `float f(float)' has static recursion" carries no line: put it where
    ``shadertoy lint`` puts glslang's, at the function's definition in the user's own file,
    in lint's words. ``passes``: the user code compiled in (Common first, then the pass)."""
    from shadertoy_cli.checks.analysis import Analysis, is_word

    names = [m.group(1) for d in diags if d.line is None
             and (m := _RECURSION_RE.search(d.message))]
    if not names:
        return diags
    analyses = [Analysis(p, after_common=i > 0) for i, p in enumerate(passes)]
    out: list[Diagnostic] = []
    for d in diags:
        m = _RECURSION_RE.search(d.message) if d.line is None else None
        found = None
        if m is not None:
            name = m.group(1)
            for a in analyses:
                if name in a.functions:
                    found = a, name
        if found is None:
            out.append(d)
            continue
        a, name = found
        callee = None
        for lo, hi in a.functions[name]:
            body = a.statements[lo:hi]
            for other in sorted(names, key=lambda n: n == name):  # another in the cycle first
                i = body.find(other + "(")
                while i >= 0 and i > 0 and is_word(body[i - 1]):
                    i = body.find(other + "(", i + 1)
                if i >= 0 and callee is None:
                    callee = other
        how = f"`{name}` calls `{callee or name}`, which leads back to it"
        line, col = a.position(a.definitions[name])
        out.append(Diagnostic(a.pass_.path, line, col, "error",
                              f"recursion is not allowed in GLSL ES: {how}", None,
                              a.line_text(line)))
    return out


def compile_program(ctx: Any, assembled: Assembled, passes: list[Pass] | None = None) -> Any:
    """A GL program for an assembled pass; compile errors as diagnostics at the user's lines
    (``passes``, the user code in it, lets a line-less link error find its function)."""
    import moderngl

    try:
        return ctx.program(vertex_shader=VERTEX_SHADER, fragment_shader=assembled.source)
    except moderngl.Error as e:
        diags = parse_gl_log(str(e), assembled)
        if not diags:
            text = str(e).strip()
            diags = [Diagnostic(assembled.wrapper_path, None, None, "error",
                                text.splitlines()[-1] if text else "compile failed")]
        if passes:
            diags = map_recursion(diags, passes)
        raise CompileError(diags) from None


class GLOwner:
    """Owns the GL objects it makes (``_keep``) and releases them all, then its context if it
    made it, in ``close()``."""

    def __init__(self, ctx: Any = None):
        self._objects: list[Any] = []
        self._own_ctx = ctx is None
        self.ctx = ctx or create_context()
        self._finish = gil_free_finish(self.ctx)

    def _keep(self, obj: Any) -> Any:
        self._objects.append(obj)
        return obj

    @property
    def _gl(self) -> Any:
        """The moderngl module (imported only in the process that does GL work)."""
        import moderngl

        return moderngl

    def finish(self) -> None:
        """Wait for the GL work issued so far, letting other threads run meanwhile."""
        self._finish()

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

    def __enter__(self):  # type: ignore[no-untyped-def]
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


@dataclass
class _Target:
    """A buffer's double-buffered textures (front = latest completed render)."""

    textures: list[Any]
    fbos: list[Any]
    front: int = 0
    mipmaps: bool = False

    @property
    def texture(self) -> Any:
        return self.textures[self.front]


@dataclass
class _PassGL:
    pass_: Pass
    assembled: Assembled
    program: Any
    vao: Any
    #: the program over a zero-area triangle: draws nothing (see Renderer._prime)
    prime_vao: Any
    bindings: list[tuple[int, ChannelInput]] = field(default_factory=list)


class Renderer(GLOwner):
    """Compiled passes of one shader at one size, ready to draw frames."""

    def __init__(self, shader: Shader, size: tuple[int, int], *, float_output: bool = False,
                 zero_init: bool = True, ctx: Any = None, cube_size: int = CUBE_SIZE,
                 stand_in: str | None = None, region: tuple[int, int, int, int] | None = None,
                 media: dict[str, Any] | None = None):
        """``media`` holds the file inputs already read (:func:`channels.read_input
        <shadertoy_cli.render.channels.read_input>`, by ``read_key``; the rest are read here).
        ``region`` (x, y, w, h; y down from the top) draws only that part of the Image pass
        of a ``size`` image, as a tile: ``fragCoord`` and ``iResolution`` stay those of the whole
        image (buffers, if any, are drawn whole), and :meth:`read` returns the region alone."""
        self.shader = shader
        self.width, self.height = size
        self.region = region
        self.out_size = (region[2], region[3]) if region else (self.width, self.height)
        self.float_output = float_output
        self.zero_init = zero_init
        self.cube_size = cube_size
        self.stand_in = stand_in
        self.media = media or {}
        super().__init__(ctx)
        try:
            self._build()
        except BaseException:
            self.close()
            raise

    # -- construction ------------------------------------------------------------------------
    def _compile(self, assembled: Assembled, passes: list[Pass] | None = None) -> Any:
        return self._keep(compile_program(self.ctx, assembled, passes))

    def _build(self) -> None:
        quad = np.array([-1, -1, 1, -1, -1, 1, 1, 1], dtype="f4")
        self.vbo = self._keep(self.ctx.buffer(quad.tobytes()))
        self.nothing = self._keep(self.ctx.buffer(np.zeros(6, "f4").tobytes()))
        self._samplers: dict[tuple, Any] = {}
        self._textures: dict[str, tuple[Any, tuple[float, float, float]]] = {}
        self._mipmapped: set[str] = set()
        self.targets: dict[str, _Target] = {}
        self.passes: list[_PassGL] = []
        drawn = [p for p in self.shader.in_render_order() if p.kind is not PassKind.SOUND]
        # every problem in every pass is reported at once
        problems = [d for p in drawn if (d := check_entry_point(p)) is not None]
        if problems:
            raise CompileError(problems)
        errors: list[Diagnostic] = []
        for p in drawn:
            assembled = assemble(p, self.shader.common, zero_init=self.zero_init,
                                 driver=True, frag_offset=self.region is not None)
            try:
                prog = self._compile(assembled, [c for c in (self.shader.common, p) if c])
            except CompileError as e:
                errors += e.diagnostics
                continue
            vao = self._keep(self.ctx.vertex_array(prog, [(self.vbo, "2f", "pos")]))
            prime = self._keep(self.ctx.vertex_array(prog, [(self.nothing, "2f", "pos")]))
            self.passes.append(_PassGL(p, assembled, prog, vao, prime))
        if errors:
            raise CompileError(errors)
        # targets: buffers RGBA32F double-buffered, Cube A RGBA16F double-buffered, Image 8-bit
        for pg in self.passes:
            name = pg.pass_.name
            if pg.pass_.kind is PassKind.BUFFER:
                self.targets[name] = self._double((self.width, self.height), "f4")
            elif pg.pass_.kind is PassKind.CUBEMAP:
                self.targets[name] = self._double_cube(self.cube_size)
        dtype = "f4" if self.float_output else "f1"
        self.color = self._keep(self.ctx.texture(self.out_size, 4, dtype=dtype))
        self.fbo = self._keep(self.ctx.framebuffer(color_attachments=[self.color]))
        # a buffer's or Cube A's filter and wrap as the site's player leaves them on its textures
        buffer_samplers = site_samplers(self.shader)
        for pg in self.passes:
            for i, ch in enumerate(pg.pass_.channels):
                if ch is None:
                    continue
                if (pg.pass_.name, i) in buffer_samplers:
                    ch = ChannelInput(ch.kind, ch.source, buffer_samplers[(pg.pass_.name, i)])
                if ch.kind in (InputKind.BUFFER, InputKind.CUBEMAP) and ch.source in BUFFER_PASSES:
                    if ch.source not in self.targets:
                        raise InputError(f"iChannel{i} reads {ch.source}, but the shader has "
                                         "no such pass", path=pg.pass_.path)
                    if ch.sampler.filter == "mipmap":
                        self.targets[ch.source].mipmaps = True
                elif ch.kind is InputKind.UNAVAILABLE:
                    if self.stand_in is None:
                        raise InputError(
                            f"iChannel{i} is a {ch.source} input, which cannot exist offline; "
                            "bind a still image in its place with --stand-in FILE or "
                            f"`iChannel{i} = {{ media = \"{ch.source}\", still = \"FILE\" }}` "
                            "in shadertoy.toml", path=pg.pass_.path)
                    ch = ChannelInput(InputKind.TEXTURE, self.stand_in, ch.sampler)
                    self._load_texture(ch)
                elif ch.kind is not InputKind.KEYBOARD:
                    self._load_texture(ch)
                pg.bindings.append((i, ch))
        self.keyboard = self._keep(self.ctx.texture((256, 3), 1, dtype="f1"))
        self.keyboard.filter = (self._gl.NEAREST, self._gl.NEAREST)
        self._unbound = unbound_texture(self.ctx)
        self._prime()

    def _prime(self) -> None:
        """Draw each pass once over a zero-area triangle, with the textures, samplers and target
        its frames draw with: no fragment runs and nothing changes, but a driver that makes a
        program's machine code at its first draw (llvmpipe does: seconds, for a big shader)
        makes it now, as part of compiling, rather than in frame 0."""
        inputs = FrameInputs()
        for pg in self.passes:
            self._bind_channels(pg, inputs)
            if pg.pass_.kind is PassKind.CUBEMAP:
                self._face_fbo.use()
            elif pg.pass_.kind is PassKind.BUFFER:
                target = self.targets[pg.pass_.name]
                target.fbos[1 - target.front].use()
            else:
                self.fbo.use()
            pg.prime_vao.render(self._gl.TRIANGLES)
            detach(self._unbound)
            self.finish()

    def _double(self, size: tuple[int, int], dtype: str) -> _Target:
        texs, fbos = [], []
        for _ in range(2):
            t = self._keep(self.ctx.texture(size, 4, dtype=dtype))
            t.write(np.zeros((size[1], size[0], 4), np.float32 if dtype == "f4" else np.float16))
            texs.append(t)
            fbos.append(self._keep(self.ctx.framebuffer(color_attachments=[t])))
        return _Target(texs, fbos)

    def _double_cube(self, n: int) -> _Target:
        texs = []
        for _ in range(2):
            t = self._keep(self.ctx.texture_cube((n, n), 4, dtype="f2"))
            zero = np.zeros((n, n, 4), np.float16).tobytes()
            for face in range(6):
                t.write(face, zero)
            texs.append(t)
        # faces are drawn into one 2D face target, then copied into the cube GPU-side
        self._face = self._keep(self.ctx.texture((n, n), 4, dtype="f2"))
        self._face_fbo = self._keep(self.ctx.framebuffer(color_attachments=[self._face]))
        self._face_buf = self._keep(self.ctx.buffer(reserve=n * n * 8))
        return _Target(texs, [])

    def _load_texture(self, ch: ChannelInput) -> None:
        key = texture_key(ch)
        if key not in self._textures:
            tex, res = load_texture(self.ctx, ch, self.media.get(read_key(ch)))
            self._textures[key] = (self._keep(tex), res)
            if ch.sampler.filter == "mipmap":
                self._mipmapped.add(key)
        elif ch.sampler.filter == "mipmap" and key not in self._mipmapped:
            # one file on two channels shares a texture: the site gives each input a texture
            # of its own, built with its own mipmaps; a mipmap reader after a non-mipmap one
            # read an incomplete texture, (0, 0, 0, 1)
            self._textures[key][0].build_mipmaps()
            self._mipmapped.add(key)

    def _sampler(self, s: Any, cube_or_3d: bool) -> Any:
        key = (s.filter, s.wrap, cube_or_3d)
        if key not in self._samplers:
            self._samplers[key] = self._keep(make_sampler(self.ctx, s, cube_or_3d))
        return self._samplers[key]

    # -- frames ------------------------------------------------------------------------------
    def _bind_channels(self, pg: _PassGL, inputs: FrameInputs) -> PassContext:
        res = [(0.0, 0.0, 0.0)] * 4
        for i, ch in pg.bindings:
            if ch.source in self.targets:
                target = self.targets[ch.source]
                tex = target.texture
                n = self.cube_size
                res[i] = (float(n), float(n), 1.0) if ch.source == CUBE_A else (
                    float(self.width), float(self.height), 1.0)
            elif ch.kind is InputKind.KEYBOARD:
                self.keyboard.write(inputs.keyboard)
                tex = self.keyboard
                # Cube A's uniforms come from effect.js SetUniforms, whose keyboard branch only
                # binds the texture (``texID[i] = keyboard.mTexture;``): its resolution stays 0
                cube = pg.pass_.kind is PassKind.CUBEMAP
                res[i] = (0.0, 0.0, 0.0) if cube else (256.0, 3.0, 1.0)
            else:
                tex, res[i] = self._textures[texture_key(ch)]
            tex.use(location=i)
            sampler = ch.sampler
            if ch.kind is InputKind.KEYBOARD:
                sampler = type(ch.sampler)(filter="nearest", wrap="clamp")
            self._sampler(sampler, ch.kind in (InputKind.CUBEMAP, InputKind.VOLUME)).use(
                location=i)
        prog = pg.program
        for i in range(4):
            for name in (f"iChannel{i}", f"iCh{i}.sampler"):
                if name in prog:
                    prog[name].value = i
            if f"iCh{i}.size" in prog:
                prog[f"iCh{i}.size"].value = res[i]
            if f"iCh{i}.loaded" in prog:
                prog[f"iCh{i}.loaded"].value = 1 if any(j == i for j, _ in pg.bindings) else 0
        return PassContext(self.width, self.height, tuple(res))

    def _set_uniforms(self, prog: Any, kind: PassKind, inputs: FrameInputs,
                      pctx: PassContext) -> None:
        for name, value in values_for(kind, inputs, pctx).items():
            if name not in prog:
                continue
            _write_uniform(prog[name], name, value)

    def draw(self, inputs: FrameInputs) -> None:
        """Draw one frame: every pass in the site's order (no readback), each finished before
        the next: a GL call that waits on an earlier pass (llvmpipe's draws that sample its
        target do) would wait holding the GIL; :meth:`finish` waits without it."""
        gl = self._gl
        if inputs.frame == 0:
            self._clear_buffers()
        for pg in self.passes:
            kind = pg.pass_.kind
            pctx = self._bind_channels(pg, inputs)
            if kind is PassKind.CUBEMAP:
                self._draw_cube(pg, inputs, pctx)
                continue
            pctx = PassContext(self.width, self.height, pctx.channel_resolutions)
            self._set_uniforms(pg.program, kind, inputs, pctx)
            if kind is PassKind.BUFFER:
                target = self.targets[pg.pass_.name]
                back = 1 - target.front
                target.fbos[back].use()
                self.ctx.viewport = (0, 0, self.width, self.height)
                pg.vao.render(gl.TRIANGLE_STRIP)
                detach(self._unbound)
                self.finish()
                target.front = back
                if target.mipmaps:
                    target.texture.build_mipmaps()
            else:
                self.fbo.use()
                self.ctx.viewport = (0, 0) + self.out_size
                if self.region is not None and FRAG_OFFSET_UNIFORM in pg.program:
                    x, y, w, h = self.region  # the tile's corner, in GL's rows-up coordinates
                    pg.program[FRAG_OFFSET_UNIFORM].value = (float(x), float(self.height - y - h))
                pg.vao.render(gl.TRIANGLE_STRIP)
                detach(self._unbound)
                self.finish()

    def _draw_cube(self, pg: _PassGL, inputs: FrameInputs, pctx: PassContext) -> None:
        n = self.cube_size
        target = self.targets[pg.pass_.name]
        back = 1 - target.front
        prog = pg.program
        self._set_uniforms(prog, PassKind.CUBEMAP, inputs, PassContext(n, n,
                                                                          pctx.channel_resolutions))
        if "unViewport" in prog:
            prog["unViewport"].value = (0.0, 0.0, float(n), float(n))
        for face, (major, s_ax, t_ax) in enumerate(_FACES):
            m, s, t = (np.array(v, np.float32) for v in (major, s_ax, t_ax))
            corners = [m - s - t, m + s - t, m + s + t, m - s + t, np.zeros(3, np.float32)]
            if "unCorners" in prog:
                prog["unCorners"].write(np.array(corners, np.float32).tobytes())
            self._face_fbo.use()
            self.ctx.viewport = (0, 0, n, n)
            pg.vao.render(self._gl.TRIANGLE_STRIP)
            self.finish()
            self._face_fbo.read_into(self._face_buf, components=4, dtype="f2")
            target.textures[back].write(face, self._face_buf)
        detach(self._unbound)
        target.front = back
        if target.mipmaps:
            target.texture.build_mipmaps()

    def _clear_buffers(self) -> None:
        for t in self.targets.values():
            for fbo in t.fbos:
                fbo.clear(0.0, 0.0, 0.0, 0.0)

    def read(self) -> np.ndarray:
        """The Image target as an (h, w, 4) array, row 0 = top of the image."""
        dtype = "f4" if self.float_output else "f1"
        data = self.fbo.read(components=4, dtype=dtype)
        arr = np.frombuffer(data, dtype=np.float32 if self.float_output else np.uint8)
        w, h = self.out_size
        return arr.reshape(h, w, 4)[::-1].copy()

    def read_buffer(self, name: str) -> np.ndarray:
        """A buffer's latest completed render as float32 (h, w, 4), row 0 = top."""
        t = self.targets[name]
        data = t.fbos[t.front].read(components=4, dtype="f4")
        return np.frombuffer(data, np.float32).reshape(self.height, self.width, 4)[::-1].copy()

    def buffer_state(self) -> dict[str, np.ndarray]:
        """Every buffer's and Cube A's front texture, exactly as GL stores it: the state the next
        frame reads (see :mod:`shadertoy_cli.render.state`). Buffers float32 (h, w, 4) with row
        0 at the bottom; Cube A float16 (6, n, n, 4) in GL's face order."""
        out: dict[str, np.ndarray] = {}
        for name, t in self.targets.items():
            if name == CUBE_A:
                n = self.cube_size
                faces = [np.frombuffer(t.texture.read(face, alignment=1), np.float16)
                         for face in range(6)]
                out[name] = np.stack(faces).reshape(6, n, n, 4)
            else:
                data = t.fbos[t.front].read(components=4, dtype="f4")
                out[name] = np.frombuffer(data, np.float32).reshape(self.height, self.width, 4)
        return out

    def load_buffer_state(self, buffers: dict[str, np.ndarray]) -> None:
        """Put ``buffers`` (as :meth:`buffer_state` gives them) in the front textures, so the next
        frame drawn reads them as it would have read the frame before."""
        if set(buffers) != set(self.targets):
            raise InputError(f"the state holds {sorted(buffers)}; the shader has "
                             f"{sorted(self.targets)}", path=self.shader.path)
        for name, t in self.targets.items():
            a = np.ascontiguousarray(buffers[name])
            if name == CUBE_A:
                for face in range(6):
                    t.texture.write(face, a[face].astype(np.float16, copy=False).tobytes())
            else:
                t.texture.write(a.astype(np.float32, copy=False).tobytes())
            if t.mipmaps:
                t.texture.build_mipmaps()


class SoundRenderer(GLOwner):
    """The Sound pass: ``mainSound`` drawn into 512x512 RGBA8 blocks exactly as the site does,
    each texel one stereo sample packed as 16 bits per channel (low byte, high byte)."""

    def __init__(self, shader: Shader, *, ctx: Any = None, media: dict[str, Any] | None = None):
        super().__init__(ctx)
        media = media or {}
        try:
            sound = shader.passes.get("Sound")
            if sound is None:
                raise InputError("shader has no Sound pass (sound.glsl)", path=shader.path)
            problem = check_entry_point(sound)
            if problem is not None:
                raise CompileError([problem])
            for i, ch in enumerate(sound.channels):
                refused = sound_input_problem(ch) if ch is not None else None
                if refused is not None:
                    raise InputError(f"iChannel{i}: {refused}", path=sound.path)
            self.assembled = assemble(sound, shader.common, driver=True)
            self.program = self._keep(compile_program(
                self.ctx, self.assembled, [c for c in (shader.common, sound) if c]))
            quad = np.array([-1, -1, 1, -1, -1, 1, 1, 1], dtype="f4")
            self.vbo = self._keep(self.ctx.buffer(quad.tobytes()))
            self.vao = self._keep(self.ctx.vertex_array(self.program, [(self.vbo, "2f", "pos")]))
            self.tex = self._keep(self.ctx.texture((SOUND_BLOCK, SOUND_BLOCK), 4, dtype="f1"))
            self.fbo = self._keep(self.ctx.framebuffer(color_attachments=[self.tex]))
            # its textures, bound like any pass's, with iChannelResolution (iRenderSound)
            self.bindings = []
            res = [(0.0, 0.0, 0.0)] * 4
            for i, ch in enumerate(sound.channels):
                if ch is None:
                    continue
                tex, res[i] = load_texture(self.ctx, ch, media.get(read_key(ch)))
                smp = make_sampler(self.ctx, ch.sampler, False)
                self.bindings.append((i, self._keep(tex), self._keep(smp)))
            self.resolutions = tuple(res)
            self._unbound = unbound_texture(self.ctx)
            # the machine code made now, not in block 0 (as Renderer._prime)
            nothing = self._keep(self.ctx.buffer(np.zeros(6, "f4").tobytes()))
            self.fbo.use()
            self._keep(self.ctx.vertex_array(self.program, [(nothing, "2f", "pos")])).render(
                self._gl.TRIANGLES)
            self.finish()
        except BaseException:
            self.close()
            raise

    def block(self, index: int, inputs: FrameInputs) -> np.ndarray:
        """Block ``index`` as (512*512, 4) bytes: sample k of the block is texel (k % 512, k // 512)."""
        offset = index * SOUND_BLOCK * SOUND_BLOCK
        pctx = PassContext(SOUND_BLOCK, SOUND_BLOCK, self.resolutions, sample_offset=offset)
        values = values_for(PassKind.SOUND, inputs, pctx)
        date = cast("tuple[float, float, float, float]", values["iDate"])
        values["iDate"] = (*date[:3], float(int(date[3])))  # iRenderSound's iDate has no ms
        for name, value in values.items():
            if name in self.program:
                _write_uniform(self.program[name], name, value)
        for i, tex, smp in self.bindings:
            tex.use(location=i)
            smp.use(location=i)
        for i in range(4):
            if f"iChannel{i}" in self.program:
                self.program[f"iChannel{i}"].value = i
        self.fbo.use()
        self.ctx.viewport = (0, 0, SOUND_BLOCK, SOUND_BLOCK)
        self.vao.render(self._gl.TRIANGLE_STRIP)
        detach(self._unbound)
        self.finish()
        data = self.fbo.read(components=4, dtype="f1")
        return np.frombuffer(data, np.uint8).reshape(SOUND_BLOCK * SOUND_BLOCK, 4)
