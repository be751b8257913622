"""The documentation matches the code: every command has help, the CLI reference and the table
of lint's rules are current, the README opens with the set-up contract."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import click
import pytest

from shadertoy_cli.cli import cli

ROOT = Path(__file__).resolve().parent.parent
spec = importlib.util.spec_from_file_location("cli_reference", ROOT / "scripts" / "cli_reference.py")
cli_reference = importlib.util.module_from_spec(spec)
spec.loader.exec_module(cli_reference)
spec = importlib.util.spec_from_file_location("rules_reference",
                                              ROOT / "scripts" / "rules_reference.py")
rules_reference = importlib.util.module_from_spec(spec)
spec.loader.exec_module(rules_reference)


@pytest.mark.parametrize("path", cli_reference.commands(cli)[1:], ids=" ".join)
def test_every_command_has_help(path):
    cmd: click.Command = cli
    for name in path:
        cmd = cmd.get_command(click.Context(cmd), name)  # type: ignore[attr-defined]
    assert cmd.help and len(cmd.help.strip()) > 10
    for p in cmd.params:
        if isinstance(p, click.Option):
            assert p.help, f"{' '.join(path)} {p.opts[0]} has no help"


def test_cli_reference_is_current():
    assert (ROOT / "docs" / "cli.md").read_text(encoding="utf-8") == cli_reference.reference(), \
        "docs/cli.md is stale: run `python scripts/cli_reference.py`"


def test_rules_table_is_current():
    text = (ROOT / "docs" / "lint.md").read_text(encoding="utf-8")
    assert text == rules_reference.rewrite(text), \
        "docs/lint.md's table of rules is stale: run `python scripts/rules_reference.py`"


def test_readme_opens_with_the_two_commands():
    lines = (ROOT / "README.md").read_text(encoding="utf-8").splitlines()
    block = lines[lines.index("```sh") + 1:lines.index("```sh") + 3]
    assert block[0].startswith("make demo") and block[1].startswith("make test")
    assert lines.index("```sh") < 5


def test_docs_links_resolve():
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    import re

    for target in re.findall(r"\]\(((?:docs|chapters)/[^)#]+)\)", readme):
        assert (ROOT / target).exists(), target


def test_python_api_examples_run(monkeypatch):
    """docs/api.md's examples, run as doctests from the repository root."""
    import doctest

    monkeypatch.chdir(ROOT)
    failures, tried = doctest.testfile(
        str(ROOT / "docs" / "api.md"), module_relative=False, report=True,
        optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    assert tried > 15 and failures == 0


def test_public_api_names_resolve():
    import shadertoy_cli

    for name in shadertoy_cli.__all__:
        assert getattr(shadertoy_cli, name) is not None, name


def test_no_public_name_is_shadowed_by_a_subpackage():
    import pkgutil

    import shadertoy_cli

    subpackages = {m.name for m in pkgutil.iter_modules(shadertoy_cli.__path__)}
    assert not subpackages & set(shadertoy_cli.__all__)


def test_the_cli_imports_only_what_a_command_needs():
    """`shadertoy render` pays for neither lint's nor golden's imports (start-up speed)."""
    import subprocess
    import sys

    code = ("import sys; from shadertoy_cli.cli import cli; "
            "cli.get_command(None, 'render'); "
            "print(sorted(m for m in sys.modules if m.startswith('shadertoy_cli.')))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout
    assert "shadertoy_cli.lint" not in out and "shadertoy_cli.golden" not in out
