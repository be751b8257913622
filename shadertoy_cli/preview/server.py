"""``shadertoy preview``'s server: Starlette on Uvicorn, on 127.0.0.1 unless told otherwise.

    GET  /                  the page (static/index.html, player.js, preview.css)
    GET  /api/shader        the payload (payload.build) of the shader as it is on disk now,
                            with lint's diagnostics
    GET  /api/asset/ID      texel data a payload names
    GET  /api/ci.png?...    "what CI sees": render_frame of the page's current inputs
    GET  /api/golden/N.png  the stored reference of golden frame N (with --golden)
    GET  /api/script?...    the inputs of frames 0..N with the folder's [script] applied
    GET  /files/PATH        a file inside the shader's folder, nothing else (404)
    WS   /ws                pushes {"type": "reload"} on every save; takes the page's compile
                            logs (answered with them mapped to the user's lines) and snapshots

The only write is a snapshot: a JSON file of the frame's inputs, named by the server, in the
folder's ``snapshots/``. Requests must name this host (no DNS rebinding) and websocket
connections come from this origin only.
"""

from __future__ import annotations

import asyncio
import contextlib
import json
import socket
import threading
import time
from collections.abc import AsyncIterator, Callable
from pathlib import Path
from typing import Any

from starlette.applications import Starlette
from starlette.middleware import Middleware
from starlette.middleware.trustedhost import TrustedHostMiddleware
from starlette.requests import Request
from starlette.responses import FileResponse, JSONResponse, PlainTextResponse, Response
from starlette.routing import Mount, Route, WebSocketRoute
from starlette.staticfiles import StaticFiles
from starlette.websockets import WebSocket, WebSocketDisconnect

from shadertoy_cli.errors import Diagnostic, ShadertoyError, UsageError
from shadertoy_cli.preview import payload as payloads
from shadertoy_cli.preview import protocol
from shadertoy_cli.preview.files import Target, safe_file
from shadertoy_cli.shader import Shader

STATIC = Path(__file__).resolve().parent / "static"
#: Milliseconds of quiet after a change before the shader is reloaded (editors save in bursts).
DEBOUNCE_MS = 60
#: Seconds one frame of the "what CI sees" render may take.
CI_TIMEOUT = 30.0
SNAPSHOT_DIR = "snapshots"
LOCAL_HOSTS = ("127.0.0.1", "localhost")

_HEADERS = {"Cache-Control": "no-store", "X-Content-Type-Options": "nosniff"}
_CSP = ("default-src 'self'; img-src 'self' data: blob:; connect-src 'self'; "
        "style-src 'self'; script-src 'self'; frame-ancestors 'none'")


class PreviewState:
    """The shader as last loaded, the pages connected, and the version the pages follow."""

    def __init__(self, target: Target, *, golden: bool = False, lint: bool = True,
                 log: Callable[[str], None] | None = None) -> None:
        self.target = target
        self.log = log
        self.lint = lint
        self.version = 0
        self.shader: Shader | None = None
        self.built = payloads.Built({})
        self.clients: set[WebSocket] = set()
        self.render_lock = threading.Lock()
        self.golden = payloads.golden_cases(target) if golden else []
        self.reloads: list[float] = []  # monotonic time of each reload (for the tests' record)

    def reload(self) -> None:
        """Load the shader from disk, build its payload and lint it (blocking)."""
        from shadertoy_cli.shader import load_shader

        try:
            shader = load_shader(self.target.spec)
            built = payloads.build(shader, self.target)
        except ShadertoyError as e:
            self.shader, self.built = None, payloads.failed(e, self.target)
        else:
            built.payload["diagnostics"] = self._lint(shader, built.payload["notes"])
            self.shader, self.built = shader, built
        self.version += 1
        self.built.payload["version"] = self.version
        self.built.payload["golden"] = [
            {k: v for k, v in g.items() if k != "reference"} for g in self.golden]
        self.reloads.append(time.monotonic())
        if self.log is not None:
            diags = self.built.payload.get("diagnostics", [])
            errors = sum(d["severity"] == "error" for d in diags)
            state = "does not load" if not self.built.payload["ok"] else (
                f"{errors} error{'s' * (errors != 1)}" if errors else "ok")
            self.log(f"v{self.version}: {state}\n{diagnostics_text(diags)}".rstrip("\n"))

    def _lint(self, shader: Shader, notes: list[str]) -> list[dict[str, Any]]:
        if not self.lint:
            return []
        from shadertoy_cli.lint.engine import lint_shaders
        from shadertoy_cli.lint.glslang import ValidatorUnavailable

        try:
            diags = lint_shaders([shader])[0]
        except ValidatorUnavailable as e:
            notes.append(f"lint skipped: {e.message}")
            return []
        return [payloads.diagnostic_json(d, self.target) for d in diags]

    async def reload_and_push(self) -> None:
        await asyncio.to_thread(self.reload)
        await self.broadcast({"type": "reload", "version": self.version})

    async def broadcast(self, msg: dict[str, Any]) -> None:
        for ws in list(self.clients):
            try:
                await ws.send_json(msg)
            except Exception:
                self.clients.discard(ws)

    def map_compile_log(self, msg: protocol.CompileLog) -> list[dict[str, Any]] | None:
        """The page's compile log of one pass, at the user's lines (None if it is stale)."""
        from shadertoy_cli.lint.browser import angle_diagnostics

        if msg.version != self.version or self.shader is None:
            return None
        asm = self.built.assembled.get(msg.pass_name)
        if asm is None:
            return None
        path = self.shader.passes[msg.pass_name].path
        diags = angle_diagnostics(asm, path, msg.log, msg.link_log, msg.link_failed)
        return [payloads.diagnostic_json(d, self.target) for d in diags]

    def write_snapshot(self, inputs: protocol.LiveInputs) -> str:
        """The frame's inputs as ``snapshots/NAME-fFRAME[-N].json`` in the folder (atomically;
        never overwriting). Returns its path relative to the folder."""
        from shadertoy_cli.media.output import atomic_path

        folder = self.target.folder / SNAPSHOT_DIR
        if folder.is_symlink() or (folder.exists() and not folder.is_dir()):
            raise UsageError(f"{folder} is not a plain folder: no snapshot written")
        folder.mkdir(exist_ok=True)
        stem = f"{self.target.name}-f{inputs.frame}"
        n, name = 1, f"{stem}.json"
        while (folder / name).exists() or (folder / name).is_symlink():
            n += 1
            name = f"{stem}-{n}.json"
        w, h = inputs.size
        m = ",".join(f"{v:g}" for v in inputs.mouse)
        doc = {"shader": self.target.spec, **inputs.to_json(),
               "date": payloads.DEFAULT_DATE.isoformat(),
               "command": f"shadertoy render {self.target.spec} --size {w}x{h} "
                          f"--time {inputs.time:g} --fps {inputs.fps:g} --mouse {m} "
                          f"-o {stem}.png"}
        with atomic_path(folder / name) as tmp:
            Path(tmp).write_text(json.dumps(doc, indent=2) + "\n", encoding="utf-8")
        return f"{SNAPSHOT_DIR}/{name}"

    def scripted(self, frames: int, fps: float,
                 mouse: tuple[float, float, float, float]) -> list[dict[str, Any]]:
        """The inputs of frames 0..``frames`` with the folder's ``[script]`` applied, as
        ``render`` applies it (``textures.apply_script``): for the page to replay a frame as CI
        draws it."""
        from shadertoy_cli.frame import timeline
        from shadertoy_cli.render.plan import apply_script

        manifest = self.shader.manifest if self.shader is not None else None
        out = []
        for f in apply_script(manifest, timeline(count=frames + 1, fps=fps, mouse=mouse)):
            kb = f.keyboard
            rows = [[k for k in range(256) if kb[r * 256 + k]] for r in range(3)]
            out.append({"mouse": list(f.mouse), "keys": dict(zip(("down", "pressed", "toggled"),
                                                                  rows))})
        return out

    def render_ci(self, inputs: protocol.LiveInputs) -> bytes:
        """PNG bytes of ``render_frame`` of the current shader with the page's inputs."""
        from shadertoy_cli.media.output import png_bytes
        from shadertoy_cli.render.api import render_frame

        shader = self.shader
        if shader is None:
            raise ShadertoyError("the shader does not load: nothing to render")
        with self.render_lock:
            arr = render_frame(shader, inputs.size, inputs.frame_inputs(), timeout=CI_TIMEOUT,
                               compile_timeout=CI_TIMEOUT)
        return png_bytes(arr)


# --- the app --------------------------------------------------------------------------------

def _json(obj: Any, status: int = 200) -> JSONResponse:
    return JSONResponse(obj, status_code=status, headers=_HEADERS)


def _not_found() -> Response:
    return PlainTextResponse("not found", status_code=404, headers=_HEADERS)


def create_app(state: PreviewState, *, hosts: tuple[str, ...] = LOCAL_HOSTS,
               watch: bool = True) -> Starlette:
    """The Starlette app of one preview. ``hosts``: the Host names requests may carry."""

    async def index(request: Request) -> Response:
        return FileResponse(STATIC / "index.html",
                            headers={**_HEADERS, "Content-Security-Policy": _CSP})

    async def shader(request: Request) -> Response:
        return _json(state.built.payload)

    async def asset(request: Request) -> Response:
        a = state.built.assets.get(request.path_params["aid"])
        if a is None:
            return _not_found()
        return Response(a.data, media_type="application/octet-stream", headers=_HEADERS)

    async def ci(request: Request) -> Response:
        try:
            inputs = protocol.query_inputs(dict(request.query_params))
        except protocol.BadMessage as e:
            return _json({"error": str(e)}, 400)
        try:
            png = await asyncio.to_thread(state.render_ci, inputs)
        except ShadertoyError as e:
            return _json({"error": str(e)}, 422)
        return Response(png, media_type="image/png", headers=_HEADERS)

    async def script(request: Request) -> Response:
        q = dict(request.query_params)
        try:
            inputs = protocol.query_inputs({**q, "size": "1x1"})
        except protocol.BadMessage as e:
            return _json({"error": str(e)}, 400)
        return _json(state.scripted(inputs.frame, inputs.fps, inputs.mouse))

    async def golden(request: Request) -> Response:
        i = request.path_params["index"]
        if not 0 <= i < len(state.golden) or not state.golden[i]["exists"]:
            return _not_found()
        return FileResponse(state.golden[i]["reference"], media_type="image/png",
                            headers=_HEADERS)

    async def files(request: Request) -> Response:
        f = safe_file(state.target.folder, request.path_params["path"])
        if f is None:
            return _not_found()
        return FileResponse(f, headers=_HEADERS)

    async def ws_endpoint(ws: WebSocket) -> None:
        origin = ws.headers.get("origin")
        host = ws.headers.get("host", "")
        if origin is not None and origin not in (f"http://{host}", f"https://{host}"):
            await ws.close(code=1008)
            return
        await ws.accept()
        state.clients.add(ws)
        try:
            await ws.send_json({"type": "hello", "version": state.version})
            while True:
                raw = await ws.receive()
                if raw["type"] == "websocket.disconnect":
                    break
                try:
                    text = raw.get("text")
                    msg = protocol.parse_message(text if isinstance(text, str)
                                                 else bytes(raw.get("bytes") or b""))
                except protocol.BadMessage as e:
                    await ws.send_json({"type": "error", "message": f"refused: {e}"})
                    continue
                await _handle(ws, msg)
        except WebSocketDisconnect:
            pass
        finally:
            state.clients.discard(ws)

    async def _handle(ws: WebSocket, msg: protocol.Message) -> None:
        if isinstance(msg, protocol.CompileLog):
            items = state.map_compile_log(msg)
            if items is not None:
                await ws.send_json({"type": "browser_diagnostics", "version": msg.version,
                                    "pass": msg.pass_name, "items": items})
        elif isinstance(msg, protocol.Snapshot):
            try:
                path = await asyncio.to_thread(state.write_snapshot, msg.inputs)
            except ShadertoyError as e:
                await ws.send_json({"type": "error", "message": str(e)})
                return
            await ws.send_json({"type": "snapshot_saved", "path": path})
        else:
            await ws.send_json({"type": "pong"})

    @contextlib.asynccontextmanager
    async def lifespan(app: Starlette) -> AsyncIterator[None]:
        stop = asyncio.Event()
        task = asyncio.create_task(_watch(state, stop)) if watch else None
        try:
            yield
        finally:
            stop.set()
            if task is not None:
                with contextlib.suppress(asyncio.CancelledError, Exception):
                    await asyncio.wait_for(task, 5)

    routes = [
        Route("/", index),
        Route("/api/shader", shader),
        Route("/api/asset/{aid}", asset),
        Route("/api/ci.png", ci),
        Route("/api/golden/{index:int}.png", golden),
        Route("/api/script", script),
        Route("/files/{path:path}", files),
        WebSocketRoute("/ws", ws_endpoint),
        Mount("/static", StaticFiles(directory=STATIC)),
    ]
    # (TrustedHostMiddleware compares the Host header without its port)
    return Starlette(routes=routes, lifespan=lifespan,
                     middleware=[Middleware(TrustedHostMiddleware, allowed_hosts=list(hosts))])


async def _watch(state: PreviewState, stop: asyncio.Event) -> None:
    from watchfiles import awatch

    target = state.target
    async for _changes in awatch(target.folder, watch_filter=lambda _c, p: target.is_shader_file(p),
                                 debounce=DEBOUNCE_MS, step=20, stop_event=stop,
                                 recursive=False):
        await state.reload_and_push()


# --- running it -----------------------------------------------------------------------------

class PreviewServer:
    """A preview served on ``host:port`` (port 0: any free one). ``serve()`` runs it in this
    thread until Ctrl-C; ``start()``/``stop()`` run it in a background thread (tests)."""

    def __init__(self, target: Target, *, host: str = "127.0.0.1", port: int = 8000,
                 golden: bool = False, lint: bool = True,
                 log: Callable[[str], None] | None = None) -> None:
        import uvicorn

        self.state = PreviewState(target, golden=golden, lint=lint, log=log)
        self.state.reload()
        hosts: tuple[str, ...] = LOCAL_HOSTS if host in LOCAL_HOSTS else (*LOCAL_HOSTS, host)
        if host in ("0.0.0.0", "::"):
            hosts = ("*",)  # exposed on every interface: any name reaches it (the CLI warns)
        self.app = create_app(self.state, hosts=hosts)
        family = socket.AF_INET6 if ":" in host else socket.AF_INET
        self.sock = socket.socket(family, socket.SOCK_STREAM)
        self.sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        try:
            self.sock.bind((host.strip("[]"), port))
        except OSError as e:
            self.sock.close()
            raise UsageError(f"cannot listen on {host}:{port}: {e.strerror or e} (choose "
                             "another with --port)") from None
        self.sock.listen(64)
        self.host = host
        self.port = self.sock.getsockname()[1]
        config = uvicorn.Config(self.app, log_level="warning", ws="websockets-sansio",
                                lifespan="on", timeout_graceful_shutdown=2,
                                ws_max_size=protocol.MAX_MESSAGE + 1024)
        self.server = uvicorn.Server(config)
        self._thread: threading.Thread | None = None

    @property
    def url(self) -> str:
        host = f"[{self.host}]" if ":" in self.host and not self.host.startswith("[") else self.host
        if host in ("0.0.0.0", "[::]"):
            host = "127.0.0.1"
        return f"http://{host}:{self.port}/"

    def serve(self) -> None:
        try:
            self.server.run(sockets=[self.sock])
        finally:
            self.sock.close()

    def start(self, timeout: float = 30.0) -> "PreviewServer":
        self._thread = threading.Thread(target=self.serve, name="shadertoy-preview",
                                        daemon=True)
        self._thread.start()
        deadline = time.monotonic() + timeout
        while not self.server.started:
            if not self._thread.is_alive() or time.monotonic() > deadline:
                raise ShadertoyError("the preview server did not start")
            time.sleep(0.02)
        return self

    def stop(self) -> None:
        self.server.should_exit = True
        if self._thread is not None:
            self._thread.join(10)
            self._thread = None

    def __enter__(self) -> "PreviewServer":
        return self.start()

    def __exit__(self, *exc: object) -> None:
        self.stop()


def diagnostics_text(items: list[dict[str, Any]]) -> str:
    """Diagnostics of a payload as gcc-form lines (for the terminal)."""
    return "".join(Diagnostic(d["path"], d["line"], d["column"], d["severity"], d["message"],
                              d["code"]).format(with_source=False) + "\n" for d in items)
