"""Render farms on a real Dask LocalCluster (2 worker processes, 1 thread each): the frames are
those of one process, bit for bit, whatever the workers do (real GL in every worker)."""

from __future__ import annotations

import contextlib
import logging
import math
import os
import signal
import socket
import sys
import time
from pathlib import Path

import numpy as np
import psutil
import pytest
from click.testing import CliRunner

import distributed  # the [cluster] extra: the test extra brings it, so these always run

from shadertoy_cli.cli import cli
from shadertoy_cli.media.output import read_image
from shadertoy_cli.render.job import RenderJob
from shadertoy_cli.render.runner import run_render
from shadertoy_cli.shader import load_path

ROOT = Path(__file__).resolve().parent.parent
LIFE = ROOT / "shaders" / "game-of-life"
BLUR = ROOT / "shaders" / "blur"
#: frames that differ from each other and across the image
WAVES = ("void mainImage(out vec4 c, in vec2 f) { vec2 p = f / iResolution.xy;\n"
         "  c = vec4(0.5 + 0.5 * sin(6.0 * p.x + iTime), p.y, fract(float(iFrame) * 0.1), 1.0); }\n")
#: fine detail everywhere, derivatives of squares included (a tile whose corner paired a quad's
#: pixels otherwise than the whole image would show), for tiles and --ssaa's filter
DETAIL = ("void mainImage(out vec4 c, in vec2 f) { vec2 q = f - 0.5 * iResolution.xy + iTime;\n"
          "  float d = abs(dFdx(q.x * q.x) + dFdy(q.y * q.y));\n"
          "  c = vec4(fract(f.x * 0.37 + f.y * 0.11), fract(length(q) / 3.7), fract(d * 0.05),"
          " 1.0); }\n")
#: slow enough (a few ms a frame on one llvmpipe thread) that a worker is killed mid-task
SLOW = ("void mainImage(out vec4 c, in vec2 f) { float x = f.x * 0.01 + iTime;\n"
        "  for (int i = 0; i < 400; i++) { x = fract(sin(x * 1.37) + cos(x)); }\n"
        "  c = vec4(x, f.y / iResolution.y, float(iFrame) / 255.0, 1.0); }\n")


def run(*args):
    return CliRunner().invoke(cli, [str(a) for a in args], catch_exceptions=False)


def frames_in(folder: Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in sorted(folder.iterdir())}


def started_since(before: set[int]) -> set[int]:
    """Processes below this one that were not there before, less those that live as long as
    this process (Python's resource tracker and multiprocessing's fork server, started by the
    first cluster that needs them, and this process's own GL worker) and exited ones not yet
    reaped."""
    from shadertoy_cli.render import worker as api

    own = api._shared.proc.pid if api._shared is not None else None
    out = set()
    for p in psutil.Process().children(recursive=True):
        try:
            if p.pid in before or p.pid == own or p.status() == psutil.STATUS_ZOMBIE:
                continue
            cmd = " ".join(p.cmdline())
        except psutil.NoSuchProcess:
            continue
        if "resource_tracker" not in cmd and "forkserver" not in cmd:
            out.add(p.pid)
    return out


def describe(pids: set[int]) -> list[str]:
    out = []
    for pid in pids:
        try:
            out.append(f"{pid}: {' '.join(psutil.Process(pid).cmdline())}")
        except psutil.NoSuchProcess:
            out.append(f"{pid}: (gone)")
    return out


def all_gone(before: set[int]) -> bool:
    deadline = time.monotonic() + 20
    while started_since(before) and time.monotonic() < deadline:
        time.sleep(0.2)
    return not started_since(before)


@pytest.fixture(scope="module")
def cluster():
    """Two worker processes on 127.0.0.1; closed, with every process it started, at the end."""
    before = {p.pid for p in psutil.Process().children(recursive=True)}
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  host="127.0.0.1", dashboard_address="127.0.0.1:0",
                                  silence_logs=logging.CRITICAL,
                                  env={"LP_NUM_THREADS": "1"}) as c:
        yield c
    assert all_gone(before), f"processes left running: {describe(started_since(before))}"


@pytest.fixture(scope="module")
def client(cluster):
    with distributed.Client(cluster, set_as_default=False) as c:
        yield c


def single_and_farm(shader, tmp_path: Path, out: str, address: str, *extra,
                    chunk: int) -> tuple:
    one, farm = tmp_path / "one", tmp_path / "farm"
    one.mkdir()
    farm.mkdir()
    r = run("render", shader, "-o", one / out, *extra)
    assert r.exit_code == 0, r.output
    r = run("render", shader, "-o", farm / out, *extra, "--cluster", address, "--chunk", chunk)
    assert r.exit_code == 0, r.output
    return frames_in(one), frames_in(farm), r


def test_frames_are_bit_identical_to_one_process(cluster, shader_file, tmp_path):
    p = shader_file(WAVES)
    one, farm, _ = single_and_farm(p, tmp_path, "%05d.png", cluster.scheduler_address,
                                   "--size", "64x36", "--frames", "3:17", chunk=3)
    assert list(farm) == [f"{n:05d}.png" for n in range(3, 17)]
    assert farm == one  # byte for byte
    assert len(set(one.values())) == 14


def test_a_gif_gathered_in_order(cluster, shader_file, tmp_path):
    p = shader_file(WAVES)
    one, farm, _ = single_and_farm(p, tmp_path, "a.gif", cluster.scheduler_address,
                                   "--size", "32x18", "--frames", "10", chunk=2)
    assert farm == one


@pytest.mark.parametrize("name", ["v.mp4", "v.webm"])
def test_a_video_with_its_soundtrack_gathered_in_order(cluster, shader_file, tmp_path, name):
    """A video is written by the client from the workers' frames, in order, with the Sound
    pass as its soundtrack (drawn on the client's GL worker): the same file, byte for byte,
    as one process writes (video files are byte-reproducible: tests/test_reproducible.py)."""
    import av

    sound = ROOT / "shaders" / "sound"
    one, farm, _ = single_and_farm(sound, tmp_path, name, cluster.scheduler_address,
                                   "--size", "32x18", "--frames", "12", chunk=3)
    assert farm == one
    with av.open(str(tmp_path / "farm" / name)) as f:
        assert [s.type for s in f.streams] == ["video", "audio"]
        assert f.streams.video[0].frames in (0, 12)  # (WebM does not say; MP4 does)
        assert sum(1 for _ in f.decode(video=0)) == 12


def test_float_frames_keep_their_values(cluster, shader_file, tmp_path):
    p = shader_file(WAVES)
    one, farm, _ = single_and_farm(p, tmp_path, "f%02d.exr", cluster.scheduler_address,
                                   "--size", "16x8", "--frames", "0:5", chunk=2)
    assert list(farm) == list(one) == [f"f{n:02d}.exr" for n in range(5)]
    assert farm == one  # byte for byte: no EXR header carries the wall clock (capDate)
    for name in one:
        a = read_image(tmp_path / "one" / name)
        assert a.dtype == np.float32
        assert np.array_equal(a, read_image(tmp_path / "farm" / name))


def test_shards_on_the_farm_together_equal_the_whole(cluster, shader_file, tmp_path):
    p = shader_file(WAVES)
    (tmp_path / "whole").mkdir()
    (tmp_path / "shards").mkdir()
    assert run("render", p, "-o", tmp_path / "whole" / "%03d.png", "--size", "32x18",
               "--frames", "0:11").exit_code == 0
    for k in (1, 2, 3):
        r = run("render", p, "-o", tmp_path / "shards" / "%03d.png", "--size", "32x18",
                "--frames", "0:11", "--shard", f"{k}/3", "--cluster", cluster.scheduler_address)
        assert r.exit_code == 0, r.output
    assert frames_in(tmp_path / "shards") == frames_in(tmp_path / "whole")


@pytest.mark.parametrize("shader", [LIFE, BLUR], ids=["game-of-life", "blur"])
def test_a_simulation_runs_as_a_chain_and_segments_side_by_side(cluster, shader, tmp_path):
    opts = ("--size", "48x27", "--frames", "0:14")
    one, chain, r = single_and_farm(shader, tmp_path, "%04d.png", cluster.scheduler_address,
                                    *opts, chunk=3)
    assert chain == one and len(one) == 14
    assert r.output.count("note: has buffers, so each frame depends on the one before") == 1
    # segment states from earlier runs: 0-5 from frame 0, 5-9 and 9-14 from their states
    s5, s9 = tmp_path / "s5.state", tmp_path / "s9.state"
    (tmp_path / "pre").mkdir()
    assert run("render", shader, "-o", tmp_path / "pre" / "%04d.png", "--size", "48x27",
               "--frames", "0:5", "--save-state", s5).exit_code == 0
    assert run("render", shader, "-o", tmp_path / "pre" / "%04d.png", "--size", "48x27",
               "--frames", "5:9", "--resume-state", s5, "--save-state", s9).exit_code == 0
    seg = tmp_path / "seg"
    seg.mkdir()
    r = run("render", shader, "-o", seg / "%04d.png", *opts, "--resume-state", s5,
            "--resume-state", s9, "--chunk", "2", "--cluster", cluster.scheduler_address)
    assert r.exit_code == 0, r.output
    assert "note:" not in r.output  # the segments run side by side
    assert frames_in(seg) == one


def farm_tasks(client, job: RenderJob) -> list[tuple[str, str]]:
    """Run ``job``; the (key, worker) of each of its tasks that drew, in the order they ran."""
    with distributed.get_task_stream(client=client) as ts:
        run_render(job)
    return [(t["key"], t["worker"]) for t in sorted(ts.data, key=lambda t: t["startstops"][0]["start"])
            if str(t["key"]).startswith("shadertoy-0")]


def test_a_tiled_still_is_split_into_tasks_and_equals_one_process(cluster, client, shader_file,
                                                                  tmp_path):
    p = str(shader_file(DETAIL))
    opts = dict(size=(64, 36), time=0.4, ssaa=2, tile=(24, 16))
    run_render(RenderJob(p, str(tmp_path / "one.png"), **opts))
    run_render(RenderJob(p, str(tmp_path / "whole.png"), **{**opts, "tile": None}))
    tasks = farm_tasks(client, RenderJob(p, str(tmp_path / "farm.png"), **opts,
                                         cluster=cluster.scheduler_address))
    assert len(tasks) == 9  # 3 x 3 tiles, a task each
    assert (tmp_path / "farm.png").read_bytes() == (tmp_path / "one.png").read_bytes()
    # and the pixels are those of the untiled still (streamed by rows, the file is not)
    assert np.array_equal(read_image(tmp_path / "farm.png"), read_image(tmp_path / "whole.png"))


def test_a_big_still_is_tiled_by_the_farm_itself(cluster, client, shader_file, tmp_path,
                                                 monkeypatch):
    from shadertoy_cli.farm import plan

    monkeypatch.setattr(plan, "AUTO_TILE_PIXELS", 64 * 36 * 4)  # 64x36 at --ssaa 2: "big"
    monkeypatch.setattr(plan, "MIN_BAND_ROWS", 8)
    p = str(shader_file(DETAIL))
    opts = dict(size=(64, 36), time=0.4, ssaa=2)
    one: list = []
    run_render(RenderJob(p, str(tmp_path / "one.png"), **opts),
               progress=lambda *a: one.append(a))
    farm: list = []
    with distributed.get_task_stream(client=client) as ts:
        run_render(RenderJob(p, str(tmp_path / "farm.png"), **opts,
                             cluster=cluster.scheduler_address),
                   progress=lambda *a: farm.append(a))
    tasks = [t for t in ts.data if str(t["key"]).startswith("shadertoy-0")]
    assert len(tasks) == 4  # bands of 8 rows or more, 36 // 8 = 4 of them (9 rows each)
    assert (tmp_path / "farm.png").read_bytes() == (tmp_path / "one.png").read_bytes()
    assert farm == one == [(0, 1), (1, 1)]  # a still's progress, tiled or not
    assert plan.auto_tile(load_path(Path(p)), (64, 36), plan.RenderOptions(), 2) is None  # at 1x


@pytest.mark.parametrize("extra", [("--ssaa", "2"), ("--motion-blur", "3"),
                                   ("--ssaa", "3", "--ssaa-filter", "box", "--motion-blur", "2")],
                         ids=["ssaa", "motion-blur", "both"])
def test_ssaa_and_motion_blur_are_done_on_the_workers(cluster, shader_file, tmp_path, extra):
    p = shader_file(DETAIL)
    one, farm, _ = single_and_farm(p, tmp_path, "%02d.png", cluster.scheduler_address,
                                   "--size", "64x36", "--frames", "0:5", *extra, chunk=2)
    assert list(farm) == [f"{n:02d}.png" for n in range(5)]
    assert farm == one  # byte for byte
    assert len(set(one.values())) == 5


def test_the_farm_refuses_what_one_process_refuses(cluster, shader_file, tmp_path):
    p = shader_file(DETAIL)
    for args in (("--motion-blur", "2", "-o", tmp_path / "%02d.png", "--frames", "3"),
                 ("--tile", "16x16", "-o", tmp_path / "a.gif", "--frames", "3")):
        shader = LIFE if "--motion-blur" in args else p
        one = run("render", shader, *args)
        farm = run("render", shader, *args, "--cluster", cluster.scheduler_address)
        assert one.exit_code == farm.exit_code == 2
        assert farm.output == one.output and one.output.startswith("Error: ")
    assert sorted(x.name for x in tmp_path.iterdir()) == ["shader.glsl"]


def _gl_workers(client) -> dict[str, int]:
    """Each Dask worker's GL worker process id (0 while it has none)."""
    def gl_pid() -> int:
        from shadertoy_cli.render import worker as api

        return api._shared.proc.pid if api._shared is not None else 0

    return client.run(gl_pid)


def test_each_worker_keeps_its_gl_worker_across_tasks(cluster, client, shader_file, tmp_path):
    p = shader_file(WAVES)
    job = RenderJob(str(p), str(tmp_path / "%03d.png"), size=(16, 8), frame_range=(0, 12),
                    cluster=cluster.scheduler_address, chunk=1)
    run_render(job)
    first = _gl_workers(client)
    run_render(job)
    assert _gl_workers(client) == first and all(first.values())
    assert len(set(first.values())) == 2  # one each


def test_a_killed_worker_leaves_the_output_complete_and_identical(cluster, client,
                                                                  shader_file, tmp_path):
    p = shader_file(SLOW)
    (tmp_path / "one").mkdir()
    (tmp_path / "farm").mkdir()
    opts = dict(size=(96, 54), frame_range=(0, 24))
    run_render(RenderJob(str(p), str(tmp_path / "one" / "%03d.png"), **opts))
    pids = client.run(os.getpid)
    gl = _gl_workers(client)
    killed: list[int] = []

    def kill_one(done: int, total: int) -> None:
        if killed or done < 2:
            return
        busy = [w for w, keys in client.processing().items() if keys and w in pids]
        victim = busy[0] if busy else next(iter(pids))
        os.kill(pids[victim], signal.SIGKILL)
        killed.extend([pids[victim], gl[victim]])

    run_render(RenderJob(str(p), str(tmp_path / "farm" / "%03d.png"), **opts,
                         cluster=cluster.scheduler_address, chunk=2), progress=kill_one)
    assert killed
    assert frames_in(tmp_path / "farm") == frames_in(tmp_path / "one")
    assert len(frames_in(tmp_path / "farm")) == 24
    client.wait_for_workers(2, timeout=30)  # the nanny started a new one
    assert killed[0] not in client.run(os.getpid).values()
    deadline = time.monotonic() + 20  # the dead worker's GL worker exits on its own
    while any(psutil.pid_exists(q) and psutil.Process(q).status() != psutil.STATUS_ZOMBIE
              for q in killed[1:] if q) and time.monotonic() < deadline:
        time.sleep(0.1)
    assert not any(psutil.pid_exists(q) and psutil.Process(q).status() != psutil.STATUS_ZOMBIE
                   for q in killed[1:] if q)


def test_workers_report_progress_on_one_topic_marked_with_each_render(cluster, client,
                                                                     shader_file, tmp_path):
    """On a cluster of worker processes, progress moves while a chunk is drawn (the tasks'
    Dask events cross the scheduler), and every render's events go on one topic, each marked
    with its render's token: a scheduler keeps every topic it has seen, so a topic a render
    would grow a long-lived scheduler render after render."""
    from shadertoy_cli.farm.tasks import PROGRESS_TOPIC

    p = shader_file(SLOW)
    calls: list[list[int]] = []
    for k in range(2):
        seen: list[int] = []
        run_render(RenderJob(str(p), str(tmp_path / f"{k}-%02d.png"), size=(320, 180),
                             frames=24, cluster=cluster.scheduler_address, chunk=24),
                   progress=lambda done, total: seen.append(done))
        calls.append(seen)
    for seen in calls:  # one chunk of 24 frames, yet counts between 0 and 24 came
        assert seen[0] == 0 and seen[-1] == 24 and seen == sorted(set(seen))
        assert [d for d in seen if 0 < d < 24], seen
    ours = {t for t in client.get_events() if str(t).startswith("shadertoy")}
    assert ours == {PROGRESS_TOPIC}
    plans = {msg["plan"] for _, msg in client.get_events(PROGRESS_TOPIC)}
    assert len(plans) >= 2


def test_a_compile_error_is_reported_once(cluster, shader_file, tmp_path):
    bad = shader_file("void mainImage(out vec4 c, in vec2 f) {\n  c = vec4(nope);\n}\n", "bad.glsl")
    out = tmp_path / "out"
    out.mkdir()
    one = run("render", bad, "-o", out / "%03d.png", "--frames", "12", "--size", "16x8")
    farm = run("render", bad, "-o", out / "%03d.png", "--frames", "12", "--size", "16x8",
               "--chunk", "1", "--cluster", cluster.scheduler_address)
    assert one.exit_code == farm.exit_code == 1
    assert farm.output == one.output
    assert farm.output.count("`nope' undeclared") == 1
    assert list(out.iterdir()) == []


def test_a_scheduler_where_nothing_listens_fails_fast(shader_file, tmp_path):
    with socket.socket() as s:  # a port that was free a moment ago: nothing listens there
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    p = shader_file(WAVES)
    r = run("render", p, "-o", tmp_path / "%03d.png", "--frames", "3",
            "--cluster", f"tcp://127.0.0.1:{port}")
    assert r.exit_code == 1
    assert r.output.strip().startswith(
        f"error: cannot reach a Dask scheduler at tcp://127.0.0.1:{port}: Connection refused; "
        "start one with `dask scheduler`")
    assert "\n" not in r.output.strip()
    assert sorted(x.name for x in tmp_path.iterdir()) == ["shader.glsl"]


def test_without_dask_the_error_names_the_extra(monkeypatch, shader_file, tmp_path):
    monkeypatch.setitem(sys.modules, "distributed", None)  # import distributed fails
    p = shader_file(WAVES)
    for flag in (["--cluster", "tcp://127.0.0.1:8786"], ["--workers", "2"]):
        r = run("render", p, "-o", tmp_path / "%03d.png", "--frames", "3", *flag)
        assert r.exit_code == 1
        assert r.output == (f"error: {flag[0]} needs Dask distributed, which is not installed: "
                            "pip install 'shadertoy-cli[cluster]'\n")


def test_workers_starts_and_stops_a_local_cluster(shader_file, tmp_path):
    p = shader_file(WAVES)
    before = started_since(set())
    one, farm = tmp_path / "one", tmp_path / "farm"
    one.mkdir()
    farm.mkdir()
    assert run("render", p, "-o", one / "%02d.png", "--size", "16x8", "--frames", "6"
               ).exit_code == 0
    r = run("render", p, "-o", farm / "%02d.png", "--size", "16x8", "--frames", "6",
            "--workers", "2")
    assert r.exit_code == 0, r.output
    assert frames_in(farm) == frames_in(one)
    assert all_gone(before), f"processes left running: {describe(started_since(before))}"


def test_one_local_worker_runs_in_this_process(shader_file, tmp_path, monkeypatch):
    """--workers 1: the Dask worker in this process (no worker process), drawing with this
    process's GL worker; the frames are those of one process."""
    import shadertoy_cli.farm.cluster as cluster_mod
    from shadertoy_cli.render import worker as api

    p = shader_file(WAVES)
    one, farm = tmp_path / "one", tmp_path / "farm"
    one.mkdir()
    farm.mkdir()
    assert run("render", p, "-o", one / "%02d.png", "--size", "16x8", "--frames", "6"
               ).exit_code == 0
    seen = []
    real = cluster_mod._in_process_cluster

    def watched(distributed):  # what the cluster looks like while the render runs
        with real(distributed) as client:
            seen.append((client.scheduler.address, set(client.run(os.getpid).values())))
            yield client
    monkeypatch.setattr(cluster_mod, "_in_process_cluster", contextlib.contextmanager(watched))
    before = started_since(set())
    r = run("render", p, "-o", farm / "%02d.png", "--size", "16x8", "--frames", "6",
            "--workers", "1")
    assert r.exit_code == 0, r.output
    assert frames_in(farm) == frames_in(one)
    [(address, pids)] = seen
    assert address.startswith("inproc://") and pids == {os.getpid()}
    assert api._shared is not None and api._shared.alive()  # the GL worker kept, as one process
    assert all_gone(before), f"processes left running: {describe(started_since(before))}"

def test_one_local_worker_from_a_script_without_a_main_guard(shader_file, tmp_path):
    """The library's run_render(workers=1) in a plain script, before and after a render that
    fails (which ends the GL worker): the script runs once, as with one process. The GL worker
    is forked before Dask starts, and forked again after the failure: spawning it (what a
    process that has imported moderngl does) re-runs the script (found by hand, "the GL worker
    process exited with status 1"; then in review, after a failed render)."""
    import subprocess

    good = shader_file(WAVES)
    bad = tmp_path / "bad.glsl"
    bad.write_text("void mainImage(out vec4 c, in vec2 f) { c = vec4(undefined_thing); }\n")
    script = tmp_path / "farm_script.py"
    script.write_text(
        "print('script started', flush=True)\n"
        "from shadertoy_cli.errors import ShadertoyError\n"
        "from shadertoy_cli.render.job import RenderJob\n"
        "from shadertoy_cli.render.runner import run_render\n"
        f"for name, shader, workers in (('farm', {str(good)!r}, 1), ('bad', {str(bad)!r}, 1),\n"
        f"                              ('again', {str(good)!r}, 1), ('one', {str(good)!r}, None)):\n"
        "    try:\n"
        f"        run_render(RenderJob(shader, {str(tmp_path)!r} + f'/{{name}}%02d.png',\n"
        "                             size=(16, 8), frames=4, workers=workers))\n"
        "    except ShadertoyError as e:\n"
        "        print('failed', name, flush=True)\n")
    r = subprocess.run([sys.executable, str(script)], capture_output=True, text=True,
                       timeout=120, cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert r.stdout.splitlines() == ["script started", "failed bad"], r.stdout + r.stderr
    for name in ("farm", "again"):
        for n in range(4):
            assert (tmp_path / f"{name}{n:02d}.png").read_bytes() == \
                (tmp_path / f"one{n:02d}.png").read_bytes()


def test_progress_moves_frame_by_frame_while_one_chunk_is_drawn(shader_file, tmp_path,
                                                                 monkeypatch):
    """A task reports the frames it has drawn (a Dask event), so progress moves before its
    chunk comes back: --workers 1 draws these 12 frames as one chunk, and progress still
    passes through counts between 0 and 12, in order, on the client's own thread."""
    import threading

    import shadertoy_cli.farm.gather as gather
    import shadertoy_cli.farm.tasks as tasks

    monkeypatch.setattr(tasks, "PROGRESS_EVERY_S", 0.0)  # every frame (in this process)
    chunks: list[int] = []
    real_plan = gather.plan

    def counted_plan(*args, **kwargs):
        farm_plan = real_plan(*args, **kwargs)
        chunks.append(len(farm_plan.chunks))
        return farm_plan
    monkeypatch.setattr(gather, "plan", counted_plan)
    seen: list[tuple[int, int, bool]] = []

    def progress(done: int, total: int) -> None:
        seen.append((done, total, threading.current_thread() is threading.main_thread()))

    one = tmp_path / "one"
    one.mkdir()
    run_render(RenderJob(str(shader_file(SLOW)), str(tmp_path / "%02d.png"), size=(96, 54),
                         frames=12))
    run_render(RenderJob(str(shader_file(SLOW)), str(one / "%02d.png"), size=(96, 54),
                         frames=12, workers=1), progress=progress)
    assert chunks == [1]
    done = [d for d, _, _ in seen]
    assert done[0] == 0 and done[-1] == 12 and done == sorted(set(done))
    assert [d for d in done if 0 < d < 12], f"progress only when the chunk ended: {done}"
    assert all(total == 12 and main for _, total, main in seen)
    assert frames_in(one) == {p.name: p.read_bytes() for p in sorted(tmp_path.glob("*.png"))}



@pytest.mark.parametrize("workers", [1, 2])
def test_a_local_cluster_listens_on_this_machine_only_and_says_nothing(workers):
    """Dask starts HTTP servers even without a dashboard: in process (on its in-process
    transport) they listened on every interface, the scheduler's at 8787, warning on stderr
    when something there had that port (a notebook's Dask dashboard). With 8787 taken, a
    local cluster's listening sockets are all on 127.0.0.1, none at 8787, and it warns of
    nothing."""
    import warnings

    from shadertoy_cli.farm.cluster import open_client

    with contextlib.ExitStack() as stack:
        taken = stack.enter_context(socket.socket())
        taken.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        with contextlib.suppress(OSError):  # else something else has it: the same test
            taken.bind(("0.0.0.0", 8787))
            taken.listen()
        caught = stack.enter_context(warnings.catch_warnings(record=True))
        warnings.simplefilter("always")
        client = stack.enter_context(open_client(None, workers))
        assert client.submit(sum, [1, 2]).result() == 3
        ours = {os.getpid()} | set(client.run(os.getpid).values())
        listening = [c.laddr for pid in ours
                     for c in psutil.Process(pid).net_connections("inet")
                     if c.status == psutil.CONN_LISTEN
                     and not (pid == os.getpid() and c.fd == taken.fileno())]
    assert listening and all(a.ip == "127.0.0.1" and a.port != 8787 for a in listening), listening
    assert not [str(w.message) for w in caught if "in use" in str(w.message)]


def test_sigterm_stops_a_one_worker_render_at_once(shader_file, tmp_path):
    """A render stopped mid-task (SIGTERM) ends the task being drawn on the in-process worker
    instead of waiting for it: the process exits promptly, leaving no output and no process."""
    import subprocess

    p = shader_file(SLOW)
    cmd = [sys.executable, "-m", "shadertoy_cli", "render", str(p), "-o",
           str(tmp_path / "%04d.png"), "--size", "320x180", "--frames", "1000", "--chunk",
           "1000", "--workers", "1"]
    proc = subprocess.Popen(cmd, stderr=subprocess.PIPE, stdout=subprocess.DEVNULL,
                            start_new_session=True)
    try:
        deadline = time.monotonic() + 60
        children: list = []
        while time.monotonic() < deadline:  # until its GL worker is drawing the one task
            children = psutil.Process(proc.pid).children(recursive=True)
            busy = sum(c.cpu_times().user for c in children if c.is_running())
            if busy > 1.5:  # past the context and compile (~0.2 s)
                break
            time.sleep(0.1)
        assert proc.poll() is None and children
        proc.send_signal(signal.SIGTERM)
        t0 = time.monotonic()
        rest = proc.communicate(timeout=60)[1]
        took = time.monotonic() - t0
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
    assert proc.returncode == 128 + signal.SIGTERM, rest.decode()
    assert b"terminated by SIGTERM" in rest
    assert took < 20, took  # the 1000-frame task takes a minute or more here
    assert sorted(x.name for x in tmp_path.iterdir()) == ["shader.glsl"]
    gone, alive = psutil.wait_procs(children, timeout=20)
    assert not alive, [c.pid for c in alive]


def test_golden_check_on_the_cluster_reports_as_one_process(cluster, tmp_path, monkeypatch):
    import shutil

    shutil.copytree(Path(__file__).parent / "golden_fixtures" / "sphere", tmp_path / "sphere")
    monkeypatch.chdir(tmp_path)  # relative paths, as a user gives them
    monkeypatch.delenv("GITHUB_STEP_SUMMARY", raising=False)
    one = run("golden", "check", "sphere", "-v")
    farm = run("golden", "check", "sphere", "-v", "--cluster", cluster.scheduler_address)
    assert one.exit_code == farm.exit_code == 0, farm.output
    assert farm.stdout == one.stdout == ("ok       sphere t=0.5\nok       sphere t=1\n"
                                         "ok       sphere-mouse frame 30\n")
    shader = tmp_path / "sphere" / "sphere.glsl"
    shader.write_text(shader.read_text().replace("#define RADIUS 1.0", "#define RADIUS 1.05"))
    one = run("golden", "check", "sphere", "--results", "one")
    farm = run("golden", "check", "sphere", "--results", "farm", "--cluster",
               cluster.scheduler_address)
    assert one.exit_code == farm.exit_code == 1
    assert farm.stdout == one.stdout and len(farm.stdout.splitlines()) == 3
    for name in sorted(p.name for p in (tmp_path / "one" / "sphere").iterdir()):
        assert ((tmp_path / "farm" / "sphere" / name).read_bytes()
                == (tmp_path / "one" / "sphere" / name).read_bytes()), name


def test_plans_cut_frames_into_chunks_and_simulations_into_chains():
    from shadertoy_cli.farm.plan import RenderOptions, plan
    from shadertoy_cli.frame import frame_span
    from shadertoy_cli.render.plan import FrameRun
    from shadertoy_cli.render.state import SimState
    from shadertoy_cli.shader import Shader, load_shader

    flat = Shader.from_code("void mainImage(out vec4 c, in vec2 f) { c = vec4(1.0); }\n")
    frames = frame_span(0, 10)
    p = plan(flat, (8, 8), FrameRun.listed(frames), RenderOptions(), workers=2, chunk=4)
    assert [[f.frame for f in c.frames] for c in p.chunks] == [[0, 1, 2, 3], [4, 5, 6, 7], [8, 9]]
    assert not p.sequential and not any(c.chained or c.keep_state for c in p.chunks)
    life = load_shader(LIFE)
    run = FrameRun.history(frames[3:])  # frames 0-2 drawn for history only
    assert [e for _, e in run] == [n >= 3 for n in range(10)]
    p = plan(life, (8, 8), run, RenderOptions(), workers=2, chunk=4)
    assert p.sequential and [c.chained for c in p.chunks] == [False, True, True]
    assert [c.keep_state for c in p.chunks] == [True, True, False]
    assert [c.outputs for c in p.chunks] == [1, 4, 2]
    s6 = SimState(6, (8, 8), 60.0, "", {})
    p = plan(life, (8, 8), run, RenderOptions(), workers=2, chunk=4,
             segments=[(6, s6)], keep_last_state=True)
    assert not p.sequential
    assert [[f.frame for f in c.frames] for c in p.chunks] == [[0, 1, 2, 3], [4, 5], [6, 7, 8, 9]]
    assert [c.chained for c in p.chunks] == [False, True, False] and p.chunks[2].state is s6
    assert p.chunks[-1].keep_state  # for --save-state
    # a segment whose frames are all history is not drawn at all
    p = plan(life, (8, 8), FrameRun.history(frames[7:]), RenderOptions(), workers=2,
             chunk=4, segments=[(6, s6)])
    assert [[f.frame for f in c.frames] for c in p.chunks] == [[6, 7, 8, 9]]
    # one frame late in a long history: a chain of at most MAX_CHAIN_TASKS links, not a task
    # per frame drawn, covering every frame once
    from shadertoy_cli.farm.plan import MAX_CHAIN_TASKS

    run = FrameRun.history(frame_span(99_999, 100_000))
    p = plan(life, (8, 8), run, RenderOptions(), workers=2)
    assert len(p.chunks) == MAX_CHAIN_TASKS and p.sequential
    spans = [c.run.span for c in p.chunks]
    assert spans[0][0] == 0 and spans[-1][1] == 99_999
    assert all(a[1] + 1 == b[0] for a, b in zip(spans, spans[1:]))
    assert [c.outputs for c in p.chunks] == [0] * (MAX_CHAIN_TASKS - 1) + [1]


def test_frames_arriving_unaligned_are_aligned_for_the_writers():
    from shadertoy_cli.farm.gather import aligned

    raw = np.zeros(4 * 8 * 4 + 1, np.uint8)
    odd = raw[1:].view(np.float32).reshape(4, 2, 4)  # one byte off: not float-aligned
    assert not odd.flags.aligned
    fixed = aligned(odd)
    assert fixed.flags.aligned and np.array_equal(fixed, odd)
    ok = np.zeros((4, 2, 4), np.float32)
    assert aligned(ok) is ok  # no copy when none is needed


def test_one_local_worker_draws_a_sequence_in_fewer_larger_chunks():
    from shadertoy_cli.farm.plan import MAX_CHUNK, chunk_size, one_worker_chunk

    assert chunk_size(120, 1) == MAX_CHUNK == 16  # a cluster's default
    # one chunk (progress comes from the task, frame by frame: test_progress_moves_...)
    assert one_worker_chunk(120, (640, 360), False) == 120
    assert one_worker_chunk(10, (64, 36), False) == 10
    # 256 MiB of 640x360 RGBA8 is 291 frames: 3600 go in 13 chunks of 277 (the last 276)
    assert one_worker_chunk(3600, (640, 360), False) == 277
    assert math.ceil(3600 / 277) == 13 and 277 * 921_600 <= 256 << 20
    # never more frames than a cluster's chunk where that would hold over 256 MiB of pixels
    assert one_worker_chunk(3600, (3840, 2160), False) == one_worker_chunk(
        3600, (3840, 2160), True) == MAX_CHUNK


def test_one_local_worker_leaves_a_simulations_chain_to_the_farm_and_counts_output_frames():
    """`--workers 1` picks larger chunks for a sequence, but not for a shader with buffers: its
    chain is sized by the frames drawn (at most MAX_CHAIN_TASKS tasks), so --frames
    2000:2004 is not 2000 one-frame tasks; and motion blur's sub-frames are not output frames
    (found in review: the chain took 44 s against 0.6 s in one process)."""
    from shadertoy_cli.farm.plan import one_worker_chunk
    from shadertoy_cli.farm.gather import chunk_for
    from shadertoy_cli.render.job import RenderJob, resolve

    life = resolve(RenderJob(shader=str(LIFE), output="f%05d.png", size=(32, 18),
                             frame_range=(2000, 2004), workers=1))
    assert chunk_for(RenderJob(shader=str(LIFE), output="f%05d.png", workers=1),
                             life, ".png") is None
    flat = resolve(RenderJob(shader=str(ROOT / "shaders" / "plasma.glsl"), output="f%05d.png", size=(32, 18),
                             frames=8, workers=1, motion_blur=4))
    assert flat.run.outputs == 32  # every sub-frame is sent back to be averaged
    assert chunk_for(RenderJob(shader=str(ROOT / "shaders" / "plasma.glsl"), output="f%05d.png", workers=1,
                                       motion_blur=4), flat, ".png") == one_worker_chunk(
        8, (32, 18), False) == 8
