"""``shadertoy watch``: wait for saves of a shader's files, in bursts (debounced), and lint
before each render. The render itself is the caller's (the CLI runs ``shadertoy render``'s own
code with the same options), so what is written is what ``render`` writes, atomically."""

from __future__ import annotations

import threading
from collections.abc import Iterator

from shadertoy_cli.errors import Diagnostic
from shadertoy_cli.preview.files import Target

#: Milliseconds of quiet after a change before acting on it (editors save in bursts: a temp
#: file, a rename, a chmod).
DEBOUNCE_MS = 200


def changes(target: Target, *, debounce_ms: int = DEBOUNCE_MS,
            stop: threading.Event | None = None) -> Iterator[list[str]]:
    """Each burst of changes to the shader's files (its pass files, shadertoy.toml, or the lone
    .glsl), as the changed paths relative to its folder. Ends when ``stop`` is set; Ctrl-C
    raises KeyboardInterrupt."""
    from watchfiles import watch

    for batch in watch(target.folder, watch_filter=lambda _c, p: target.is_shader_file(p),
                       debounce=debounce_ms, step=20, stop_event=stop, recursive=False,
                       raise_interrupt=True):
        yield sorted({target.relative(p) for _c, p in batch})


def lint(spec: str) -> tuple[list[Diagnostic], int]:
    """``shadertoy lint``'s diagnostics of the shader, and how many are errors."""
    from shadertoy_cli.lint.engine import lint_paths

    result = lint_paths([spec])
    return result.diagnostics, result.errors
