"""The preview server without a browser: what it serves, what it refuses, what it writes."""

from __future__ import annotations

import http.client
import json
import os
from pathlib import Path

import pytest
from websockets.sync.client import connect

from browser_fixtures import serving
from shadertoy_cli.preview import protocol

IMAGE = "void mainImage(out vec4 c, in vec2 f)\n{\n    c = vec4(1.0, 0.0, 0.0, 1.0);\n}\n"


@pytest.fixture
def folder(tmp_path: Path) -> Path:
    shader = tmp_path / "shader"
    shader.mkdir()
    (shader / "image.glsl").write_text(IMAGE, encoding="utf-8")
    (shader / "notes.txt").write_text("inside", encoding="utf-8")
    (shader / ".secret").write_text("hidden", encoding="utf-8")
    (tmp_path / "secret.txt").write_text("outside", encoding="utf-8")
    os.symlink(tmp_path / "secret.txt", shader / "link.txt")
    (shader / "sub").mkdir()
    os.symlink(tmp_path, shader / "sub" / "up")
    return shader


def get(server, path: str, host: str | None = None) -> tuple[int, bytes]:
    """A raw request: the path is sent exactly as given (no client-side normalising)."""
    conn = http.client.HTTPConnection("127.0.0.1", server.port, timeout=10)
    try:
        conn.putrequest("GET", path, skip_host=True)
        conn.putheader("Host", host or f"127.0.0.1:{server.port}")
        conn.endheaders()
        r = conn.getresponse()
        return r.status, r.read()
    finally:
        conn.close()


def test_serves_files_of_the_folder_and_nothing_else(folder):
    with serving(folder) as server:
        assert server.url.startswith("http://127.0.0.1:")
        assert get(server, "/files/notes.txt") == (200, b"inside")
        assert get(server, "/files/image.glsl") == (200, IMAGE.encode())
        for path in ["/files/../secret.txt", "/files/%2e%2e/secret.txt",
                     "/files/sub/../../secret.txt", "/files/%2E%2E%2Fsecret.txt",
                     "/files//etc/passwd", "/files/%2Fetc%2Fpasswd", "/files/link.txt",
                     "/files/sub/up/secret.txt", "/files/.secret", "/files/sub",
                     "/files/", "/files/nothere.txt", "/files/notes.txt%00.png",
                     "/../secret.txt", "/static/../../preview/server.py",
                     f"/files/{folder.parent / 'secret.txt'}"]:
            status, body = get(server, path)
            assert status == 404, path
            assert b"outside" not in body and b"root:" not in body
        # a request naming another host (DNS rebinding) is refused outright
        assert get(server, "/files/notes.txt", host="evil.example")[0] == 400


def test_shader_payload_comes_from_the_renderers_assembly(folder):
    from shadertoy_cli.shader import load_shader
    from shadertoy_cli.source import assemble

    with serving(folder) as server:
        status, body = get(server, "/api/shader")
    payload = json.loads(body)
    assert status == 200 and payload["ok"] and payload["version"] == 1
    (image,) = payload["passes"]
    expected = assemble(load_shader(str(folder)).image, None, zero_init=False).source
    assert image["source"] == expected
    assert {u["name"]: u["feed"] for u in image["uniforms"]}["iMouse"] == "mouse"
    assert image["channels"] == [None] * 4


def test_websocket_messages_are_validated_and_snapshots_stay_in_the_folder(folder):
    with serving(folder) as server:
        url = f"ws://127.0.0.1:{server.port}/ws"
        with connect(url) as ws:
            assert json.loads(ws.recv()) == {"type": "hello", "version": 1}
            bad = ["not json", "[1]", json.dumps({"type": "shell", "cmd": "rm -rf /"}),
                   json.dumps({"type": "ping", "extra": 1}),
                   json.dumps({"type": "snapshot", "inputs": {"time": 1}}),
                   json.dumps({"type": "snapshot", "inputs": {
                       "time": float("1e300"), "frame": 0, "fps": 60, "mouse": [0, 0, 0, 0],
                       "size": [64, 36], "keys": {"down": [], "pressed": [], "toggled": []}}}),
                   json.dumps({"type": "compile_log", "version": "1", "pass": "Image",
                               "log": "", "link_log": "", "link_failed": False}),
                   "x" * (protocol.MAX_MESSAGE + 1)]
            for text in bad:
                ws.send(text)
                reply = json.loads(ws.recv())
                assert reply["type"] == "error" and reply["message"].startswith("refused: ")
            ws.send(json.dumps({"type": "ping"}))
            assert json.loads(ws.recv()) == {"type": "pong"}
            inputs = {"time": 1.5, "frame": 90, "fps": 60, "mouse": [10, 20, -10, -20],
                      "size": [64, 36], "keys": {"down": [65], "pressed": [], "toggled": [65]}}
            ws.send(json.dumps({"type": "snapshot", "inputs": inputs}))
            reply = json.loads(ws.recv())
            assert reply == {"type": "snapshot_saved", "path": "snapshots/shader-f90.json"}
            ws.send(json.dumps({"type": "snapshot", "inputs": inputs}))
            assert json.loads(ws.recv())["path"] == "snapshots/shader-f90-2.json"
            # the browser's compile log comes back at the user's line (line 3 of image.glsl)
            asm_line = 3 + server.state.built.assembled["Image"].user_first_line
            ws.send(json.dumps({"type": "compile_log", "version": 1, "pass": "Image",
                                "log": f"ERROR: 0:{asm_line}: 'c' : some message\n",
                                "link_log": "", "link_failed": False}))
            reply = json.loads(ws.recv())
            assert reply["type"] == "browser_diagnostics"
            assert [d["text"] for d in reply["items"]] == [
                "image.glsl:3:5: error: 'c' : some message"]
        # a page of another origin may not connect (cross-site websocket hijacking)
        with pytest.raises(Exception):
            with connect(url, origin="http://evil.example") as ws:
                ws.recv()
    snap = json.loads((folder / "snapshots" / "shader-f90.json").read_text())
    assert snap["time"] == 1.5 and snap["mouse"] == [10, 20, -10, -20]
    assert snap["keys"] == inputs["keys"]
    assert "--time 1.5 --fps 60 --mouse 10,20,-10,-20" in snap["command"]
    assert sorted(p.name for p in folder.parent.iterdir()) == ["secret.txt", "shader"]


def test_ci_query_is_validated(folder):
    with serving(folder) as server:
        for q in ["size=64x36&frame=-1", "size=0x36", "size=64x36&time=nan",
                  "size=64x36&mouse=1,2", "size=64x36&down=300", "size=64x36&evil=1",
                  "size=99999x36"]:
            assert get(server, f"/api/ci.png?{q}")[0] == 400, q


def test_binding_another_host_warns_that_the_folder_is_exposed(folder, monkeypatch):
    from click.testing import CliRunner

    from shadertoy_cli.cli import cli
    from shadertoy_cli.preview import server as server_mod

    served = []
    monkeypatch.setattr(server_mod.PreviewServer, "serve", lambda self: served.append(self))
    # (a loopback address that is not 127.0.0.1: tests never listen beyond this machine)
    r = CliRunner().invoke(cli, ["preview", str(folder), "--port", "0", "--host", "127.0.0.2"])
    assert r.exit_code == 0, r.output
    assert "warning: listening on 127.0.0.2: anyone who can reach this machine" in r.stderr
    assert str(folder) in r.stderr
    r = CliRunner().invoke(cli, ["preview", str(folder), "--port", "0"])
    assert "warning" not in r.stderr and "at http://127.0.0.1:" in r.stderr
    for s in served:
        s.sock.close()
    assert served[1].host == "127.0.0.1"


def test_the_command_serves_until_ctrl_c_and_stops_cleanly(folder):
    import signal
    import subprocess
    import sys
    import urllib.request

    exe = Path(sys.executable).with_name("shadertoy")
    proc = subprocess.Popen([str(exe), "preview", str(folder), "--port", "0"],
                            stderr=subprocess.PIPE, text=True)
    try:
        assert proc.stderr.readline() == "v1: ok\n"  # loaded and linted
        line = proc.stderr.readline()
        assert line.startswith(f"previewing {folder} at http://127.0.0.1:")
        url = line.split(" at ")[1].split()[0]
        with urllib.request.urlopen(url + "api/shader", timeout=10) as r:
            assert json.loads(r.read())["passes"][0]["name"] == "Image"
    finally:
        proc.send_signal(signal.SIGINT)
        try:
            _, rest = proc.communicate(timeout=20)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.communicate()
            raise
    assert proc.returncode == 0 and rest == "stopped\n"
