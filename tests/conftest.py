from __future__ import annotations

import textwrap

import pytest

from shadertoy_cli.shader import Shader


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
