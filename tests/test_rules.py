"""The table of the site's rules: each code is unique, documented, and triggered by a case.

The cases are the broken lint corpus (whose verdict tests/test_lint.py checks line by line) and,
for what the corpus cannot show, the few below. No glslang here: only the rules run.
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest
from click.testing import CliRunner

from shadertoy_cli.checks import rules
from shadertoy_cli.cli import cli
from shadertoy_cli.errors import Diagnostic
from shadertoy_cli.lint.engine import LintResult, collect, format_report
from shadertoy_cli.shader import Shader, load_folder

ROOT = Path(__file__).resolve().parent.parent
BROKEN = ROOT / "tests" / "lint_corpus" / "broken"
CODES = [r.code for r in rules.RULES]

MAIN = "void mainImage(out vec4 fragColor, in vec2 fragCoord)\n{\n    fragColor = %s;\n}\n"


def _diagnostics(shader: Shader) -> list[Diagnostic]:
    """What the rules report for ``shader``, as lint runs them."""
    return [d for p in shader.passes.values() for d in rules.site_checks(p, shader)] + \
        rules.channel_checks(shader)


def _unbound_channel(tmp: Path) -> Shader:
    """ST009 needs a manifest, which no corpus shader has (their channels are unknown)."""
    (tmp / "shadertoy.toml").write_text("", encoding="utf-8")
    (tmp / "image.glsl").write_text(MAIN % "texture(iChannel0, fragCoord)", encoding="utf-8")
    return load_folder(tmp)


@pytest.fixture(scope="module")
def triggered(tmp_path_factory) -> list[Diagnostic]:
    shaders = [s for s in collect([str(BROKEN)]) if isinstance(s, Shader)]
    assert len(shaders) == len(list(BROKEN.iterdir()))
    shaders.append(_unbound_channel(tmp_path_factory.mktemp("st009")))
    return [d for s in shaders for d in _diagnostics(s)]


def test_codes_are_unique_and_in_order():
    assert all(re.fullmatch(r"ST\d{3}", c) for c in CODES), CODES
    assert CODES == sorted(set(CODES))


@pytest.mark.parametrize("code", CODES)
def test_rule_is_triggered_by_a_case(code, triggered):
    rule = next(r for r in rules.RULES if r.code == code)
    mine = [d for d in triggered if d.code == code]
    assert mine, f"{code}: no case triggers it (add one to tests/lint_corpus/broken/)"
    assert {d.severity for d in mine} == {rule.severity}


def test_every_diagnostic_comes_from_a_registered_rule(triggered):
    assert {d.code for d in triggered} == set(CODES)


@pytest.mark.parametrize("code", CODES)
def test_rule_is_documented(code):
    rule = next(r for r in rules.RULES if r.code == code)
    assert rule.severity in ("error", "warning")
    assert rule.summary and "\n" not in rule.summary and len(rule.summary) <= 60
    assert len(rule.description) > 20, f"{code}: its check {rule.check.__name__} has no docstring"
    doc = (ROOT / "docs" / "lint.md").read_text(encoding="utf-8")
    assert f"| {code} | {rule.severity} | {rule.description} |" in doc


def test_lint_help_lists_every_rule():
    out = CliRunner().invoke(cli, ["lint", "--help"]).output
    for r in rules.RULES:
        assert f"{r.code}  {r.severity:<7}  {r.summary}" in out


def test_manifest_rules_are_left_out_of_site_checks(tmp_path):
    shader = _unbound_channel(tmp_path)
    assert rules.site_checks(shader.image, shader) == []
    assert [d.code for d in rules.channel_checks(shader)] == ["ST009"]
    rules.precheck(shader)  # a render does not need the manifest's bindings to be complete


def test_sarif_rules_come_from_the_table():
    result = LintResult([Diagnostic("a.glsl", 3, 25, "warning", "unbound", "ST009"),
                         Diagnostic("a.glsl", 4, 1, "error", "syntax error")], shaders=1)
    run = json.loads(format_report(result, "sarif"))["runs"][0]
    descriptors = run["tool"]["driver"]["rules"]
    assert [d["id"] for d in descriptors] == CODES + ["glslang"]
    for r, d in zip(rules.RULES, descriptors):
        assert (d["shortDescription"]["text"], d["fullDescription"]["text"],
                d["defaultConfiguration"]["level"]) == (r.summary, r.description, r.severity)
    assert [(x["ruleId"], descriptors[x["ruleIndex"]]["id"], x["level"])
            for x in run["results"]] == [("ST009", "ST009", "warning"),
                                         ("glslang", "glslang", "error")]
