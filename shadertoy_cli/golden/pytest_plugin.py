"""pytest plugin (entry point ``pytest11``): golden-frame checks in a shader project's own tests.

    def test_sphere(golden):
        golden.check("shaders/sphere.glsl", times=[0.5, 2.0], size=(160, 90))

References live in ``golden/`` beside the test file, named ``<test name>_t0.5.png``; a failure
writes expected / actual / diff / triptych PNGs under ``--golden-results`` (default
``golden-results``) and fails with the same one-line messages as ``shadertoy golden check``.
``pytest --update-goldens`` writes the references instead of comparing (see docs/golden.md).
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any, Sequence

import pytest

from shadertoy_cli.golden import compare

from shadertoy_cli.golden import manifest as golden_manifest
from shadertoy_cli.golden import check as core
from shadertoy_cli.frame import DEFAULT_FPS, mouse_uniform
from shadertoy_cli.errors import ShadertoyError
from shadertoy_cli.shader import locate


def pytest_addoption(parser: Any) -> None:
    group = parser.getgroup("shadertoy")
    group.addoption("--update-goldens", action="store_true", default=False,
                    help="Write golden reference frames instead of comparing with them.")
    group.addoption("--golden-results", default=core.DEFAULT_RESULTS, metavar="DIR",
                    help="Where failing golden checks write their pictures "
                         f"(default: {core.DEFAULT_RESULTS}, relative to the rootdir).")


class GoldenFixture:
    """What the ``golden`` fixture gives a test: ``check()`` renders and compares frames."""

    def __init__(self, request: Any):
        self._request = request
        self._base = Path(str(request.node.path)).parent
        self._update = bool(request.config.getoption("update_goldens"))
        results = Path(request.config.getoption("golden_results"))
        self._results = results if results.is_absolute() else request.config.rootpath / results
        self._calls = 0

    def case(self, shader: str | Path, *, name: str | None = None, time: float | None = None,
             frame: int | None = None, times: Sequence[float] = (),
             frames: Sequence[int] = (), fps: float = DEFAULT_FPS,
             size: tuple[int, int] = golden_manifest.DEFAULT_SIZE,
             mouse: Sequence[float] | None = None, references: str | Path | None = None,
             **tolerance: Any) -> core.Case:
        """The :class:`core.Case` that :meth:`check` runs (same arguments)."""
        unknown = set(tolerance) - set(compare.TOLERANCE_KEYS)
        if unknown:
            raise TypeError(f"golden.check() got unknown tolerance {sorted(unknown)} "
                            f"(known: {', '.join(compare.TOLERANCE_KEYS)})")
        times = [*times, *([time] if time is not None else [])]
        frames = [*frames, *([frame] if frame is not None else [])]
        specs = [core.FrameSpec(time=float(t), fps=fps) for t in times]
        specs += [core.FrameSpec(frame=int(n), fps=fps) for n in frames]
        if not specs:
            specs = [core.FrameSpec(time=0.0, fps=fps)]
        if name is None:
            name = re.sub(r"[^A-Za-z0-9._-]+", "-", self._request.node.name).strip("-")
            self._calls += 1
            if self._calls > 1:
                name += f"-{self._calls}"
        spec = str(locate(shader, base=self._base))
        refs = Path(references) if references is not None else Path(golden_manifest.REFERENCE_DIR)
        m = mouse_uniform(mouse) if mouse is not None else (0.0, 0.0, 0.0, 0.0)
        tol = compare.Tolerance().updated(
            {k: (None if v is False else v) for k, v in tolerance.items()})
        return core.Case(name=name, shader=spec, size=(int(size[0]), int(size[1])),
                           frames=tuple(specs),
                           references=refs if refs.is_absolute() else self._base / refs,
                           mouse=m, tolerance=tol,
                           suite=name, update_hint="pytest --update-goldens")

    def check(self, shader: str | Path, **kwargs: Any) -> None:
        """Render ``shader`` (a path beside the test file, or a chapter) and compare each frame
        with its reference. Keywords: ``name``, ``time``/``times``, ``frame``/``frames``,
        ``fps``, ``size``, ``mouse``, ``references`` and the tolerance keys of a manifest."""
        try:
            case = self.case(shader, **kwargs)
            if self._update:
                core.update([case])
                return
            arrays = core.render_case(case)
        except ShadertoyError as e:
            pytest.fail(str(e), pytrace=False)
        failed = [core.check_frame(case, f, a, self._results)
                  for f, a in zip(case.frames, arrays)]
        failed = [r for r in failed if not r.passed]
        if failed:
            lines = []
            for r in failed:
                lines.append(r.message)
                lines += [f"    {kind}: {path}" for kind, path in r.images.items()]
            lines += core.renderer_notes([case], core.current_renderer())
            pytest.fail("\n".join(lines), pytrace=False)


@pytest.fixture
def golden(request: Any) -> GoldenFixture:
    """Golden-frame checks: ``golden.check(shader, times=[...], size=(w, h))``."""
    return GoldenFixture(request)
