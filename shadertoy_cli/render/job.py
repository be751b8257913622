"""A render job as the CLI describes it (:class:`RenderJob`), and the job resolved against a
shader's defaults and checked before anything is drawn (:func:`resolve`, :class:`ResolvedJob`).

:mod:`shadertoy_cli.render.runner` runs it. This never imports click.
"""

from __future__ import annotations

import datetime as dt
import os
import re
from dataclasses import dataclass
from typing import TYPE_CHECKING

from shadertoy_cli.media import files, output
from shadertoy_cli.media import wav as sound
from shadertoy_cli.errors import InputError, UsageError
from shadertoy_cli.frame import (DEFAULT_DATE, DEFAULT_FPS, MAX_FPS, MAX_FRAMES, MAX_IFRAME,
                                 MIN_FPS, SAMPLE_RATE, FrameInputs, check_iframe, check_number,
                                 count_text, frame_count, frame_span, mouse_uniform, shard_bounds,
                                 single_frame, timeline)
from shadertoy_cli.render import checkpoints, motion_blur, supersample, tiles
from shadertoy_cli.render.api import (DEFAULT_COMPILE_TIMEOUT, DEFAULT_READ_TIMEOUT,
                                      DEFAULT_TIMEOUT, MAX_SIZE)
from shadertoy_cli.render.limits import (MAX_OUTPUT_ENV, approx_bytes, max_output_bytes,
                                         output_memory)
from shadertoy_cli.render.limits import (MAX_GIF_FPS, MAX_TIMEOUT, MAX_WAV_DURATION,
                                         MIN_GIF_FPS, MIN_GIF_FPS_SHOWN)
from shadertoy_cli.render.plan import FrameRun, check_history, needs_history, plan_run
from shadertoy_cli.render.state import SimState, check_resumable, load_state, no_state_error
from shadertoy_cli.shader import Shader, input_files, load_shader

if TYPE_CHECKING:
    from shadertoy_cli.media.video import VideoPlan

DEFAULT_SIZE = (640, 360)
DEFAULT_GIF_FPS = 30.0
DEFAULT_VIDEO_FPS = 30.0
DEFAULT_DURATION = 3.0


@dataclass(frozen=True)
class RenderJob:
    #: a .glsl file, a shader folder, a chapter, the site's JSON (x.json), or a loaded Shader
    shader: str | Shader
    output: str
    size: tuple[int, int] | None = None
    time: float | None = None
    frame: int | None = None
    fps: float | None = None
    start: float | None = None
    duration: float | None = None
    frames: int | None = None
    #: the global frames A <= n < B (``--frames A:B``): iFrame n, iTime n/fps, file number n
    frame_range: tuple[int, int] | None = None
    #: (K, N): only the K-th (from 1) of N equal parts of the frames asked for (``--shard K/N``)
    shard: tuple[int, int] | None = None
    mouse: tuple[float, float, float, float] | None = None
    date: dt.datetime | None = None
    timeout: float = DEFAULT_TIMEOUT
    compile_timeout: float = DEFAULT_COMPILE_TIMEOUT
    #: seconds the GL worker may take to read and decode each media file
    read_timeout: float = DEFAULT_READ_TIMEOUT
    zero_init: bool = True
    #: an image bound in place of inputs that cannot exist offline (webcam, video, ...)
    stand_in: str | None = None
    #: for the site's JSON: the folder of its media files, and which shader of a list
    media: str | None = None
    shader_id: str | None = None
    # video (media/video.py): codec, quality and soundtrack
    codec: str | None = None
    crf: float | None = None
    bitrate: int | None = None  # bits per second
    pix_fmt: str | None = None
    audio: str | None = None  # an audio file muxed as the soundtrack
    no_audio: bool = False
    # print quality (render/supersample.py, tiles.py, motion_blur.py)
    ssaa: int = 1
    ssaa_filter: str = supersample.DEFAULT_FILTER
    tile: tuple[int, int] | None = None
    motion_blur: int = 1
    shutter: float = 0.5
    #: write the simulation's state (every buffer) here after the last frame
    save_state: str | None = None
    #: continue from these saved states: one run starts from the latest at or before its first
    #: frame; a farm also starts a segment at each later one
    resume_state: tuple[str, ...] = ()
    #: with ``save_state`` a pattern (``state-%06d.npz``): also write a state every this many
    #: frames, numbered by the frame it continues at (render/checkpoints.py)
    state_every: int | None = None
    #: a running Dask scheduler to send the frames to (``tcp://host:8786``)
    cluster: str | None = None
    #: start a local Dask cluster of this many worker processes
    workers: int | None = None
    #: frames per farm task (default: about four tasks per worker, at most 16 frames each; for
    #: a sequence on one local worker, chunks of up to 256 MiB of pixels: farm/gather.chunk_for)
    chunk: int | None = None

    @property
    def farmed(self) -> bool:
        return self.cluster is not None or self.workers is not None


@dataclass(frozen=True)
class ResolvedJob:
    shader: Shader
    spec: output.OutputSpec
    size: tuple[int, int]
    #: every frame to draw (with history for buffers) and which of them are output, held
    #: compactly: a history of any length is its span and the frames asked for
    run: FrameRun
    fps: float
    duration: float = 0.0  # audio only
    video: VideoPlan | None = None
    #: the state the buffers start from (``--resume-state``), and every state given, by frame
    resume: SimState | None = None
    states: tuple[SimState, ...] = ()
    #: iTime of the first frame output (before motion blur's sub-frames): where a video's sound
    #: starts, whether the frames came from --start, --frames A:B or --shard
    start: float = 0.0

    @property
    def outputs(self) -> list[FrameInputs]:
        """The frames that are output, in order (those drawn less those drawn for history)."""
        return list(self.run.sent)


def _check_options(job: RenderJob) -> None:
    """Every number of the job finite and in range (UsageError, exit 2), before anything is
    loaded."""
    for name, value, kw in (
            ("--time", job.time, {}), ("--start", job.start, {}),
            ("--fps", job.fps, {"minimum": MIN_FPS, "maximum": MAX_FPS}),
            ("--duration", job.duration, {"open_min": True}),
            ("--timeout", job.timeout, {"open_min": True, "maximum": MAX_TIMEOUT}),
            ("--compile-timeout", job.compile_timeout, {"open_min": True,
                                                        "maximum": MAX_TIMEOUT}),
            ("--read-timeout", job.read_timeout, {"open_min": True, "maximum": MAX_TIMEOUT})):
        if value is not None:
            check_number(name, value, **kw)
    if job.frame is not None and not 0 <= job.frame <= MAX_IFRAME:
        raise UsageError(f"--frame must be from 0 to {MAX_IFRAME} (iFrame is a 32-bit int), "
                         f"got {job.frame}")
    if job.frames is not None and not 1 <= job.frames <= MAX_FRAMES:
        raise UsageError(f"--frames must be from 1 to {MAX_FRAMES}, got {job.frames}")
    if job.mouse is not None:
        try:
            mouse_uniform(job.mouse)
        except ValueError as e:
            raise UsageError(f"--mouse: {e}") from None


def resolve(job: RenderJob) -> ResolvedJob:
    """Fill in defaults (from the folder's chapter.toml, when it has one) and check the options
    fit."""
    _check_options(job)
    shader = job.shader if isinstance(job.shader, Shader) else load_shader(job.shader)
    chapter = shader.chapter  # however the folder was named: number, slug or path
    animated_stdout = job.output == "-" and (job.duration is not None or job.frames is not None
                                             or job.frame_range is not None)
    spec = output.parse_output(job.output, animated=animated_stdout)
    _check_video_options(job, spec)
    if spec.kind == "wav":
        if (job.frames is not None or job.frame_range is not None or job.time is not None
                or job.start is not None
                or job.frame is not None or job.shard is not None or job.save_state
                or job.state_every is not None or job.resume_state or job.farmed):
            raise UsageError("a .wav output takes --duration (seconds of sound from 0 s), not "
                             "--time/--start/--frame/--frames/--shard/--save-state/--resume-state/"
                             "--cluster/--workers")
        if job.ssaa != 1 or job.tile is not None or job.motion_blur != 1:
            raise UsageError("--ssaa, --tile and --motion-blur are for pictures, not .wav")
        if "Sound" not in shader.passes:
            raise InputError("has no Sound pass (sound.glsl), so there is no sound to write",
                             path=shader.path)
        duration = job.duration or sound.DEFAULT_DURATION
        check_number("--duration", duration, open_min=True, maximum=MAX_WAV_DURATION)
        if sound.blocks_for(duration)[1] < 1:
            raise UsageError(f"--duration {duration:g} s is less than one sample at "
                             f"{SAMPLE_RATE} Hz")
        return ResolvedJob(shader, spec, (0, 0), FrameRun(()), 0.0, duration)
    if "Image" not in shader.passes:
        raise InputError("has no Image pass (image.glsl), so there is no picture to write; "
                         "render its Sound pass to a .wav", path=shader.path)
    multi = spec.multi_frame or animated_stdout
    size = job.size or (chapter.size if chapter else None) or DEFAULT_SIZE
    extra = {"mouse": job.mouse or (0.0, 0.0, 0.0, 0.0), "date": job.date or DEFAULT_DATE}
    if multi:
        if job.time is not None or job.frame is not None:
            raise UsageError("--time/--frame choose a still; for an animation use --start and "
                             "--duration or --frames")
        gif = chapter.gif if chapter else {}
        # a chapter's GIF rate is chosen for GIF sizes; a video plays at DEFAULT_VIDEO_FPS
        fps = job.fps or (DEFAULT_VIDEO_FPS if spec.kind == "video"
                          else float(gif.get("fps", DEFAULT_GIF_FPS)))
        if spec.kind == "gif" and fps > MAX_GIF_FPS:
            raise UsageError(f"--fps {fps:g} is too fast for a GIF: its delays are whole "
                             "centiseconds and browsers play delays under 20 ms at 100 ms; use "
                             f"--fps {MAX_GIF_FPS:g} or less, or a PNG sequence")
        if spec.kind == "gif" and fps < MIN_GIF_FPS:
            raise UsageError(f"--fps {fps:g} is too slow for a GIF: a GIF shows one frame for "
                             f"at most 655.35 s; use --fps {MIN_GIF_FPS_SHOWN:g} or more")
        if job.frame_range is not None:
            if job.start is not None or job.duration is not None or job.frames is not None:
                raise UsageError("--frames A:B names global frames (iFrame n, iTime n/fps); "
                                 "give it without --start and --duration")
            first, stop = job.frame_range
            count = stop - first
        elif job.frames is not None:
            count = job.frames
        else:
            seconds = check_number("--duration", job.duration or float(
                gif.get("duration", DEFAULT_DURATION)), open_min=True)
            if seconds * fps >= MAX_FRAMES + 0.5:
                raise UsageError(f"{seconds:g} s at {fps:g} fps is {count_text(seconds * fps)} "
                                 "frames; "
                                 f"an animation has at most {MAX_FRAMES}")
            count = frame_count(seconds, fps)
        if count > MAX_FRAMES:
            raise UsageError(f"{count} frames is too many (at most {MAX_FRAMES})")
        if job.frame_range is not None:
            check_iframe(stop - 1, f"--frames {first}:{stop}")
            frames = frame_span(first, stop, fps=fps, **extra)
        else:
            start = job.start or 0.0
            what = f"--start {start:g} at {fps:g} fps"
            check_iframe(check_iframe(start * fps, what) + count - 1, what)
            frames = timeline(start=start, count=count, fps=fps, **extra)
        if job.shard is not None:
            k, n = job.shard
            lo, hi = shard_bounds(len(frames), k, n)
            if lo == hi:
                raise UsageError(f"--shard {k}/{n} is empty: {len(frames)} frames make at most "
                                 f"{len(frames)} shards")
            frames = frames[lo:hi]
    else:
        if (job.duration is not None or job.frames is not None or job.start is not None
                or job.frame_range is not None or job.shard is not None):
            raise UsageError(f"{job.output!r} is a still image; --start/--duration/--frames/"
                             "--shard are for .gif, video, frame sequences and raw streams")
        fps = job.fps or DEFAULT_FPS
        t = job.time
        if t is None and job.frame is None:
            t = (chapter.still_time if chapter else None) or 0.0
        if t is not None:
            check_iframe(t * fps, f"--time {t:g} at {fps:g} fps")
        frames = [single_frame(time=t, frame=job.frame, fps=fps, **extra)]
    last = max(f.time for f in frames)
    date = job.date or DEFAULT_DATE
    try:
        date + dt.timedelta(seconds=last)
    except OverflowError:
        raise UsageError(f"--date {date.isoformat()} plus iTime {last:g} s is past the year "
                         "9999 (iDate advances with iTime)") from None
    _check_quality(job, spec, shader, size)
    video = None
    if spec.kind == "video":
        from shadertoy_cli.media.video import plan_video

        video = plan_video(spec.ext, size, fps, codec=job.codec, crf=job.crf,
                           bitrate=job.bitrate, pix_fmt=job.pix_fmt)
        if "Sound" in shader.passes and not job.no_audio and job.audio is None:
            # the Sound pass is drawn from its sample 0 to the video's end, and held whole
            end = frames[0].time + len(frames) / fps
            if end > MAX_WAV_DURATION:
                raise UsageError(f"the video's sound track is its Sound pass drawn from 0 s to "
                                 f"{end:g} s, over the {MAX_WAV_DURATION:g} s a Sound pass may "
                                 "give; add --no-audio, or --audio FILE")
    # buffers carry state: simulate every frame from 0 (or from a saved state) so feedback
    # reaches the site's state
    # the buffers (and so a state) are at the size drawn: --ssaa N draws N times each side
    states, resume = _states(job, shader, (size[0] * job.ssaa, size[1] * job.ssaa), fps, frames)
    check_history(shader, frames, needs_history(shader), resume.frame if resume else 0)
    run = plan_run(shader, frames, resume.frame if resume else 0)
    if job.motion_blur > 1 and len(run) * job.motion_blur > MAX_FRAMES:
        raise UsageError(f"--motion-blur {job.motion_blur} draws {job.motion_blur} sub-frames "
                         f"for each of {len(run)} frames, {len(run) * job.motion_blur} in all; "
                         f"one render draws at most {MAX_FRAMES} (give fewer frames or "
                         "sub-frames)")
    if job.motion_blur > 1:  # Image-only (checked): each frame becomes its sub-frames
        run = FrameRun.listed(motion_blur.subframes(frames, job.motion_blur, job.shutter),
                              script=run.script)
    return ResolvedJob(shader, spec, size, run, fps, video=video, resume=resume, states=states,
                       start=frames[0].time if frames else 0.0)


def _check_video_options(job: RenderJob, spec: output.OutputSpec) -> None:
    given = [name for name, value in (("--codec", job.codec), ("--crf", job.crf),
                                      ("--bitrate", job.bitrate), ("--pix-fmt", job.pix_fmt),
                                      ("--audio", job.audio), ("--no-audio", job.no_audio or None))
             if value is not None]
    if given and spec.kind != "video":
        raise UsageError(f"{', '.join(given)}: for video outputs only "
                         f"({', '.join(sorted(output.VIDEO_EXTENSIONS))})")
    if job.audio is not None and job.no_audio:
        raise UsageError("give --audio FILE or --no-audio, not both")


def _check_quality(job: RenderJob, spec: output.OutputSpec, shader: Shader,
                   size: tuple[int, int]) -> None:
    """--ssaa, --tile and --motion-blur: whether they fit this output and shader."""
    supersample.check(job.ssaa, job.ssaa_filter)
    motion_blur.check(shader, job.motion_blur, job.shutter)
    big = (size[0] * job.ssaa, size[1] * job.ssaa)
    if job.tile is not None:
        if spec.kind != "still":
            raise UsageError("--tile renders one still in tiles, written as it goes: give -o "
                             f"a {', '.join(sorted(output.STILL_EXTENSIONS))} file")
        tiles.check_tiling(shader, size, job.tile, job.ssaa, job.ssaa_filter)
    elif max(big) > MAX_SIZE:
        drawn = f"{big[0]}x{big[1]}" + (f" ({size[0]}x{size[1]} at --ssaa {job.ssaa})"
                                         if job.ssaa > 1 else "")
        raise UsageError(f"{drawn} is more than GL draws at once ({MAX_SIZE} each side); add "
                         "--tile 4096x4096 to draw a still in tiles")


def _states(job: RenderJob, shader: Shader, size: tuple[int, int], fps: float,
            frames: list[FrameInputs]) -> tuple[tuple[SimState, ...], SimState | None]:
    """The states given with --resume-state (checked against this render), and the one the
    buffers start from: the latest at or before the first frame."""
    checkpoints.check_options(job.state_every, job.save_state, farmed=job.farmed,
                              tiled=job.tile is not None)
    if not (job.resume_state or job.save_state):
        return (), None
    if not needs_history(shader):
        raise no_state_error(shader, "--resume-state" if job.resume_state else
                             "--state-every" if job.state_every else "--save-state")
    if len(job.resume_state) > 1 and not job.farmed:
        raise UsageError("several --resume-state files start segments side by side on a farm; "
                         "give one, or --cluster/--workers")
    first = min(f.frame for f in frames)
    states = sorted((load_state(p) for p in job.resume_state), key=lambda st: st.frame)
    for st in states:
        check_resumable(st, shader, size, fps, max(first, st.frame), zero_init=job.zero_init)
    before = [st for st in states if st.frame <= first]
    if states and not before and not job.farmed:  # a farm starts from frame 0 up to the first
        check_resumable(states[0], shader, size, fps, first, zero_init=job.zero_init)
    return tuple(states), (before[-1] if before else None)


def check_not_an_input(job: RenderJob, r: ResolvedJob) -> None:
    """Refuse an output that would overwrite one of the render's own inputs (``-o s.png``
    where s.png is the shader, a texture it reads, or the --stand-in image), also where the
    output reaches it through a symlink (outputs are written through links); and a
    --save-state file that is one of them, or the output itself."""
    spec = r.spec
    inputs = input_files(r.shader) + ([job.stand_in] if job.stand_in else [])
    real = {os.path.realpath(p): p for p in inputs if os.path.exists(p)}
    outputs: list[tuple[str, str]] = []  # (the name given, the file writing it replaces)
    if spec.kind == "sequence":
        head, name = os.path.split(spec.target)
        folder = os.path.realpath(head or ".")
        rx = files.pattern_regex(name)
        clash = next((p for rp, p in real.items() if os.path.dirname(rp) == folder
                      and re.fullmatch(rx, os.path.basename(rp))), None)
        if clash is None:  # a frame's name that is a symlink to an input
            for entry in _scandir(folder):
                if entry.is_symlink() and re.fullmatch(rx, entry.name):
                    clash = real.get(os.path.realpath(entry.path))
                    if clash is not None:
                        break
        if clash is not None:
            raise UsageError(f"-o {spec.target} would overwrite {clash}, which this render "
                             "reads; choose another output")
    elif spec.kind != "stdout":
        outputs.append(("-o", spec.target))
    if job.save_state:
        outputs.append(("--save-state", job.save_state))
    for option, target in outputs:
        clash = real.get(os.path.realpath(target))
        if clash is not None:
            raise UsageError(f"{option} {target} would overwrite {clash}, which this render "
                             "reads; choose another output")
    if len(outputs) == 2 and os.path.realpath(outputs[0][1]) == os.path.realpath(outputs[1][1]):
        raise UsageError(f"-o {spec.target} and --save-state {job.save_state} are the same "
                         "file; choose another for one of them")


#: square tiles tried, largest first, when a still is over the memory cap
_TILES_TRIED = (4096, 2048, 1024, 512, 256)


def check_output_memory(job: RenderJob, r: ResolvedJob) -> None:
    """Refuse, before anything is drawn, an output that would need more memory than
    :func:`~shadertoy_cli.render.limits.max_output_bytes` (UsageError, exit 2); for a still,
    name the largest --tile that fits."""
    spec = r.spec
    if spec.kind == "wav":  # sound blocks: bounded by the WAV's own duration limit
        return
    cap = max_output_bytes()
    (w, h), n = r.size, job.ssaa
    m = supersample.margin(n, job.ssaa_filter)

    def need(tile: tuple[int, int] | None) -> int:
        drawn = None if tile is None else (min(tile[0] * n + 2 * m, w * n),
                                           min(tile[1] * n + 2 * m, h * n))
        return output_memory(spec.kind, spec.wants_float, r.size, ssaa=n,
                             motion_blur=job.motion_blur, drawn=drawn)

    needed = need(job.tile)
    if needed <= cap:
        return
    what = {"still": "still", "stdout": "stream", "sequence": "sequence", "gif": "GIF",
            "video": "video"}.get(spec.kind, "output")
    ext = f"{spec.ext} " if spec.ext and spec.kind in ("still", "sequence") else ""
    quality = "".join(f" at {o} {v}" for o, v in (("--ssaa", n), ("--motion-blur",
                      job.motion_blur)) if v > 1)
    tiled = f" in {job.tile[0]}x{job.tile[1]} tiles" if job.tile else ""
    message = (f"this {w}x{h} {ext}{what}{quality}{tiled} needs about {approx_bytes(needed)} of "
               f"memory to draw and write, over the {approx_bytes(cap)} cap "
               f"(${MAX_OUTPUT_ENV})")
    if spec.kind == "still":
        fits = [t for t in _TILES_TRIED if t < max(w, h) and t * n + 2 * m <= MAX_SIZE
                and (job.tile is None or t * t < job.tile[0] * job.tile[1])
                and need((t, t)) <= cap]
        if fits:
            t = fits[0]
            raise UsageError(f"{message}: --tile {t}x{t} draws it in pieces and streams its "
                             f"rows in about {approx_bytes(need((t, t)))}; or raise the cap")
        raise UsageError(f"{message}: make it smaller (--size) or raise the cap")
    raise UsageError(f"{message}: make it smaller (--size) or raise the cap")


def _scandir(folder: str) -> list[os.DirEntry[str]]:
    try:
        with os.scandir(folder) as it:
            return list(it)
    except OSError:
        return []
