"""errors.py: one format for every message, the place carried as data (and kept when pickled),
and no raise site in the package that formats ``path: error:`` by hand."""

from __future__ import annotations

import ast
import pickle
from pathlib import Path

import pytest

import shadertoy_cli
from shadertoy_cli.errors import (CompileError, Diagnostic, InputError, OutputError,
                                  ShadertoyError, UsageError, format_message)
from shadertoy_cli.golden.check import NothingWritten
from shadertoy_cli.golden.manifest import ManifestError
from shadertoy_cli.lint.glslang import ValidatorUnavailable

PACKAGE = Path(shadertoy_cli.__file__).parent

# Modules allowed to format "error:" by hand: none (every place is passed as data).
ALLOWED: set[str] = set()


@pytest.mark.parametrize("kwargs, text", [
    ({}, "error: cannot read"),
    ({"path": "a.glsl"}, "a.glsl: error: cannot read"),
    ({"path": Path("d") / "a.glsl", "line": 3}, f"{Path('d') / 'a.glsl'}:3: error: cannot read"),
    ({"path": "a.glsl", "line": 3, "column": 5}, "a.glsl:3:5: error: cannot read"),
    ({"path": "a.glsl", "column": 5}, "a.glsl: error: cannot read"),  # a column needs a line
    ({"line": 3}, "error: cannot read"),  # nor is a line a place without its file
    ({"path": "a.glsl", "line": 1, "detail": "    c = oops;"},
     "a.glsl:1: error: cannot read\n    c = oops;"),
])
def test_format_with_and_without_place(kwargs, text):
    err = InputError("cannot read", **kwargs)
    assert str(err) == text
    assert err.message == "cannot read"
    assert err.path == (None if "path" not in kwargs else str(kwargs["path"]))


def test_format_message_other_severities():
    assert format_message("bound as a still", "x.json", severity="note") == (
        "x.json: note: bound as a still")
    assert format_message("unused", "a.glsl", 2, 7, "warning") == "a.glsl:2:7: warning: unused"


def test_exit_codes():
    assert UsageError("x").exit_code == 2
    assert InputError("x").exit_code == OutputError("x").exit_code == 1


@pytest.mark.parametrize("err", [
    InputError("invalid UTF-8 (byte 0xff)", path="a.glsl", line=2, column=9),
    UsageError("no such manifest, folder or chapter", path="nope"),
    OutputError("cannot write: is a directory", path=Path("out.png")),
    ManifestError("[golden]: size must be [w, h]", path="golden.toml", line=4),
    ValidatorUnavailable("cannot find glslangValidator on PATH"),
    ShadertoyError("no chapters found", detail="(looked in chapters/)"),
])
def test_pickling_keeps_class_and_place(err):
    back = pickle.loads(pickle.dumps(err))
    assert type(back) is type(err)
    assert (back.message, back.path, back.line, back.column, back.detail) == (
        err.message, err.path, err.line, err.column, err.detail)
    assert str(back) == str(err)
    assert back.exit_code == err.exit_code


def test_nothing_written_lists_each_case_then_says_so():
    err = NothingWritten([("sphere", InputError("empty shader file", path="s.glsl")),
                          ("cube", ShadertoyError("no chapters found"))])
    assert str(err) == ("sphere: s.glsl: error: empty shader file\n"
                        "cube: error: no chapters found\n"
                        "error: nothing was written")
    back = pickle.loads(pickle.dumps(err))
    assert type(back) is NothingWritten and str(back) == str(err)


def _compile_error() -> CompileError:
    return CompileError([
        Diagnostic("a.glsl", 4, None, "warning", "unused variable", source_line="float x;"),
        Diagnostic("a.glsl", 7, 12, "error", "'oops' : undeclared identifier",
                   source_line="  c = vec4(oops);\n"),
        Diagnostic("b.glsl", 2, 1, "error", "remove this main()", "ST005"),
    ])


def test_compile_error_formats_its_errors_with_their_lines():
    err = _compile_error()
    assert str(err) == ("a.glsl:7:12: error: 'oops' : undeclared identifier\n"
                        "      c = vec4(oops);\n"
                        "b.glsl:2:1: error: remove this main() [ST005]")
    # the place is the first error's (warnings are shown only when there is no error)
    assert (err.path, err.line, err.column) == ("a.glsl", 7, 12)
    assert err.message == "'oops' : undeclared identifier"
    warn = CompileError([Diagnostic("a.glsl", 4, None, "warning", "unused variable")])
    assert str(warn) == "a.glsl:4: warning: unused variable"


def test_compile_error_pickles_with_its_diagnostics():
    err = _compile_error()
    back = pickle.loads(pickle.dumps(err))
    assert type(back) is CompileError
    assert back.diagnostics == err.diagnostics
    assert str(back) == str(err)


def test_diagnostic_from_error_reads_the_place():
    d = Diagnostic.from_error(InputError("invalid JSON: Expecting value", path="x.json", line=3,
                                         column=14))
    assert d == Diagnostic("x.json", 3, 14, "error", "invalid JSON: Expecting value")
    assert d.format() == "x.json:3:14: error: invalid JSON: Expecting value"
    d = Diagnostic.from_error(ShadertoyError("no chapters found", detail="hint"))
    assert (d.path, d.line, d.message) == ("<input>", None, "no chapters found\nhint")


# --- no raise site formats "path: error:" by hand -------------------------------------------

def _error_classes(trees: dict[str, ast.Module]) -> set[str]:
    """ShadertoyError and every class in the package derived from it (by name)."""
    names = {"ShadertoyError"}
    while True:
        more = {node.name for tree in trees.values() for node in ast.walk(tree)
                if isinstance(node, ast.ClassDef) and node.name not in names
                and any(_name(b) in names for b in node.bases)}
        if not more:
            return names
        names |= more


def _name(node: ast.expr) -> str | None:
    if isinstance(node, ast.Name):
        return node.id
    if isinstance(node, ast.Attribute):  # errors.InputError
        return node.attr
    return None


def _literal_text(node: ast.expr) -> str | None:
    """The literal text of a str, an f-string (each ``{...}`` as ``{}``) or a ``+`` of them."""
    if isinstance(node, ast.Constant) and isinstance(node.value, str):
        return node.value
    if isinstance(node, ast.JoinedStr):
        return "".join(str(v.value) if isinstance(v, ast.Constant) else "{}"
                       for v in node.values)
    if isinstance(node, ast.BinOp) and isinstance(node.op, ast.Add):
        left, right = _literal_text(node.left), _literal_text(node.right)
        if left is not None or right is not None:
            return (left or "{}") + (right or "{}")
    return None


def _hand_formatted(text: str) -> bool:
    return ": error:" in text or any(line.startswith("error:") for line in text.split("\n"))


def hand_formatted_raises(trees: dict[str, ast.Module], classes: set[str]) -> list[str]:
    """``file:line: Class(...)`` for each construction of one of ``classes`` whose message
    formats ``path: error:`` or ``error:`` itself."""
    found = []
    for rel, tree in sorted(trees.items()):
        for node in ast.walk(tree):
            if not (isinstance(node, ast.Call) and _name(node.func) in classes and node.args):
                continue
            text = _literal_text(node.args[0])
            if text is not None and _hand_formatted(text):
                found.append(f"{rel}:{node.lineno}: {_name(node.func)}({text[:60]!r}...)")
    return found


def _package_trees() -> dict[str, ast.Module]:
    return {p.relative_to(PACKAGE).as_posix(): ast.parse(p.read_text(encoding="utf-8"), str(p))
            for p in PACKAGE.rglob("*.py")}


def test_the_scan_finds_hand_formatted_messages():
    src = ('from shadertoy_cli.errors import InputError\n'
           'class E(InputError): pass\n'
           'def f(p, e):\n'
           '    raise InputError(f"{p}: error: cannot read: {e}")\n'
           '    raise E("error: " + str(e))\n'
           '    raise errors.OutputError("\\n".join(e) + "\\nerror: nothing was written")\n'
           '    raise E(f"cannot read: {e}", path=p)\n'
           '    raise ValueError(f"{p}: error: not ours")\n')
    trees = {**_package_trees(), "x.py": ast.parse(src)}
    classes = _error_classes(trees)
    assert {"InputError", "ManifestError", "ValidatorUnavailable", "E"} <= classes
    assert "ValueError" not in classes
    found = hand_formatted_raises({"x.py": trees["x.py"]}, classes)
    assert [s.split(":")[1] for s in found] == ["4", "5", "6"]


def test_no_raise_site_formats_the_place_by_hand():
    trees = _package_trees()
    assert "errors.py" in trees and "shader.py" in trees
    found = [s for s in hand_formatted_raises(trees, _error_classes(trees))
             if s.split(":")[0] not in ALLOWED]
    assert not found, ("pass the message alone and the place as path=/line=/column= "
                       "(errors.py formats it):\n" + "\n".join(found))
