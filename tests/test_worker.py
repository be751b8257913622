"""The GL worker and its protocol: exceptions carried whole, frames handed back in the order
asked, the compile limit apart from the frames', and a worker that dies with its parent."""

from __future__ import annotations

import multiprocessing as mp
import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

from conftest import image
from shadertoy_cli import errors
from shadertoy_cli.errors import Diagnostic
from shadertoy_cli.frame import FrameInputs, single_frame, timeline
from shadertoy_cli.passes import Pass, PassKind
from shadertoy_cli.render import worker as workers
from shadertoy_cli.render.api import iter_frames, render_frame, warm_up
from shadertoy_cli.render.plan import FrameRun, InOrder, frames_per_reply, hand_back, plan_run
from shadertoy_cli.render.protocol import Failed, FramesRequest
from shadertoy_cli.shader import Shader, load_shader

COUNTER = {  # Buffer A adds 1 a frame to what it held: the Image shows frame + 1
    "buffer_a.glsl": "void mainImage(out vec4 c, in vec2 f) "
                     "{ c = texelFetch(iChannel0, ivec2(f), 0) + vec4(1.0); }\n",
    "image.glsl": "void mainImage(out vec4 c, in vec2 f) { c = texelFetch(iChannel0, ivec2(f), 0); }\n",
    "shadertoy.toml": '[buffer_a]\niChannel0 = { pass = "Buffer A", filter = "nearest" }\n'
                      '[image]\niChannel0 = { pass = "Buffer A", filter = "nearest" }\n',
}
#: a loop too long to finish in any test: only a timeout or a kill ends it. llvmpipe stops a
#: shader's loops after 65535 iterations in all, so each iteration does 64 steps (in macros).
ENDLESS = ("\n#define S x = fract(sin(x * 1.37) + cos(x));\n#define S8 S S S S S S S S\n"
           "for (int i = 0; i < 65535; i++) { S8 S8 S8 S8 S8 S8 S8 S8 }\n")


def folder(tmp_path: Path, files: dict[str, str]) -> Path:
    d = tmp_path / "shader"
    d.mkdir()
    for name, text in files.items():
        (d / name).write_text(text, encoding="utf-8")
    return d


# --- exceptions cross the pipe as themselves ------------------------------------------------

def test_failed_carries_the_exception_with_its_class_and_place():
    diag = Diagnostic("a.glsl", 4, 30, "error", "`x' undeclared", None, "  c = x;")
    sent = [Failed.of(errors.InputError("cannot read: no such file", path="t.png", line=3,
                                        column=5)),
            Failed.of(errors.CompileError([diag])),
            Failed.of(errors.GLUnavailable("no EGL"))]
    a, b = mp.Pipe()
    for msg in sent:
        a.send(msg)
    for before in sent:
        after = b.recv().error
        assert type(after) is type(before.error)
        assert (after.path, after.line, after.column) == (before.error.path, before.error.line,
                                                           before.error.column)
        assert str(after) == str(before.error)
    assert str(sent[0].error) == "t.png:3:5: error: cannot read: no such file"


def test_a_failure_in_the_worker_arrives_as_its_own_class_with_its_place():
    render_frame(image("c = vec4(1.0);"), (2, 2))
    pid = workers.shared().proc.pid
    code = "void mainImage(out vec4 c, in vec2 f)\n{\n    c = vec4(1.0) + nothing;\n}\n"
    with pytest.raises(errors.CompileError) as e:
        render_frame(Shader.from_code(code, "user.glsl"), (2, 2))
    assert (e.value.path, e.value.line, e.value.column) == ("user.glsl", 3, 21)
    assert e.value.diagnostics[0].source_line == "    c = vec4(1.0) + nothing;"
    # the worker said what failed and waits for the next job: it is kept, context and all
    assert workers.shared().proc.pid == pid
    assert render_frame(image("c = vec4(1.0);"), (2, 2))[0, 0, 0] == 255


def test_an_unexpected_exception_in_the_worker_is_an_internal_error_with_its_traceback():
    w = workers.shared()
    w.send(FramesRequest(None, (2, 2), FrameRun((FrameInputs(),))))  # type: ignore[arg-type]
    with pytest.raises(errors.ShadertoyError) as e:
        w.receive(time.monotonic() + 60, late="", doing="compiling")
    assert type(e.value) is errors.ShadertoyError
    assert e.value.message.startswith("internal error in the GL worker: AttributeError")
    assert "Traceback (most recent call last)" in e.value.detail
    workers.release(w)  # a worker that hit a bug is not trusted with the next job
    assert not w.proc.is_alive()
    assert render_frame(image("c = vec4(1.0);"), (2, 2))[0, 0, 0] == 255


# --- frames in the order asked ----------------------------------------------------------------

def test_hand_back_leaves_each_frame_as_soon_as_it_can_and_keeps_it_no_longer():
    code = "void mainImage(out vec4 c, in vec2 f) { c = vec4(0.0); }\n"
    with_buffer = Shader({"Image": Pass("Image", PassKind.IMAGE, code),
                          "Buffer A": Pass("Buffer A", PassKind.BUFFER, code)})
    asked = [single_frame(frame=n) for n in (5, 2, 5, 0)]
    run = plan_run(with_buffer, asked)
    assert [f.frame for f, e in run if e] == [0, 2, 5]  # each drawn once
    assert [f.frame for f in run.sent] == [0, 2, 5] and len(run) == 6
    # each frame's deadline covers the frames drawn unseen before it
    assert run.replies() == frames_per_reply([e for _, e in run]) == ([1, 2, 3], 0)
    assert frames_per_reply([True, False, False]) == ([1], 2)
    two = FrameRun.history(asked[1:2])  # frame 2: cut as a farm cuts it
    assert (two.replies(), two.part(0, 2).replies(), two.part(1, 3).replies()) == (
        ([3], 0), ([], 2), ([2], 0))
    order = hand_back(asked, run)
    assert order == [2, 1, 2, 0]
    q: InOrder[str] = InOrder(order)
    assert q.put("f0") == []  # frame 0 is asked last
    assert q.put("f2") == []  # frame 2 waits for frame 5, asked first
    assert q.put("f5") == ["f5", "f2", "f5", "f0"]
    assert q.held == {}
    # without history, the frames are drawn as asked and handed back as they come
    plain = image("c = vec4(0.0);")
    run = plan_run(plain, asked)
    assert [f.frame for f, e in run] == [5, 2, 5, 0] and hand_back(asked, run) == [0, 1, 2, 3]


def test_frames_asked_out_of_order_or_twice_come_back_in_the_order_asked(tmp_path):
    shader = load_shader(folder(tmp_path, COUNTER))
    asked = [single_frame(frame=n) for n in (5, 2, 5, 0)]
    got = [a[0, 0, 0] for a in iter_frames(shader, (4, 2), asked, float_output=True)]
    assert got == [6.0, 3.0, 6.0, 1.0]


# --- the compile limit and the frame limit ----------------------------------------------------

def big_shader(lines: int, path: str = "big.glsl") -> Shader:
    """Slow to compile (llvmpipe makes its machine code at the first draw), instant to draw:
    the long branch never runs."""
    body = "\n".join(f"    x = sin(x * {1 + i / 1000:.4f} + cos(x.yzwx * {0.5 + i / 500:.4f}));"
                     for i in range(lines))
    return Shader.from_code("void mainImage(out vec4 c, in vec2 f) {\n  vec4 x = vec4(f, f);\n"
                            "  c = vec4(0.25);\n  if (iTime < 0.0) {\n" + body +
                            "\n    c = x;\n  }\n}\n", path)


@pytest.fixture
def cold_worker(monkeypatch):
    """A fresh worker without Mesa's shader cache, so every compile is a cold one."""
    monkeypatch.setenv("MESA_SHADER_CACHE_DISABLE", "true")
    workers.drop_shared()
    yield
    workers.drop_shared()


def test_compiling_has_a_limit_of_its_own_apart_from_each_frames(cold_worker):
    stats: list = []
    # the frame limit does not apply to compiling, which here takes longer than it
    a = render_frame(big_shader(80), (4, 4), timeout=0.25, compile_timeout=600, stats=stats)
    assert a[0, 0, 0] == 64
    assert stats[0].compile_s > 0.25  # what makes this test mean something
    # the compile limit does, and says so
    with pytest.raises(errors.RenderTimeout) as e:
        render_frame(big_shader(81), (4, 4), timeout=600, compile_timeout=0.05)
    assert str(e.value) == (
        "big.glsl: error: making the GL context, compiling every pass and loading its inputs "
        "did not finish within 0.05 s (raise --compile-timeout to allow more)")


def test_a_frame_over_its_limit_names_the_frame_and_the_option():
    slow = image(f"float x = f.x; {ENDLESS} c = vec4(x);")
    with pytest.raises(errors.RenderTimeout) as e:
        render_frame(slow, (64, 64), single_frame(frame=3), timeout=0.3, compile_timeout=600)
    assert str(e.value) == (
        "test.glsl: error: frame 3 (iTime=0.05) did not finish within 0.3 s; the shader may "
        "loop forever or be too slow at this size (raise --timeout to allow more)")


def test_warm_up_makes_the_context_that_the_next_job_uses():
    workers.drop_shared()
    warm_up()
    pid = workers.shared().proc.pid
    stats: list = []
    assert render_frame(image("c = vec4(1.0);"), (2, 2), stats=stats)[0, 0, 0] == 255
    assert workers.shared().proc.pid == pid  # the same worker, its context made once
    again: list = []
    render_frame(image("c = vec4(0.5);"), (2, 2), stats=again)
    assert again[0].context_s == 0.0


# --- a worker that dies -------------------------------------------------------------------------

@pytest.mark.parametrize("sig, says", [
    (signal.SIGKILL, "was killed by SIGKILL while drawing frame 1 (iTime=0.0166667), possibly "
                     "out of memory (the kernel's OOM killer sends SIGKILL); try a smaller "
                     "--size, or free some memory"),
    (signal.SIGSEGV, "crashed (SIGSEGV) while drawing frame 1 (iTime=0.0166667): the GL driver "
                     "failed on this shader; check it with `shadertoy lint`, and report it with "
                     "the output of `shadertoy info`"),
], ids=["SIGKILL", "SIGSEGV"])
def test_a_worker_that_dies_is_reported_with_the_shader_the_signal_and_a_next_step(sig, says):
    # frame 0 is quick; frame 1 runs until the worker is killed
    shader = image(f"float x = f.x; if (iFrame > 0) {{ {ENDLESS} }} c = vec4(x);", "dies.glsl")
    frames = iter_frames(shader, (64, 64), timeline(count=2, fps=60), timeout=600)
    next(frames)
    os.kill(workers._shared.proc.pid, sig)
    with pytest.raises(errors.ShadertoyError) as e:
        next(frames)
    assert str(e.value) == f"dies.glsl: error: the GL worker process {says}"
    assert render_frame(image("c = vec4(1.0);"), (2, 2))[0, 0, 0] == 255  # a new worker


def test_ctrl_c_and_hang_up_are_left_to_the_parent():
    """A terminal sends them to the whole process group: the parent unwinds and stops the
    worker, which neither dies first (an error of its own) nor prints a traceback."""
    render_frame(image("c = vec4(1.0);"), (2, 2))
    pid = workers.shared().proc.pid
    for sig in (signal.SIGINT, signal.SIGHUP):
        os.kill(pid, sig)
    assert render_frame(image("c = vec4(0.5);"), (2, 2))[0, 0, 0] == 128
    assert workers.shared().proc.pid == pid


# --- the worker dies with its parent; signals clean up as Ctrl-C does ---------------------------

def children(pid: int) -> list[int]:
    """The processes whose parent is ``pid``."""
    out = []
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                stat = (entry / "stat").read_text()
            except OSError:
                continue
            if int(stat.rsplit(")", 1)[1].split()[1]) == pid:
                out.append(int(entry.name))
    return out


def cpu_seconds(pid: int) -> float:
    """User + system CPU time of ``pid``, all its threads together."""
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def gone(pid: int) -> bool:
    """No such process, or only a zombie waiting for its (new) parent to reap it."""
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0] == "Z"
    except OSError:
        return True


def until(condition, seconds: float = 60.0) -> bool:
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        if condition():
            return True
        time.sleep(0.02)
    return False


@pytest.fixture
def start_render(tmp_path):
    """Starts ``shadertoy render ARGS`` in a process of its own and returns it and its GL
    worker's pid once the worker is drawing; kills what is left at the end."""
    started: list[tuple[subprocess.Popen, list[int]]] = []

    def start(*args: str) -> tuple[subprocess.Popen, int]:
        proc = subprocess.Popen([sys.executable, "-m", "shadertoy_cli", "render", *args],
                                stdout=subprocess.PIPE, stderr=subprocess.PIPE, cwd=tmp_path,
                                start_new_session=True)  # a process group, as in a terminal
        started.append((proc, []))
        assert until(lambda: children(proc.pid)), "no GL worker started"
        [worker] = children(proc.pid)
        started[-1][1].append(worker)
        assert until(lambda: gone(worker) or cpu_seconds(worker) > 1.0), "no drawing"
        return proc, worker

    yield start
    for proc, workers_seen in started:
        if proc.poll() is None:
            proc.kill()
        for pid in workers_seen:  # one that outlived its parent would hold the pipes open
            if not gone(pid):
                os.kill(pid, signal.SIGKILL)
        proc.communicate()


def test_the_worker_dies_with_its_parent(tmp_path, start_render):
    shader = tmp_path / "slow.glsl"
    shader.write_text(f"void mainImage(out vec4 c, in vec2 f) {{ float x = f.x; {ENDLESS} "
                      "c = vec4(x); }\n", encoding="utf-8")
    proc, worker = start_render(str(shader), "-o", "x.png", "--size", "256x256")
    proc.kill()  # SIGKILL: no cleanup of ours runs
    proc.wait()
    assert until(lambda: gone(worker), 2.0), "the GL worker outlived its parent"


@pytest.mark.parametrize("sig, group, says", [
    (signal.SIGTERM, False, "terminated by SIGTERM"),  # `kill PID`
    (signal.SIGHUP, True, "terminated by SIGHUP"),  # the terminal closed: its whole group
    (signal.SIGINT, True, "interrupted"),  # Ctrl-C: the whole group
], ids=["SIGTERM", "SIGHUP", "SIGINT"])
def test_sigterm_and_sighup_clean_up_as_ctrl_c_does(tmp_path, start_render, sig, group, says):
    d = folder(tmp_path, {
        "image.glsl": "void mainImage(out vec4 c, in vec2 f) { c = vec4(1.0); }\n",
        "sound.glsl": textwrap.dedent(f"""\
            vec2 mainSound(int samp, float time) {{
                float x = time; {ENDLESS}
                return vec2(x * 0.1);
            }}
        """)})
    proc, worker = start_render(str(d), "-o", "x.wav", "--duration", "600",
                                "--timeout", "600")
    assert [p.name for p in tmp_path.glob(".x.wav.*")]  # the WAV is being written beside
    if group:
        os.killpg(proc.pid, sig)
    else:
        proc.send_signal(sig)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 128 + sig
    assert err.decode().strip() == says  # one line: no traceback, from the worker either
    assert sorted(p.name for p in tmp_path.iterdir()) == ["shader"]  # no temporary file left
    assert until(lambda: gone(worker), 2.0)
