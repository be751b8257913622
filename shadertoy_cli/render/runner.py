"""Running a render job (:func:`run_render`, the core behind ``shadertoy render``): resolve
it (:mod:`shadertoy_cli.render.job`), draw its frames here or on a farm
(:mod:`shadertoy_cli.farm.gather`), and write its outputs, each atomically. It never imports
click, and reports progress through a callback.
"""

from __future__ import annotations

import functools
import os
from dataclasses import replace
from typing import TYPE_CHECKING, Any, BinaryIO, Callable, Iterable, Iterator, Sequence

import numpy as np

from shadertoy_cli import __version__
from shadertoy_cli.media import files, output, reading
from shadertoy_cli.media import wav as sound
from shadertoy_cli.errors import OutputError, ShadertoyError, UsageError
from shadertoy_cli.render import checkpoints, motion_blur, supersample, tiles
from shadertoy_cli.render.api import iter_frames, render_sound_blocks
from shadertoy_cli.render.job import (RenderJob, ResolvedJob, check_not_an_input,
                                      check_output_memory, resolve)
from shadertoy_cli.render.state import SimState, save_state

if TYPE_CHECKING:
    from shadertoy_cli.media.soundtrack import Soundtrack


def _stdout_write(stdout: BinaryIO, data: bytes | memoryview) -> None:
    try:
        stdout.write(data)
    except OSError as e:
        _silence_stdout(stdout)
        if isinstance(e, BrokenPipeError):
            raise OutputError("cannot write to standard output: the reader closed the pipe"
                              ) from None
        raise OutputError(f"cannot write to standard output: {e.strerror or e}") from None


def _silence_stdout(stdout: BinaryIO) -> None:
    """After a failed write to stdout, point it at /dev/null so that Python's own flush at exit
    does not fail a second time with a traceback."""
    try:
        fd = stdout.fileno()
        null = os.open(os.devnull, os.O_WRONLY)
        os.dup2(null, fd)
        os.close(null)
    except (OSError, ValueError, AttributeError):
        pass


def _isatty(stream: BinaryIO) -> bool:
    try:
        return stream.isatty()
    except (AttributeError, ValueError):
        return False


def run_render(job: RenderJob, *, progress: Callable[[int, int], None] | None = None,
               stdout: BinaryIO | None = None,
               note: Callable[[str], None] | None = None) -> list[str]:
    """Render ``job``; returns the paths written (empty for stdout). ``note`` receives what the
    user should know before a long render (how a farm splits it); ``progress(done, total)`` is
    called once with 0 before the first frame, then after each.

    The site's JSON is imported into a temporary folder for the time of the render."""
    if isinstance(job.shader, str) and job.shader.lower().endswith(".json"):
        from shadertoy_cli.site.json_shader import open_site_json  # only for JSON: 20 ms

        with open_site_json(job.shader, media_dir=job.media, shader_id=job.shader_id) as found:
            return run_render(replace(job, shader=found[0], media=None, shader_id=None),
                              progress=progress, stdout=stdout, note=note)
    if job.media is not None or job.shader_id is not None:
        raise UsageError("--media and --id are for the site's JSON (a SHADER ending in .json)")
    r = resolve(job)
    spec = r.spec
    if spec.kind == "stdout":
        assert stdout is not None
        if _isatty(stdout):
            raise UsageError("-o - would write binary image data to the terminal; redirect it "
                             "to a file (> out.png) or pipe it (| ffmpeg ...)")
    last = r.outputs[-1].frame if spec.kind == "sequence" and r.outputs else 0
    output.check_target(spec, last_index=max(last, 0))
    if job.save_state and job.state_every:
        checkpoints.check_writable(job.save_state,
                                   checkpoints.state_frames(r.run, job.state_every))
    elif job.save_state:
        output.check_writable(job.save_state)
    check_not_an_input(job, r)
    check_output_memory(job, r)
    for given, what in ((job.stand_in, "the --stand-in image"), (job.audio, "the --audio file")):
        if given is not None:
            reading.stat_regular(given, what)
    if not job.farmed:  # while the GL worker makes its context (warm_up)
        output.import_encoder(spec)
    if spec.kind == "stdout":
        return _render(job, r, progress, stdout, note)
    made = output.make_folders(spec.target)  # the lock sits beside the output
    try:
        with files.output_lock(spec.target):
            return _render(job, r, progress, stdout, note)
    finally:
        output.remove_empty(made)  # a render that wrote nothing leaves no folder behind


def _render(job: RenderJob, r: ResolvedJob, progress: Callable[[int, int], None] | None,
            stdout: BinaryIO | None, note: Callable[[str], None] | None) -> list[str]:
    spec = r.spec
    if spec.kind == "wav":
        nblocks, samples = sound.blocks_for(r.duration)
        sound.write_wav(spec.target, render_sound_blocks(r.shader, nblocks, timeout=job.timeout,
                                            compile_timeout=job.compile_timeout,
                                            read_timeout=job.read_timeout),
                        samples)
        return [spec.target]
    render_kw: dict[str, Any] = dict(zero_init=job.zero_init, timeout=job.timeout,
                                     compile_timeout=job.compile_timeout,
                                     read_timeout=job.read_timeout, stand_in=job.stand_in)
    final: list[SimState] | None = [] if job.save_state else None
    if job.tile is not None:
        from shadertoy_cli.media.scanlines import BandWriter

        with BandWriter(spec.target, *r.size) as band_writer:
            if job.farmed:  # a task per tile, gathered in order
                from shadertoy_cli.farm.gather import farm_tiles

                bands = tiles.plan_tiles(r.size, job.tile, job.ssaa, job.ssaa_filter)
                pieces = farm_tiles(job, r, bands, final_state=final)
                try:
                    tiles.write_bands(bands, r.size[0], pieces, band_writer.write, progress)
                finally:  # stopped early: the cluster closes now
                    pieces.close()
            else:
                tiles.render_tiled(r.shader, r.size, r.run, band_writer.write,
                                   tile=job.tile, ssaa=job.ssaa, filter_name=job.ssaa_filter,
                                   float_output=spec.wants_float, progress=progress,
                                   resume=r.resume, final_state=final, **render_kw)
        return _saved(job, [spec.target], final)
    states_written: list[str] = []
    sequence_writer: type[output.SequenceWriter] = output.SequenceWriter
    if job.farmed:  # --ssaa and --motion-blur are done on the workers
        from shadertoy_cli.farm.gather import EncodedSequenceWriter, farm_frames

        # a sequence's frames are encoded by the workers: the client only writes the files
        encode = spec.ext if spec.kind == "sequence" else None
        if spec.kind == "still":  # progress (0, 1) and (1, 1) from the writer, as here
            frames_iter: Iterator[Any] = farm_frames(job, r, final_state=final, note=note)
        else:  # the frames the workers have drawn, as they draw them, not those written
            frames_iter = farm_frames(job, r, final_state=final, note=note, encode=encode,
                                      progress=progress)
            progress = None
        sequence_writer = EncodedSequenceWriter
    else:
        big = (r.size[0] * job.ssaa, r.size[1] * job.ssaa)
        if job.state_every:  # a state every N frames: one job of the GL worker per segment
            assert job.save_state is not None
            final = None
            frames_iter = checkpoints.render_with_states(
                functools.partial(iter_frames, r.shader, big, float_output=spec.wants_float,
                                  **render_kw),
                r.run, job.save_state, job.state_every, r.resume, states_written)
        else:
            frames_iter = iter_frames(r.shader, big, r.run, float_output=spec.wants_float,
                                      resume=r.resume, final_state=final, **render_kw)
        frames_iter = motion_blur.average(frames_iter, job.motion_blur)
        frames_iter = supersample.downsample_frames(frames_iter, job.ssaa, job.ssaa_filter)
    try:
        written = _write_frames(job, r, frames_iter, progress, stdout, sequence_writer)
    finally:  # a generator stopped early closes now: a farm's cluster with it
        close = getattr(frames_iter, "close", None)
        if close is not None:
            close()
    return _saved(job, written, final, states_written)


def _saved(job: RenderJob, written: list[str], final: list[SimState] | None,
           states_written: Sequence[str] = ()) -> list[str]:
    """``written``, and the state file after it when --save-state asked for one (or the
    states --state-every wrote)."""
    if job.save_state and final:
        save_state(job.save_state, final[0])
        written.append(job.save_state)
    return written + list(states_written)


def _write_frames(job: RenderJob, r: ResolvedJob, frames_iter: Iterator[Any],
                  progress: Callable[[int, int], None] | None, stdout: BinaryIO | None,
                  sequence_writer: type[output.SequenceWriter] = output.SequenceWriter
                  ) -> list[str]:
    spec = r.spec
    total = r.run.outputs // job.motion_blur
    if progress:
        progress(0, total)
    written: list[str] = []
    if spec.kind in ("gif", "sequence", "video"):
        writer = _frame_writer(job, r, sequence_writer)
        with writer:  # each frame is encoded while the next is drawn
            for i, arr in enumerate(frames_iter, 1):
                writer.add(arr)
                if progress:
                    progress(i, total)
        written.extend(writer.written)
    elif spec.kind == "stdout":
        assert stdout is not None
        _to_stdout(stdout, spec, frames_iter, progress, total)
    else:
        arr = next(iter(frames_iter))
        for _ in frames_iter:
            pass
        if progress:
            progress(total, total)
        output.write_still(spec.target, arr)
        written.append(spec.target)
    return written


def _to_stdout(stdout: BinaryIO, spec: output.OutputSpec, frames: Iterable[np.ndarray],
               progress: Callable[[int, int], None] | None, total: int) -> None:
    """Frames to standard output: PNG files, or raw RGBA8; a full disk or a closed pipe is one
    line."""
    for i, arr in enumerate(frames, 1):
        if spec.ext == ".png":
            _stdout_write(stdout, output.png_bytes(arr))
        else:
            data = arr if arr.dtype == np.uint8 else output.to_rgba8(arr)
            _stdout_write(stdout, np.ascontiguousarray(data).tobytes())
        if progress:
            progress(i, total)
    try:
        stdout.flush()
    except OSError as e:
        _silence_stdout(stdout)
        raise OutputError(f"cannot write to standard output: {e.strerror or e}") from None


def _frame_writer(job: RenderJob, r: ResolvedJob,
                  sequence_writer: type[output.SequenceWriter] = output.SequenceWriter
                  ) -> output.FrameWriter:
    if r.spec.kind == "gif":
        return output.GifWriter(r.spec.target, r.fps)
    if r.spec.kind == "sequence":
        # numbered by global frame, so shards and ranges never overwrite each other
        return sequence_writer(r.spec.target, first=r.outputs[0].frame)
    from shadertoy_cli.media.video import VideoWriter

    assert r.video is not None
    return VideoWriter(r.spec.target, r.video, _soundtrack(job, r))


def _soundtrack(job: RenderJob, r: ResolvedJob) -> Soundtrack | None:
    """The video's audio: --audio FILE, else the Sound pass, as long as the video and from the
    sample that plays at its first frame, the first frame's iTime (drawn before the frames: one
    GL worker)."""
    from shadertoy_cli.media import soundtrack

    assert r.video is not None
    count = r.run.outputs // job.motion_blur
    start = r.start
    if job.no_audio:
        return None
    if job.audio is not None:
        return soundtrack.file_track(job.audio, start, float(count / r.video.rate))
    if "Sound" not in r.shader.passes:
        return None
    rate = sound.SAMPLE_RATE
    first = round(start * rate)
    return soundtrack.sound_pass_track(
        lambda n: render_sound_blocks(r.shader, n, timeout=job.timeout,
                                      compile_timeout=job.compile_timeout,
                                      read_timeout=job.read_timeout), first,
        r.video.samples_at(count, rate), rate)


def environment_info() -> dict[str, str]:
    """Versions of everything a render depends on, for bug reports."""
    from shadertoy_cli.render.api import gl_info

    info: dict[str, str] = {"shadertoy-cli": __version__}
    try:
        gl = gl_info()
        info.update({"GL vendor": gl["GL_VENDOR"], "GL renderer": gl["GL_RENDERER"],
                     "GL version": gl["GL_VERSION"]})
    except Exception as e:  # report, do not fail: info is what you run when things are broken
        info["GL"] = f"unavailable: {str(e).splitlines()[0]}"
    from shadertoy_cli.lint import glslang

    try:  # the one lint would use, and where it was found
        info["glslangValidator"] = glslang.find_validator().describe()
    except ShadertoyError as e:
        info["glslangValidator"] = f"unavailable: {e.message}"
    try:
        import OpenImageIO as oiio

        info["OpenImageIO"] = oiio.__version__
    except ImportError:
        info["OpenImageIO"] = "not installed"
    from importlib.metadata import version

    info["moderngl"] = version("moderngl")
    info["numpy"] = version("numpy")

    info["Pillow"] = version("pillow")
    return info
