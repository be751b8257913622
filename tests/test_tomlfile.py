"""The one TOML reader: every TOML file the tool reads reports a syntax error the same way, at
tomllib's line and column, carried as data on the error."""

from __future__ import annotations

import pytest

from shadertoy_cli.errors import InputError
from shadertoy_cli.golden.manifest import ManifestError, collect
from shadertoy_cli.shader import load_shader
from shadertoy_cli.tomlfile import read_toml

BROKEN = 'title = "x"\nsize = [64, 32\n'  # the array is never closed


def test_read_toml_keeps_text_and_finds_lines(tmp_path):
    p = tmp_path / "a.toml"
    p.write_text('top = 1\n[t]\nk = 2\n[[c]]\nn = "a"\n[[c]]\nn = "b"\n')
    toml = read_toml(p)
    assert toml.data == {"top": 1, "t": {"k": 2}, "c": [{"n": "a"}, {"n": "b"}]}
    assert toml.line_of(None, "top") == 1
    assert toml.line_of("t", "k") == 3
    assert (toml.line_of("c", "n", 0), toml.line_of("c", "n", 1), toml.line_of("c", None, 1)) == \
        (5, 7, 6)
    assert toml.line_of("t", "missing") == 2  # the table's header, when the key is not written
    assert toml.line_of(None, "missing") is None


@pytest.mark.parametrize("name", ["shadertoy.toml", "chapter.toml"])
def test_a_shader_folder_toml_syntax_error(tmp_path, name):
    (tmp_path / "image.glsl").write_text("void mainImage(out vec4 c, in vec2 f) { c = vec4(1); }\n")
    (tmp_path / name).write_text(BROKEN)
    with pytest.raises(InputError) as e:
        load_shader(tmp_path)
    err = e.value
    assert (err.path, err.line, err.column) == (str(tmp_path / name), 3, 1)
    assert err.message.startswith("TOML syntax: ")
    assert str(err) == f"{tmp_path / name}:3:1: error: {err.message}"


def test_a_golden_manifest_syntax_error_is_a_manifest_error(tmp_path):
    (tmp_path / "golden.toml").write_text(BROKEN)
    with pytest.raises(ManifestError) as e:
        collect([str(tmp_path)])
    assert (e.value.line, e.value.column, e.value.exit_code) == (3, 1, 2)


def test_unreadable_and_non_utf8(tmp_path):
    with pytest.raises(InputError) as e:
        read_toml(tmp_path / "none.toml")
    assert str(e.value) == (f"{tmp_path / 'none.toml'}: error: cannot read: No such file or "
                            "directory")
    (tmp_path / "bin.toml").write_bytes(b'title = "\xff"\n')
    with pytest.raises(InputError, match=r"bin\.toml: error: not a text file \(invalid UTF-8\)"):
        read_toml(tmp_path / "bin.toml")
