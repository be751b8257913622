"""The table of the site's rules: each registered with its code, severity and summary.

The rules themselves are in :mod:`~shadertoy_cli.checks.rules` (ST001-ST015) and
:mod:`~shadertoy_cli.checks.webgl_rules` (ST016 on); ``rules`` runs them. This module holds only
the registry, so both can register without importing each other.
"""

from __future__ import annotations

import inspect
from dataclasses import dataclass
from typing import TYPE_CHECKING, Callable, Iterable, Literal

from shadertoy_cli.checks.analysis import Analysis
from shadertoy_cli.errors import Diagnostic
from shadertoy_cli.passes import Pass

if TYPE_CHECKING:
    from shadertoy_cli.shader import Shader

Severity = Literal["error", "warning"]


@dataclass(frozen=True)
class Context:
    """Where a pass's code is compiled: what a rule reads besides the code itself."""

    shader: Shader | None  # the shader the pass belongs to (None: the pass on its own)
    headers: tuple[Pass, ...]  # the passes whose header the code is compiled under
    common: Analysis | None = None  # Common's code, compiled before this pass's (ST012, ST013)


Check = Callable[[Analysis, Context], Iterable[Diagnostic]]


@dataclass(frozen=True)
class Rule:
    """One of the site's rules: its code, severity, words, and the function that checks it."""

    code: str  # "ST001"
    severity: Severity  # of every diagnostic it reports
    summary: str  # one line: --help and SARIF's shortDescription
    description: str  # what the site does, one line of Markdown: the check's docstring
    check: Check
    #: checked only for a shader whose manifest binds its channels (lint; not render)
    needs_manifest: bool = False


#: The site's rules, in the order they are defined here (by code).
RULES: list[Rule] = []


def rule(code: str, severity: Severity, summary: str, *,
         needs_manifest: bool = False) -> Callable[[Check], Check]:
    """Register the decorated function as the check of rule ``code``."""
    def register(check: Check) -> Check:
        description = " ".join((inspect.getdoc(check) or "").split())
        RULES.append(Rule(code, severity, summary, description, check, needs_manifest))
        return check
    return register


def rule_list() -> str:
    """One line per rule, ``ST001  error    summary``, for ``--help``."""
    return "\n".join(f"{r.code}  {r.severity:<7}  {r.summary}" for r in RULES)
