"""``shadertoy lint --engine browser``: the verdict of a real browser's WebGL2 compiler.

A headless Chromium (or Chrome) already on the machine is driven through Playwright: never a
browser Playwright downloads itself. Its WebGL2 compiles with ANGLE, the compiler shadertoy.com
runs on, here on ANGLE's SwiftShader backend (what Chrome falls back to without a GPU). Each
pass is assembled exactly as the glslang engine assembles it (:func:`lint.engine._units`: the
site's prefix and header, Common pasted in, Common also on its own), compiled and linked with the
site's vertex shader, and ANGLE's log is mapped to the user's files and lines through the
assembled source's line map. The verdicts and the words are the browser's.

The same ANGLE-log mapping (:func:`angle_diagnostics`) turns the preview page's compile log into
diagnostics at the user's lines.
"""

from __future__ import annotations

import contextlib
import os
import re
import shutil
from dataclasses import dataclass
from typing import Any, Sequence

from shadertoy_cli.errors import Diagnostic, ShadertoyError
from shadertoy_cli.shader import Shader
from shadertoy_cli.source import VERTEX_SHADER, Assembled

#: Environment variable naming the browser binary (``--browser`` wins over it).
ENV_VAR = "SHADERTOY_BROWSER"
#: Names tried on PATH, in order, when neither ``--browser`` nor the variable names one.
BROWSER_NAMES = ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable", "chrome")
#: Chromium flags: WebGL2 on ANGLE's SwiftShader (Vulkan) backend, which is what Chrome itself
#: uses without a GPU; no GPU watchdog, so a slow software compile is not killed; nothing that
#: talks to the network.
FLAGS = (
    "--use-gl=angle", "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
    "--disable-gpu-watchdog", "--disable-hang-monitor", "--disable-background-networking",
    "--disable-component-update", "--disable-sync", "--disable-default-apps", "--no-first-run",
    "--disable-extensions", "--mute-audio",
)
#: Milliseconds Playwright waits for the browser to start.
LAUNCH_TIMEOUT_MS = 60_000


class BrowserUnavailable(ShadertoyError):
    """No Chromium/Chrome to run, or Playwright is not installed, or the browser failed."""


def find_browser(path: str | None = None) -> str:
    """The browser binary: ``path``, else ``$SHADERTOY_BROWSER``, else the first of
    :data:`BROWSER_NAMES` on PATH. Raises :class:`BrowserUnavailable` in one line."""
    given = path or os.environ.get(ENV_VAR)
    if given:
        exe = shutil.which(given) or (given if os.path.isfile(given) else None)
        if exe is None or not os.access(exe, os.X_OK):
            raise BrowserUnavailable(f"no such browser executable: {given}")
        return exe
    for name in BROWSER_NAMES:
        exe = shutil.which(name)
        if exe:
            return exe
    raise BrowserUnavailable("no Chromium or Chrome found for the browser engine: install one "
                             "(apt-get install chromium) or name it with --browser PATH")


class Chromium:
    """One headless Chromium driven by Playwright (the sync API). Close it, or use ``with``."""

    def __init__(self, executable: str | None = None, *, headless: bool = True,
                 extra_flags: Sequence[str] = ()) -> None:
        self.executable = find_browser(executable)
        try:
            from playwright.sync_api import Error as PlaywrightError
            from playwright.sync_api import sync_playwright
        except ImportError:
            raise BrowserUnavailable("the browser engine needs Playwright: pip install "
                                     "'shadertoy-cli[browser]' (it drives the Chromium on this "
                                     "machine; it downloads no browser)") from None
        self._manager = sync_playwright()
        self._pw = self._manager.start()
        flags = list(FLAGS) + list(extra_flags)
        if hasattr(os, "geteuid") and os.geteuid() == 0:
            flags.append("--no-sandbox")  # Chromium refuses to run as root with its sandbox
        try:
            self.browser = self._pw.chromium.launch(
                executable_path=self.executable, headless=headless, args=flags,
                timeout=LAUNCH_TIMEOUT_MS)
        except PlaywrightError as e:
            self._pw.stop()
            first = str(e).strip().splitlines()[0] if str(e).strip() else "failed to start"
            raise BrowserUnavailable(f"cannot start {self.executable}: {first}") from None

    def new_page(self, width: int = 800, height: int = 600) -> Any:
        return self.browser.new_page(viewport={"width": width, "height": height})

    @property
    def version(self) -> str:
        return str(self.browser.version)

    def close(self) -> None:
        try:
            self.browser.close()
        except Exception:
            pass
        # Playwright's driver exits when its stdin closes; a process forked from this one
        # meanwhile (the render API's GL worker) holds a copy of that pipe, so the driver would
        # wait for it forever: end it once the browser is closed.
        proc = getattr(getattr(getattr(self._manager, "_client", None), "_transport", None),
                       "_proc", None)
        if proc is not None and proc.returncode is None:
            try:
                proc.terminate()
            except ProcessLookupError:
                pass
        try:
            self._pw.stop()
        except Exception:
            pass

    def __enter__(self) -> "Chromium":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


# --- compiling in the page ------------------------------------------------------------------

#: Compile (and link, with the site's vertex shader) each fragment source in the page's WebGL2.
_COMPILE_JS = """
({vs, sources}) => {
  const gl = window.__stgl || (window.__stgl =
      document.createElement("canvas").getContext("webgl2"));
  if (!gl) throw new Error("no WebGL2 in this browser");
  const shader = (type, src) => {
    const sh = gl.createShader(type);
    gl.shaderSource(sh, src);
    gl.compileShader(sh);
    return [sh, !!gl.getShaderParameter(sh, gl.COMPILE_STATUS), gl.getShaderInfoLog(sh) || ""];
  };
  const [vsh] = shader(gl.VERTEX_SHADER, vs);
  const out = [];
  for (const src of sources) {
    const [fsh, ok, log] = shader(gl.FRAGMENT_SHADER, src);
    const r = {compile_ok: ok, compile_log: log, link_ok: false, link_log: ""};
    if (ok) {
      const prog = gl.createProgram();
      gl.attachShader(prog, vsh);
      gl.attachShader(prog, fsh);
      gl.bindAttribLocation(prog, 0, "pos");
      gl.linkProgram(prog);
      r.link_ok = !!gl.getProgramParameter(prog, gl.LINK_STATUS);
      r.link_log = gl.getProgramInfoLog(prog) || "";
      gl.deleteProgram(prog);
    }
    gl.deleteShader(fsh);
    out.push(r);
  }
  gl.deleteShader(vsh);
  return out;
}
"""


@dataclass(frozen=True)
class CompileResult:
    compile_ok: bool
    compile_log: str
    link_ok: bool
    link_log: str


class BrowserCompiler:
    """Compiles fragment sources in one page of a :class:`Chromium`."""

    def __init__(self, chromium: Chromium) -> None:
        self.page = chromium.new_page(64, 64)
        self.page.goto("about:blank")
        self.renderer = str(self.page.evaluate(
            "() => { const gl = document.createElement('canvas').getContext('webgl2');"
            " if (!gl) return ''; const d = gl.getExtension('WEBGL_debug_renderer_info');"
            " return d ? gl.getParameter(d.UNMASKED_RENDERER_WEBGL) : gl.getParameter(gl.RENDERER); }"))
        if not self.renderer:
            raise BrowserUnavailable(f"{chromium.executable} has no WebGL2 here")

    def compile(self, sources: Sequence[str]) -> list[CompileResult]:
        raw = self.page.evaluate(_COMPILE_JS, {"vs": VERTEX_SHADER, "sources": list(sources)})
        return [CompileResult(r["compile_ok"], r["compile_log"], r["link_ok"], r["link_log"])
                for r in raw]

    def close(self) -> None:
        try:
            self.page.close()
        except Exception:
            pass


# --- ANGLE's log at the user's lines --------------------------------------------------------

_ANGLE_RE = re.compile(r"^(ERROR|WARNING): (?:(\d+):(\d+): )?(.*?)(?=^(?:ERROR|WARNING): |\Z)",
                       re.S | re.M)
_TOKEN_RE = re.compile(r"^'((?:[^'\\]|\\.)*)' : ")


def parse_angle_log(log: str) -> list[tuple[str, int | None, str]]:
    """ANGLE's info log as (severity, line of the assembled source or None, message). A message
    may span lines (its token can be a newline); "ERROR: " / "WARNING: " at a line start begins
    the next one."""
    out: list[tuple[str, int | None, str]] = []
    for m in _ANGLE_RE.finditer(log):
        msg = re.sub(r"\s+", " ", m.group(4).replace("'\n'", "'\\n'")).strip()
        sev = "error" if m.group(1) == "ERROR" else "warning"
        out.append((sev, int(m.group(3)) if m.group(3) else None, msg))
    if not out and log.strip():
        out.append(("error", None, re.sub(r"\s+", " ", log).strip()))
    return out


def _column(line: str | None, token: str | None) -> int | None:
    """The 1-based column of ``token`` in ``line`` (a whole word when it is one)."""
    if not line or not token or token == "\\n":
        return None
    if re.fullmatch(r"\w+", token):
        m = re.search(rf"(?<!\w){re.escape(token)}(?!\w)", line)
        return m.start() + 1 if m else None
    i = line.find(token)
    return i + 1 if i >= 0 else None


def angle_diagnostics(assembled: Assembled, pass_path: str, compile_log: str,
                      link_log: str = "", link_failed: bool = False) -> list[Diagnostic]:
    """ANGLE's compile (and link) log of one assembled pass, at the user's files and lines.

    The column is where ANGLE's quoted token first appears in the user's line. A message about
    the site's own wrapper lines is put on the pass, with no line."""
    out: list[Diagnostic] = []
    for sev, line, msg in parse_angle_log(compile_log):
        path, uline = pass_path, None
        if line is not None:
            loc, ul, _ = assembled.locate(line)
            if ul is not None:
                path, uline = loc, ul
        src = assembled.user_source_line(path, uline) if uline is not None else None
        tok = _TOKEN_RE.match(msg)
        col = _column(src, tok.group(1)) if tok and uline is not None else None
        if line is not None and uline is None:
            msg = f"in the site's code around the {assembled.pass_name} pass: {msg}"
        out.append(Diagnostic(path, uline, col, sev, msg, None, src))
    if link_failed:
        text = re.sub(r"\s+", " ", link_log).strip() or "the pass failed to link"
        out.append(Diagnostic(pass_path, None, None, "error", f"link: {text}"))
    return out


# --- the engine -----------------------------------------------------------------------------

def _dedup(diags: list[Diagnostic]) -> list[Diagnostic]:
    seen: set[tuple] = set()
    out = []
    for d in diags:
        key = (d.path, d.line, d.column, d.severity, d.message)
        if key not in seen:
            seen.add(key)
            out.append(d)
    return out


def lint_shaders_browser(shaders: Sequence[Shader], compiler: BrowserCompiler
                         ) -> list[list[Diagnostic]]:
    """Each shader's diagnostics as the browser's WebGL2 gives them: every pass as the glslang
    engine assembles it (without the renderer's zero initialisers: ANGLE adds its own)."""
    from shadertoy_cli.lint.engine import _units

    per_shader = [_units(i, sh) for i, sh in enumerate(shaders)]
    units = [u for us in per_shader for u in us]
    results = compiler.compile([u.assembled.source for u in units])
    out: list[list[Diagnostic]] = [[] for _ in shaders]
    for u, r in zip(units, results):
        diags = angle_diagnostics(u.assembled, u.pass_.path, r.compile_log, r.link_log,
                                  r.compile_ok and not r.link_ok)
        if not r.compile_ok and not any(d.severity == "error" for d in diags):
            diags.append(Diagnostic(u.pass_.path, None, None, "error",
                                    "the browser failed to compile the pass (it gave no log)"))
        out[u.shader_index] += diags
    result = []
    for sh, diags in zip(shaders, out):
        order = {p.path: i for i, p in enumerate(sh.passes.values())}
        result.append(sorted(_dedup(diags), key=lambda d: (order.get(d.path, -1), d.line or 0)))
    return result


def lint_paths_browser(specs: Sequence[str], *, browser: str | None = None,
                       chromium: Chromium | None = None) -> Any:
    """``lint_paths`` with the browser as the compiler: a :class:`LintResult` whose messages are
    ANGLE's, in the user's files and lines. Runs ``browser`` (or the one :func:`find_browser`
    finds; checked before anything is loaded, :class:`BrowserUnavailable` when there is none),
    or compiles in ``chromium`` when given one already running."""
    from shadertoy_cli.lint.engine import LintResult, _display_path, collect

    exe = find_browser(browser) if chromium is None else chromium.executable
    targets = collect(specs)
    shaders = [t for t in targets if isinstance(t, Shader)]
    with contextlib.ExitStack() as stack:
        if chromium is None:
            chromium = stack.enter_context(Chromium(exe))
        compiler = BrowserCompiler(chromium)
        stack.callback(compiler.close)
        per_shader = iter(lint_shaders_browser(shaders, compiler) if shaders else [])
    cwd = os.getcwd()
    result = LintResult(shaders=len(shaders), engine="browser")
    for t in targets:
        diags = next(per_shader) if isinstance(t, Shader) else [t]
        for d in diags:
            p = _display_path(d.path, cwd)
            result.diagnostics.append(d if p == d.path else Diagnostic(
                p, d.line, d.column, d.severity, d.message, d.code, d.source_line))
    return result
