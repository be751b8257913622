"""Render progress (issue 12, messages): a bar on a terminal from the first moment; piped or in
CI a line every few seconds, and nothing for a render shorter than that. Time is a fake clock
here: no test waits."""

from __future__ import annotations

import io

from shadertoy_cli.cli.render import Progress


class Clock:
    def __init__(self) -> None:
        self.now = 100.0

    def __call__(self) -> float:
        return self.now


def test_piped_progress_is_a_line_every_five_seconds():
    out, clock = io.StringIO(), Clock()
    p = Progress(out, clock)
    p(0, 900)
    for done in range(1, 901):
        clock.now += 0.125  # 8 frames a second: 112.5 s in all
        p(done, 900)
    lines = out.getvalue().splitlines()
    assert lines[:2] == ["rendering: 40/900 frames (4%)", "rendering: 80/900 frames (8%)"]
    assert lines[-1] == "rendering: 880/900 frames (97%)"
    assert len(lines) == 22  # every 5 s, neither at the start nor at the end


def test_a_short_piped_render_prints_nothing():
    out, clock = io.StringIO(), Clock()
    p = Progress(out, clock)
    for done in range(0, 31):
        clock.now += 0.01
        p(done, 30)
    assert out.getvalue() == ""


class Tty(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_the_terminal_bar_shows_before_the_first_frame():
    out = Tty()
    p = Progress(out, Clock())
    p(0, 40)
    assert out.getvalue().endswith("rendering  [------------------------------------]    0%")
    for done in range(1, 41):
        p(done, 40)
    assert "rendering  [####################################]  100%" in out.getvalue()
