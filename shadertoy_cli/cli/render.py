"""``shadertoy render`` and ``shadertoy info``: thin wrappers over :mod:`shadertoy_cli.render.job`
and :mod:`shadertoy_cli.render.runner`."""

from __future__ import annotations

import sys
import time
from typing import Any, Callable

import click

from shadertoy_cli.cli.base import (CONTEXT_SETTINGS, DateType, FpsType, FramesType, MouseType,
                                    ShardType, SizeType, cluster_options,
                                    compile_timeout_option, positive, read_timeout_option,
                                    timeout_option)
from shadertoy_cli.frame import DEFAULT_DATE, MAX_FPS, MAX_FRAMES, MAX_IFRAME, MIN_FPS
from shadertoy_cli.render.limits import MAX_GIF_FPS, MAX_WAV_DURATION, MIN_GIF_FPS_SHOWN


class BitrateType(click.ParamType):
    name = "RATE"

    def convert(self, value: Any, param: Any, ctx: Any) -> int:
        from shadertoy_cli.errors import UsageError
        from shadertoy_cli.media.video import parse_bitrate

        if isinstance(value, int):
            return value
        try:
            return parse_bitrate(value)
        except UsageError as e:
            self.fail(e.message, param, ctx)


# --- render ---------------------------------------------------------------------------------

@click.command(context_settings=CONTEXT_SETTINGS)
@click.argument("shader")
@click.option("-o", "--output", required=True,
              help="Output: .png .exr .jpg (a still), .gif (an animation), .mp4 .webm .mov "
                   ".mkv (a video, with the Sound pass as its track), a pattern like "
                   "frames/%04d.png (a sequence), .wav (the Sound pass), or - for stdout.")
@click.option("--size", type=SizeType(max_side=65536), help="Render size, e.g. 640x360 "
              "(default: the chapter's size, else 640x360); over 16384 a side needs --tile.")
@click.option("--time", "time_", type=float, callback=positive("--time", True),
              help="iTime of a still (implies iFrame = round(T*fps), which must fit a 32-bit "
                   "int).")
@click.option("--frame", type=int, callback=positive("--frame", True, MAX_IFRAME),
              help=f"iFrame of a still, 0..{MAX_IFRAME} (implies iTime = N/fps). A shader "
                   f"with buffers is simulated from frame 0: at most {MAX_FRAMES} frames.")
@click.option("--fps", type=FpsType(), callback=positive("--fps", maximum=MAX_FPS),
              help="Frames per second, e.g. 30, 29.97 or 30000/1001: iFrameRate, iTimeDelta = "
                   "1/fps, and the GIF's or video's speed (default 60 for stills, 30 for "
                   "video, the chapter's GIF fps or 30 for other animations; "
                   f"{MIN_FPS:g}..{MAX_FPS:g}; a GIF takes {MIN_GIF_FPS_SHOWN:g}..{MAX_GIF_FPS:g}, "
                   "as its delays are whole centiseconds).")
@click.option("--start", type=float, callback=positive("--start", True),
              help="iTime of an animation's first frame (default 0).")
@click.option("--duration", type=float, callback=positive("--duration"),
              help="Seconds of animation (default: the chapter's GIF duration, else 3), or of "
                   f"sound for .wav (default 60, as the site's export; at most "
                   f"{MAX_WAV_DURATION:g}).")
@click.option("--frames", "nframes", type=FramesType(),
              help="Number of frames of animation (instead of --duration), or A:B for the "
                   "global frames A <= n < B: iFrame n, iTime n/fps, and n in a sequence's "
                   f"file names (at most {MAX_FRAMES} frames).")
@click.option("--shard", type=ShardType(),
              help="Render only the K-th (from 1) of N equal parts of the frames, e.g. 3/8 for "
                   "one job of a CI matrix or a SLURM array; the N shards together are the "
                   "whole render.")
@click.option("--mouse", type=MouseType(), help="iMouse: X,Y (button held there) or the raw "
              "four values X,Y,CX,CY with the site's signs.")
@click.option("--date", type=DateType(), help=f"iDate at iTime 0 (default "
              f"{DEFAULT_DATE.isoformat()}, fixed so renders are reproducible).")
@timeout_option
@compile_timeout_option
@read_timeout_option
@click.option("--stand-in", type=click.Path(exists=True, dir_okay=False),
              help="An image bound in place of inputs that cannot exist offline (webcam, mic, "
                   "music, video).")
@click.option("--no-zero-init", is_flag=True,
              help="Leave uninitialised variables alone (WebGL zeroes them; for comparison).")
@click.option("--media", "media_dir", metavar="DIR",
              help="For a SHADER.json: the folder of its media files (as `shadertoy import "
                   "--media`).")
@click.option("--id", "shader_id", metavar="ID",
              help="For a SHADER.json holding several shaders: which one to render.")
@click.option("--codec", help="Video codec: h264 (.mp4 default), hevc, vp9 (.webm default), av1, "
              "prores (.mov default, 4444), ffv1 (.mkv default, lossless).")
@click.option("--crf", type=float, callback=positive("--crf", True),
              help="Video constant quality, lower is better (default h264 18, hevc 20, vp9 24, "
                   "av1 26).")
@click.option("--bitrate", type=BitrateType(), help="Video bitrate instead of --crf, e.g. 8M.")
@click.option("--pix-fmt", help="Video pixel format (default yuv420p; prores yuv444p10le, ffv1 "
              "bgr0); yuv420p needs an even width and height.")
@click.option("--audio", "audio_file", type=click.Path(exists=True, dir_okay=False),
              help="An audio file to use as the video's track instead of the Sound pass "
                   "(from --start on, cut to the video's length).")
@click.option("--no-audio", is_flag=True, help="A video without a sound track.")
@click.option("--ssaa", type=click.IntRange(1, 16), default=1, show_default=True,
              help="Supersample: draw N times the size each side (iResolution the large size), "
                   "then filter down.")
@click.option("--ssaa-filter", type=click.Choice(["lanczos3", "blackman-harris", "box"]),
              default="lanczos3", show_default=True,
              help="OpenImageIO's filter for --ssaa (box: the plain N x N average).")
@click.option("--tile", type=SizeType(), help="Draw a still in tiles of WxH (fragCoord and "
              "iResolution those of the whole image; --timeout per tile), written a band at a "
              "time: for stills over 16384 a side or draws a GPU watchdog would stop.")
@click.option("--motion-blur", type=click.IntRange(1, 256), default=1, show_default=True,
              help="Average N sub-frames per frame over the open shutter (Image-only shaders).")
@click.option("--shutter", type=click.FloatRange(0, 1, min_open=True), default=0.5,
              show_default=True,
              help="Part of each frame's interval the shutter is open for --motion-blur.")
@click.option("--save-state", metavar="FILE",
              help="After the last frame, write the simulation's state (every buffer, Cube A, "
                   "the frame number) to FILE, for --resume-state (docs/scaling.md).")
@click.option("--state-every", type=int, metavar="N",
              help="With --save-state PATTERN (one integer field, like state-%06d.npz): also "
                   "write a state every N frames (at each multiple of N, and at the end), "
                   "numbered by the frame it continues at: the segment states for later "
                   "--resume-state runs or a farm.")
@click.option("--resume-state", metavar="FILE", multiple=True,
              type=click.Path(exists=True, dir_okay=False),
              help="Start the buffers from a state saved by --save-state instead of frame 0; "
                   "the frames go on from its frame. Repeatable with --cluster/--workers: each "
                   "state starts a segment that renders side by side with the others.")
@cluster_options("the frames")
@click.option("--chunk", type=click.IntRange(min=1),
              help="Frames per task with --cluster/--workers (default: about 4 tasks per "
                   "worker, at most 16 frames each; one local worker draws a sequence in "
                   "chunks of up to 256 MiB of pixels).")
def render(shader: str, output: str, size: Any, time_: float | None, frame: int | None,
           fps: float | None, start: float | None, duration: float | None,
           nframes: int | tuple[int, int] | None, shard: tuple[int, int] | None, mouse: Any,
           date: Any, timeout: float, compile_timeout: float, read_timeout: float,
           stand_in: str | None,
           no_zero_init: bool, media_dir: str | None, shader_id: str | None, codec: str | None,
           crf: float | None, bitrate: int | None, pix_fmt: str | None, audio_file: str | None,
           no_audio: bool, ssaa: int, ssaa_filter: str, tile: Any, motion_blur: int,
           shutter: float, save_state: str | None, state_every: int | None,
           resume_state: tuple[str, ...],
           cluster: str | None, workers: int | None, chunk: int | None) -> None:
    """Render SHADER to an image, an animation, a video, a frame sequence or sound.

    SHADER is a .glsl file, a shader folder, a chapter (number or slug) or the site's JSON
    (SHADER.json, imported into a temporary folder for the render). Missing folders of the
    output are made when its first file is written. The files written are listed on stdout,
    one a line (nothing else goes there; with -o - only the frames do).
    """
    from shadertoy_cli.render import job as jobs, runner
    from shadertoy_cli.farm.cluster import in_process
    from shadertoy_cli.render.worker import warm_up

    if time_ is not None and frame is not None:
        raise click.UsageError("give --time or --frame, not both")
    if duration is not None and nframes is not None:
        raise click.UsageError("give --duration or --frames, not both")
    if cluster is not None and workers is not None:
        raise click.UsageError("give --cluster (a running scheduler) or --workers (a local "
                               "cluster), not both")
    if chunk is not None and cluster is None and workers is None:
        raise click.UsageError("--chunk sizes the tasks of --cluster/--workers")
    if cluster is None and (workers is None or in_process(workers)):
        # every output draws with GL here (a farm of worker processes draws elsewhere: no GL
        # worker here; one in-process worker uses this process's): make the context while the
        # shader loads (and Dask starts). After the imports, so the forked worker inherits
        # numpy rather than importing it again (measured: forking before them cost 1.11x the
        # wall time, 1.15x the CPU, on this 2-core machine)
        warm_up()
    job = jobs.RenderJob(
        shader=shader, output=output, size=size, time=time_, frame=frame, fps=fps,
        start=start, duration=duration,
        frames=nframes if isinstance(nframes, int) else None,
        frame_range=nframes if isinstance(nframes, tuple) else None, shard=shard,
        mouse=mouse, date=date, timeout=timeout, compile_timeout=compile_timeout,
        read_timeout=read_timeout,
        zero_init=not no_zero_init, stand_in=stand_in, media=media_dir, shader_id=shader_id,
        codec=codec, crf=crf, bitrate=bitrate, pix_fmt=pix_fmt, audio=audio_file,
        no_audio=no_audio, ssaa=ssaa, ssaa_filter=ssaa_filter, tile=tile,
        motion_blur=motion_blur, shutter=shutter, save_state=save_state,
        state_every=state_every, resume_state=resume_state, cluster=cluster, workers=workers,
        chunk=chunk,
    )
    written = runner.run_render(job, progress=Progress(sys.stderr), stdout=sys.stdout.buffer,
                              note=lambda text: click.echo(text, err=True))
    for path in written:  # on stdout, so they can be piped (empty for -o -)
        click.echo(path)


class Progress:
    """``progress(done, total)`` for a render of several frames: on a terminal a bar, drawn
    from the start (``done`` = 0); piped or in CI a line every :attr:`EVERY_S` seconds, so a
    long render shows it is alive while a short one stays quiet."""

    EVERY_S = 5.0

    def __init__(self, stream: Any, clock: Callable[[], float] = time.monotonic):
        self.stream, self.clock = stream, clock
        self.tty = stream.isatty()
        self.bar: Any = None
        self.last = clock()

    def __call__(self, done: int, total: int) -> None:
        if total <= 1:
            return
        if self.tty:
            if self.bar is None:
                self.bar = click.progressbar(length=total, label="rendering", file=self.stream)
                self.bar.__enter__()
            self.bar.update(done - self.bar.pos)
            if done == total:
                self.bar.__exit__(None, None, None)
        elif done and done < total and self.clock() - self.last >= self.EVERY_S:
            self.last = self.clock()
            click.echo(f"rendering: {done}/{total} frames ({100 * done // total}%)",
                       file=self.stream)


# --- info -----------------------------------------------------------------------------------

@click.command(context_settings=CONTEXT_SETTINGS)
def info() -> None:
    """Print the GL, glslang and OpenImageIO versions: what a bug report needs."""
    from shadertoy_cli.render import runner

    for key, value in runner.environment_info().items():
        click.echo(f"{key}: {value}")
