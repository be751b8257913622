"""Headless Chromium's WebGL2 (ANGLE on SwiftShader) driven from Python with the stdlib only.

The browser is started with ``--remote-debugging-pipe``: DevTools protocol messages are JSON,
NUL-terminated, written to the browser's fd 3 and read from its fd 4, so no websocket library
is needed. It opens ``page.html`` and each job is one ``Runtime.evaluate`` of ``stRun(job)``.

    with WebGL() as wg:
        print(wg.info())
        res = wg.run(fragment_source, 320, 180, uniforms)
"""

from __future__ import annotations

import base64
import json
import os
import shutil
import subprocess
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from shadertoy_cli.frame import FrameInputs
from shadertoy_cli.passes import PassKind
from shadertoy_cli.source import VERTEX_SHADER
from shadertoy_cli.uniforms import BY_NAME, PassContext, values_for

PAGE = Path(__file__).resolve().parent / "page.html"

#: Chromium flags: headless as root, nothing that talks to the network, WebGL2 on ANGLE's
#: SwiftShader (Vulkan) backend, which is what Chrome itself falls back to without a GPU.
FLAGS = [
    "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
    "--disable-background-networking", "--disable-component-update", "--disable-sync",
    "--disable-default-apps", "--disable-extensions", "--mute-audio",
    "--use-gl=angle", "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
    # keep the GPU process from being killed on a slow software draw
    "--disable-gpu-watchdog", "--disable-hang-monitor",
    "--remote-debugging-pipe",
]


def find_chromium() -> str | None:
    for name in ("chromium", "chromium-browser", "google-chrome", "chrome"):
        p = shutil.which(name)
        if p:
            return p
    return None


class BrowserError(RuntimeError):
    pass


@dataclass
class Result:
    compile_ok: bool
    compile_log: str
    link_ok: bool
    link_log: str
    vs_log: str
    #: (h, w, 4) uint8, row 0 at the top (flipped from readPixels' bottom-first rows)
    pixels: np.ndarray | None
    gl_error: int
    draw_ms: float | None
    context_lost: bool


def uniforms_js(inputs: FrameInputs, width: int, height: int,
                kind: PassKind = PassKind.IMAGE) -> list[list[Any]]:
    """The uniforms our renderer sets for ``kind`` (from the same table, ``values_for``), as
    ``[name, type, value]`` for page.html; plus the channel samplers/structs the renderer sets
    (units 0..3, size 0, loaded 0 when nothing is bound)."""
    out: list[list[Any]] = []
    for name, value in values_for(kind, inputs, PassContext(width, height)).items():
        u = BY_NAME[name]
        t = u.glsl_type + ("[]" if u.array else "")
        if isinstance(value, tuple):
            value = [list(v) if isinstance(v, tuple) else v for v in value]
        out.append([name, t, value])
    for i in range(4):
        out.append([f"iChannel{i}", "int", i])
        if kind is PassKind.IMAGE:
            out.append([f"iCh{i}.sampler", "int", i])
            out.append([f"iCh{i}.size", "vec3", [0.0, 0.0, 0.0]])
            out.append([f"iCh{i}.loaded", "int", 0])
    return out


class WebGL:
    """One headless Chromium with page.html open."""

    def __init__(self, chromium: str | None = None, extra_flags: list[str] | None = None,
                 timeout: float = 60.0):
        exe = chromium or os.environ.get("CHROMIUM") or find_chromium()
        if exe is None:
            raise BrowserError("chromium not found (apt-get install chromium)")
        self.exe = exe
        self.timeout = timeout
        self._profile = tempfile.mkdtemp(prefix="st-webgl-")
        # our ends: we write commands to cmd_w (browser's fd 3), read replies from res_r (fd 4)
        cmd_r, cmd_w = os.pipe()
        res_r, res_w = os.pipe()
        # move the browser's ends out of the way of 3/4 before dup2 in the child; every fd
        # here is close-on-exec, the dup2'd 3 and 4 are not (so close_fds=False is safe)
        cmd_r2 = os.dup(cmd_r) if cmd_r < 10 else cmd_r
        res_w2 = os.dup(res_w) if res_w < 10 else res_w

        def child() -> None:
            os.dup2(cmd_r2, 3)
            os.dup2(res_w2, 4)

        args = [exe, *FLAGS, *(extra_flags or []), f"--user-data-dir={self._profile}",
                PAGE.as_uri()]
        self._log = open(os.path.join(self._profile, "chromium.log"), "wb")
        self.proc = subprocess.Popen(args, stdin=subprocess.DEVNULL, stdout=self._log,
                                     stderr=self._log, preexec_fn=child, close_fds=False)
        for fd in {cmd_r, res_w, cmd_r2, res_w2}:
            os.close(fd)
        self._w = os.fdopen(cmd_w, "wb", buffering=0)
        self._r = os.fdopen(res_r, "rb", buffering=0)
        self._buf = b""
        self._id = 0
        self.session: str | None = None
        try:
            self._attach()
        except BaseException:
            self.close()
            raise

    # -- protocol --------------------------------------------------------------------------
    def _send(self, method: str, params: dict | None = None, session: str | None = None) -> int:
        self._id += 1
        msg: dict[str, Any] = {"id": self._id, "method": method, "params": params or {}}
        if session:
            msg["sessionId"] = session
        self._w.write(json.dumps(msg).encode() + b"\0")
        return self._id

    def _recv(self, deadline: float) -> dict:
        import select

        while b"\0" not in self._buf:
            left = deadline - time.monotonic()
            if left <= 0:
                raise BrowserError("timed out waiting for the browser")
            ready, _, _ = select.select([self._r], [], [], left)
            if not ready:
                continue
            chunk = self._r.read(1 << 20)
            if not chunk:
                raise BrowserError(f"the browser closed the pipe (see {self._log.name})")
            self._buf += chunk
        msg, self._buf = self._buf.split(b"\0", 1)
        return json.loads(msg)

    def call(self, method: str, params: dict | None = None, session: str | None = None,
             timeout: float | None = None) -> dict:
        mid = self._send(method, params, session)
        deadline = time.monotonic() + (timeout or self.timeout)
        while True:
            msg = self._recv(deadline)
            if msg.get("id") == mid:
                if "error" in msg:
                    raise BrowserError(f"{method}: {msg['error']}")
                return msg.get("result", {})

    def _attach(self) -> None:
        deadline = time.monotonic() + self.timeout
        target = None
        while target is None:
            if time.monotonic() > deadline:
                raise BrowserError("no page target appeared")
            for t in self.call("Target.getTargets").get("targetInfos", []):
                if t.get("type") == "page" and t.get("url", "").startswith("file:"):
                    target = t["targetId"]
            if target is None:
                time.sleep(0.1)
        self.session = self.call("Target.attachToTarget",
                                 {"targetId": target, "flatten": True})["sessionId"]
        while not self.evaluate("window.stReady === true"):
            if time.monotonic() > deadline:
                raise BrowserError("page.html did not load")
            time.sleep(0.1)

    def evaluate(self, expression: str, timeout: float | None = None) -> Any:
        res = self.call("Runtime.evaluate", {"expression": expression, "returnByValue": True,
                                             "awaitPromise": True}, self.session, timeout)
        if "exceptionDetails" in res:
            d = res["exceptionDetails"]
            raise BrowserError(f"page exception: {d.get('exception', {}).get('description') or d}")
        return res.get("result", {}).get("value")

    # -- jobs ------------------------------------------------------------------------------
    def info(self) -> dict:
        info = self.evaluate("stInfo()")
        info["browser"] = self.call("Browser.getVersion")
        return info

    def run(self, fragment: str, width: int = 1, height: int = 1,
            uniforms: list | None = None, draw: bool = True, vertex: str = VERTEX_SHADER,
            timeout: float | None = None) -> Result:
        job = {"vs": vertex, "fs": fragment, "width": width, "height": height,
               "uniforms": uniforms or [], "draw": draw}
        r = self.evaluate(f"stRun({json.dumps(job)})", timeout)
        px = None
        if r.get("pixels"):
            a = np.frombuffer(base64.b64decode(r["pixels"]), np.uint8).reshape(height, width, 4)
            px = a[::-1].copy()  # readPixels gives the bottom row first
        return Result(r["compile_ok"], r["compile_log"], r["link_ok"], r["link_log"],
                      r["vs_log"], px, r["gl_error"], r["draw_ms"], r["context_lost"])

    def compile_only(self, fragment: str) -> Result:
        return self.run(fragment, draw=False)

    def close(self) -> None:
        try:
            if self.proc.poll() is None:
                try:
                    self._send("Browser.close")
                    self.proc.wait(5)
                except Exception:
                    pass
            if self.proc.poll() is None:
                self.proc.kill()
                self.proc.wait(5)
        finally:
            for f in (getattr(self, "_w", None), getattr(self, "_r", None), self._log):
                try:
                    f and f.close()
                except Exception:
                    pass
            shutil.rmtree(self._profile, ignore_errors=True)

    def __enter__(self) -> "WebGL":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


if __name__ == "__main__":
    with WebGL() as wg:
        print(json.dumps(wg.info(), indent=2))
