"""`shadertoy lint --engine browser`: the verdicts of headless Chromium's WebGL2 (ANGLE)."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import pytest
from click.testing import CliRunner

from shadertoy_cli.cli import cli
from shadertoy_cli.lint.browser import BrowserCompiler, lint_paths_browser

ROOT = Path(__file__).resolve().parents[1]
CORPUS = ROOT / "tests" / "lint_corpus"


@pytest.fixture(scope="module")
def compare(chromium):
    """tools/webgl/compare.py (`make webgl-check`), its lint part compiling in this session's
    browser: the verdicts it would report, for the lint corpus alone."""
    sys.path.insert(0, str(ROOT / "tools" / "webgl"))
    try:
        import compare as mod
    finally:
        sys.path.remove(str(ROOT / "tools" / "webgl"))
    return mod


def test_agrees_with_webgl_check_on_the_lint_corpus(chromium, compare, monkeypatch):
    entries = sorted(p for g in ("good", "broken") for p in (CORPUS / g).iterdir()
                     if p.suffix == ".glsl" or p.is_dir())
    monkeypatch.setattr(compare, "corpus_entries", lambda: entries)
    compiler = BrowserCompiler(chromium)

    class Page:  # webgl-check's WebGL.compile_only, answered by the same browser
        def compile_only(self, fragment: str):
            return compiler.compile([fragment])[0]

    verdicts = {v.name: v for v in compare.part_lint(Page())}
    compiler.close()
    monkeypatch.chdir(ROOT)
    result = lint_paths_browser([str(e.relative_to(ROOT)) for e in entries], chromium=chromium)
    ours: dict[str, list[tuple[str, int | None]]] = {name: [] for name in verdicts}
    for d in result.diagnostics:
        if d.severity != "error":
            continue
        entry = next(n for n in verdicts if d.path == n or d.path.startswith(n + "/"))
        ours[entry].append((d.path, d.line))
    assert len(verdicts) == len(entries) >= 30
    for name, v in verdicts.items():
        assert (not ours[name]) == v.webgl_ok, name
        if ours[name]:
            assert ours[name][0] == v.webgl_errors[0][:2], name
    assert sum(not v.webgl_ok for v in verdicts.values()) >= 20  # the broken half fails


def test_messages_are_the_browsers_at_the_users_lines_in_every_format(chromium, monkeypatch):
    f = "tests/lint_corpus/broken/ch02_undeclared.glsl"
    monkeypatch.chdir(ROOT)
    monkeypatch.setattr("shadertoy_cli.lint.browser.Chromium",
                        lambda exe: _Shared(chromium))
    run = lambda fmt: CliRunner().invoke(cli, ["lint", "--engine", "browser", "--format",  # noqa: E731
                                              fmt, f])
    gcc = run("gcc")
    assert gcc.exit_code == 1
    assert gcc.stdout.splitlines()[0] == f"{f}:82:27: error: 'MAX_DISTANCE' : undeclared identifier"
    (d,) = json.loads(run("json").stdout)
    assert (d["path"], d["line"], d["column"], d["code"]) == (f, 82, 27, None)
    sarif = json.loads(run("sarif").stdout)
    res = sarif["runs"][0]["results"][0]
    assert res["ruleId"] == "webgl2" and res["message"]["text"] == d["message"]
    assert res["locations"][0]["physicalLocation"]["region"] == {"startLine": 82,
                                                                 "startColumn": 27}
    assert run("github").stdout == (f"::error file={f},line=82,col=27,title=webgl2::"
                                    "'MAX_DISTANCE' : undeclared identifier\n")
    ok = CliRunner().invoke(cli, ["lint", "--engine", "browser", "chapters/01-basic-march"])
    assert ok.exit_code == 0 and ok.stdout == ""


class _Shared:
    """The session's browser, lent to one lint run (closing it is the fixture's business)."""

    def __init__(self, chromium):
        self.chromium = chromium
        self.executable = chromium.executable

    def __enter__(self):
        return self.chromium

    def __exit__(self, *exc):
        pass


def test_no_browser_is_one_line(tmp_path, monkeypatch):
    monkeypatch.delenv("SHADERTOY_BROWSER", raising=False)
    monkeypatch.setenv("PATH", str(tmp_path))  # no chromium here
    shader = ROOT / "shaders" / "plasma.glsl"
    r = CliRunner().invoke(cli, ["lint", "--engine", "browser", str(shader)])
    assert r.exit_code == 1
    assert r.output == ("error: no Chromium or Chrome found for the browser engine: install "
                        "one (apt-get install chromium) or name it with --browser PATH\n")
    r = CliRunner().invoke(cli, ["lint", "--engine", "browser", "--browser",
                                 str(tmp_path / "nope"), str(shader)])
    assert r.exit_code == 1 and r.output == f"error: no such browser executable: {tmp_path / 'nope'}\n"
