from __future__ import annotations

import textwrap

import pytest

from shadertoy_cli.shader import Shader


def _have_glslang() -> bool:
    from shadertoy_cli.lint import glslang

    try:
        glslang.find_validator()
    except glslang.ValidatorUnavailable:
        return False
    return True


#: For modules that run glslangValidator: the one lint finds (apt's, the glslang extra's, ...).
requires_glslang = pytest.mark.skipif(not _have_glslang(), reason="no glslangValidator found "
                                      "(apt-get install glslang-tools, or the glslang extra)")


@pytest.fixture
def shader_file(tmp_path):
    """Write GLSL to a file in tmp_path and return its path."""

    def make(code: str, name: str = "shader.glsl"):
        p = tmp_path / name
        p.write_text(textwrap.dedent(code).lstrip("\n"), encoding="utf-8")
        return p

    return make


def image(body: str, path: str = "test.glsl") -> Shader:
    """An Image-only shader whose mainImage body is ``body`` (fragColor as c, fragCoord as f)."""
    return Shader.from_code(
        "void mainImage(out vec4 c, in vec2 f)\n{\n" + textwrap.dedent(body) + "\n}\n", path)


# one headless Chromium for the whole session (the preview and `lint --engine browser` tests)
from browser_fixtures import chromium  # noqa: E402,F401
