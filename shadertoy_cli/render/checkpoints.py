"""States written along a render (``--save-state PATTERN --state-every N``): one run leaves the
segment states that later runs, or a farm, start from.

The run is cut into consecutive segments at the frames whose states are kept, and each segment
is one job of the render API that starts from the state the one before ended with
(:func:`shadertoy_cli.render.api.iter_frames` with ``resume`` and ``final_state``), exactly as
separate ``--resume-state`` runs would: a resumed segment is bit-identical to one run
(tests/test_state.py), so the frames are those of one uncut render. Each state is written, as
``--save-state`` writes one (atomically, :func:`~shadertoy_cli.render.state.save_state`), as
soon as its segment ends; a render that fails later keeps the states written before.
"""

from __future__ import annotations

from typing import Callable, Iterator, Sequence

import numpy as np

from shadertoy_cli.errors import UsageError
from shadertoy_cli.media import files, output
from shadertoy_cli.render.plan import FrameRun
from shadertoy_cli.render.state import SimState, save_state


def check_options(every: int | None, pattern: str | None, *, farmed: bool,
                  tiled: bool = False) -> None:
    """``--state-every N`` needs N >= 1 and ``--save-state`` with one integer field; a
    ``--save-state`` with a field needs ``--state-every`` (UsageError, exit 2)."""
    if every is None:
        if pattern is not None and output.is_pattern(pattern):
            raise UsageError(f"--save-state {pattern}: a file name with an integer field is "
                             "for a state every N frames; add --state-every N, or give a plain "
                             "file name")
        return
    if every < 1:
        raise UsageError(f"--state-every must be at least 1 (a state every N frames), got "
                         f"{every}")
    if pattern is None:
        raise UsageError("--state-every N writes a state every N frames to --save-state's "
                         "pattern: add --save-state state-%06d.npz")
    if not output.is_pattern(pattern):
        raise UsageError(f"--state-every needs --save-state with one integer field for the "
                         f"frame number, like state-%06d.npz; {pattern!r} has none")
    if tiled:
        raise UsageError("--state-every is for frames drawn whole, not --tile")
    if farmed:
        raise UsageError("--state-every is not split across a farm yet: write the states "
                         "without --cluster/--workers, then render the segments from them")


def state_frames(run: FrameRun, every: int) -> list[int]:
    """The frames a state is written at (the frame it continues at): every multiple of
    ``every`` after the first frame drawn (the simulation's start: frame 0 or the resumed
    state's) up to the end, and the end itself, as ``--save-state`` alone writes it."""
    start, last = run.first(), run.last()
    assert start is not None and last is not None
    first, end = start.frame, last.frame + 1
    at = list(range((first // every + 1) * every, end + 1, every))
    if not at or at[-1] != end:
        at.append(end)
    return at


def check_writable(pattern: str, at: Sequence[int]) -> None:
    """Fail before rendering when the states cannot be written (as sequences are checked)."""
    output.check_writable(output.sequence_path(pattern, at[0]))
    files.check_name(output.sequence_path(pattern, at[-1]))


def render_with_states(render: Callable[..., Iterator[np.ndarray]], run: FrameRun,
                       pattern: str, every: int, resume: SimState | None,
                       written: list[str]) -> Iterator[np.ndarray]:
    """The frames ``run`` sends back, drawn by ``render`` (``iter_frames`` with the job's
    shader, size and options bound) a segment at a time; after each segment its end state is
    written to ``pattern`` numbered by the frame it continues at, and the path appended to
    ``written``."""
    # a simulation draws every frame from its start (render.plan.plan_run: a history's span)
    assert run.span is not None
    first = run.span[0]
    state = resume
    lo = 0
    for frame in state_frames(run, every):
        hi = frame - first  # the frames drawn are consecutive from the span's first
        final: list[SimState] = []
        yield from render(run.part(lo, hi), resume=state, final_state=final)
        state = final[0]
        assert state.frame == frame, (state.frame, frame)
        path = output.sequence_path(pattern, frame)
        save_state(path, state)
        written.append(path)
        lo = hi
