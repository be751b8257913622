"""The limits of a render's outputs and waits, in one place (imported by the CLI's help
without the renderer). docs/cli.md and the README list them."""

from __future__ import annotations

import math

#: GIF delays are whole centiseconds, and browsers play a delay under 20 ms at 100 ms
MAX_GIF_FPS = 50.0
#: a GIF delay is a 16-bit count of centiseconds: one frame shows for at most 655.35 s, so a
#: GIF runs at 100 / 65535 fps or more (0.0016, rounded up, in messages)
MIN_GIF_FPS = 100.0 / 65535
MIN_GIF_FPS_SHOWN = math.ceil(MIN_GIF_FPS * 1e4) / 1e4
#: the longest WAV written, in seconds (16-bit stereo at 44.1 kHz: 635 MB; a WAV file cannot
#: pass 4 GiB at all)
MAX_WAV_DURATION = 3600.0
#: the longest the GL work of one frame, or the compile, may be allowed to take, in seconds
MAX_TIMEOUT = 86400.0
