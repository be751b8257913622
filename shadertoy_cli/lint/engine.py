"""``shadertoy lint``: compile every pass as shadertoy.com does, and report at the user's lines.

Each pass is assembled by :func:`shadertoy_cli.source.assemble` (the renderer's own code: the
site's prefix, the pass header with the channel sampler types of ``Pass.channels``, Common pasted
in) without the renderer's zero initialisers, since the site compiles the user's code unchanged.
Common is also compiled on its own under its own header, as the site does. glslang's messages
are mapped back through the assembled source's line map; the site checks of
:mod:`shadertoy_cli.checks.rules` run beside them, and where both report a line, the check's
message (which says what to do) is kept and the compiler's dropped.

Nothing here prints or imports click: :func:`lint_paths` returns a :class:`LintResult`, and
:func:`format_report` turns it into one of the output formats.
"""

from __future__ import annotations

import dataclasses
import json
import os
from concurrent.futures import ThreadPoolExecutor
import re
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any, Iterable, Sequence

from shadertoy_cli import __version__

from shadertoy_cli.checks import rules as checks

from shadertoy_cli.lint import glslang
from shadertoy_cli.checks.analysis import Analysis, is_word
from shadertoy_cli.errors import Diagnostic, ShadertoyError
from shadertoy_cli.passes import PASS_FILES, Pass, PassKind
from shadertoy_cli.shader import Shader, load_folder, load_path, locate, read_source
from shadertoy_cli.source import Assembled, assemble

FORMATS = ("gcc", "json", "sarif", "github")
#: Directory names never searched when recursing.
_SKIP_DIRS = {"node_modules", "__pycache__", "venv", "build", "dist"}
_PASS_FILE_NAMES = {filename: name for name, (_, filename) in PASS_FILES.items()}


@dataclass
class LintResult:
    diagnostics: list[Diagnostic] = field(default_factory=list)
    shaders: int = 0  # shaders linted
    #: the compiler whose verdict this is: "glslang" (glslangValidator) or "browser" (ANGLE)
    engine: str = "glslang"
    #: indices in ``diagnostics`` of the errors that stopped a file from being checked at all
    #: (no such file, unreadable, not a shader): SARIF and github label them ``input``
    input_errors: set[int] = field(default_factory=set)

    def rule_of(self, index: int) -> str:
        """The rule a diagnostic is reported under: its check's code, ``input`` for a file that
        could not be checked, else the engine's (``glslang`` or ``webgl2``: the compiler's own
        messages)."""
        d = self.diagnostics[index]
        if d.code:
            return d.code
        if index in self.input_errors:
            return INPUT_RULE_ID
        rule: str = _COMPILER_RULES.get(self.engine, _COMPILER_RULES["glslang"])["id"]
        return rule

    @property
    def errors(self) -> int:
        return sum(d.severity == "error" for d in self.diagnostics)

    @property
    def warnings(self) -> int:
        return sum(d.severity == "warning" for d in self.diagnostics)

    def exit_code(self, strict: bool = False) -> int:
        return 1 if self.errors or (strict and self.warnings) else 0

    def summary(self) -> str:
        def n(k: int, word: str) -> str:
            return f"{k} {word}{'' if k == 1 else 's'}"

        return (f"{n(self.shaders, 'shader')} checked: {n(self.errors, 'error')}, "
                f"{n(self.warnings, 'warning')}")


# --- finding the shaders --------------------------------------------------------------------

def _is_shader_folder(d: Path) -> bool:
    return any((d / f).is_file() for f in _PASS_FILE_NAMES)


def _entry_is(entry: os.DirEntry, kind: str) -> bool:
    try:
        return entry.is_dir() if kind == "dir" else entry.is_file()
    except OSError:  # a broken or unreadable link: neither
        return False


def _walk(root: Path) -> Iterable[Path | Diagnostic]:
    """Shader folders and loose ``.glsl`` files under ``root``, sorted, hidden dirs skipped; a
    folder that cannot be read is a diagnostic at its path, and the walk goes on."""
    try:
        with os.scandir(root) as it:
            entries = sorted(it, key=lambda e: e.name)
    except OSError as err:
        yield Diagnostic(str(root), None, None, "error",
                         f"cannot read directory: {err.strerror or err}")
        return
    if any(e.name in _PASS_FILE_NAMES and _entry_is(e, "file") for e in entries):
        yield root
        return
    for entry in entries:
        if entry.name.startswith(".") or entry.name in _SKIP_DIRS:
            continue
        if _entry_is(entry, "dir"):
            yield from _walk(Path(entry.path))
        elif entry.name.endswith(".glsl") and _entry_is(entry, "file"):
            yield Path(entry.path)


def _site_json(path: str) -> list[Shader]:
    """Every shader of the site's JSON; the temporary folder it is imported into is gone when
    this returns (lint needs only the code and the channel types, not the media files)."""
    from shadertoy_cli.site.json_shader import open_site_json

    with open_site_json(path, every=True, media=False) as shaders:
        return shaders


def collect(specs: Sequence[str]) -> list[Shader | Diagnostic]:
    """The shaders named by files, folders (searched recursively), chapter names (as
    :func:`~shadertoy_cli.shader.locate` finds them) and the site's JSON files (every shader in
    each), each once; a diagnostic in place of each that cannot be loaded."""
    out: list[Shader | Diagnostic] = []
    seen: set[str] = set()

    def add(key: Path, load: object) -> None:
        k = os.path.realpath(key)
        if k in seen:
            return
        seen.add(k)
        try:
            loaded = load()  # type: ignore[operator]
        except ShadertoyError as e:
            out.append(Diagnostic.from_error(e))
        else:
            out.extend(loaded if isinstance(loaded, list) else [loaded])

    for spec in specs:
        if Path(spec).suffix.lower() == ".json" and not Path(spec).is_dir():
            add(Path(spec), lambda spec=spec: _site_json(spec))
            continue
        try:
            p = locate(spec)
        except ShadertoyError as e:
            out.append(Diagnostic.from_error(e))
            continue
        if p.is_dir():
            found = list(_walk(p))
            if not found:
                out.append(Diagnostic(spec, None, None, "error", "no shaders here (looked for "
                                      ".glsl files and shader folders, recursively)"))
            for f in found:
                if isinstance(f, Diagnostic):
                    out.append(f)
                elif f.is_dir():
                    add(f, lambda f=f: load_folder(f))
                else:
                    add(f, lambda f=f: Shader.from_code(read_source(f), str(f)))
        elif p.is_file() and p.name in _PASS_FILE_NAMES:
            # one tab of a multi-pass shader (a pre-commit hook passes single files): lint the
            # whole shader, since Common's code is compiled into every other pass
            add(p.parent, lambda p=p: load_folder(p.parent))
        elif not p.is_file():
            out.append(Diagnostic(spec, None, None, "error", "not a regular file or folder"))
        else:
            add(p, lambda p=p: load_path(p))
    return out


# --- compiling ------------------------------------------------------------------------------

@dataclass
class _Unit:
    shader_index: int
    pass_: Pass
    assembled: Assembled
    analyses: list[Analysis]  # the user code in it: [Common,] this pass


def needs_link(analyses: Sequence[Analysis]) -> bool:
    """Whether glslang's link stage could find something in this code: a prototype (a called
    function may have no body; calls through prototypes are also the only way to recurse
    through other functions, since GLSL needs a function declared before its use), a function
    whose body calls its own name (recursion, or an overload calling another), or a file-scope
    output. Otherwise linking cannot fail."""
    for a in analyses:
        if a.prototypes or a.global_outputs:
            return True
        code = a.statements
        for name, spans in a.functions.items():
            for s, e in spans:
                i = code.find(name, s, e)
                while i >= 0:
                    j = i + len(name)
                    if not is_word(code[i - 1]) and code[j:j + 40].lstrip()[:1] == "(":
                        return True
                    i = code.find(name, j, e)
    return False


def _units(index: int, shader: Shader) -> list[_Unit]:
    common = shader.common
    analyses = {name: Analysis(p, after_common=common is not None
                               and p.kind is not PassKind.COMMON)
                for name, p in shader.passes.items()}
    out = []
    for name, p in shader.passes.items():
        code = [analyses[name]]
        if p.kind is not PassKind.COMMON and common is not None:
            code = [analyses["Common"], analyses[name]]
        out.append(_Unit(index, p, assemble(p, common, zero_init=False), code))
    return out


_TOKEN_NAMES = {
    "SEMICOLON": "';'", "COMMA": "','", "COLON": "':'", "DOT": "'.'", "EQUAL": "'='",
    "LEFT_PAREN": "'('", "RIGHT_PAREN": "')'", "LEFT_BRACE": "'{'", "RIGHT_BRACE": "'}'",
    "LEFT_BRACKET": "'['", "RIGHT_BRACKET": "']'", "PLUS": "'+'", "DASH": "'-'", "STAR": "'*'",
    "SLASH": "'/'", "IDENTIFIER": "identifier", "TYPE_NAME": "type name",
    "FLOATCONSTANT": "number", "INTCONSTANT": "number", "UINTCONSTANT": "number",
    "BOOLCONSTANT": "boolean", "QUESTION": "'?'", "BANG": "'!'", "PERCENT": "'%'",
    "LEFT_ANGLE": "'<'", "RIGHT_ANGLE": "'>'", "VERTICAL_BAR": "'|'", "AMPERSAND": "'&'",
    "CARET": "'^'", "TILDE": "'~'", "INC_OP": "'++'", "DEC_OP": "'--'",
}
#: glslang names some operators by words in its messages
_OPERATORS = {"assign": "=", "add": "+", "subtract": "-", "multiply": "*", "divide": "/",
              "add assign": "+=", "subtract assign": "-=", "multiply assign": "*=",
              "divide assign": "/=", "comma": ","}
_CHARS = {"';'": ";", "','": ",", "':'": ":", "'.'": ".", "'='": "=", "'('": "(", "')'": ")",
          "'{'": "{", "'}'": "}", "'['": "[", "']'": "]"}


def _readable(text: str) -> tuple[str, str | None]:
    """glslang's message made readable, and the token to look for in the line (for a column)."""
    text = re.sub(r"\s+", " ", text).strip()
    if text.count("'") % 2 == 0:
        # glslang writes types with a leading space and its storage class: ' temp highp float'
        parts = text.split("'")
        for i in range(1, len(parts), 2):
            parts[i] = re.sub(r"^(?:temp |global )", "", parts[i].strip())
        text = "'".join(parts)
    if not text.startswith("syntax error"):
        return text, None

    def name(m: re.Match[str]) -> str:
        w = m.group()
        return _TOKEN_NAMES.get(w, f"'{w.lower()}'")

    text = re.sub(r"\b[A-Z][A-Z0-9_]{1,}\b", name, text)
    m = re.search(r"unexpected ('[^']+'|identifier|type name|number|boolean)", text)
    tok = None
    if m:
        tok = _CHARS.get(m.group(1), m.group(1).strip("'"))
    return text, tok


def _column(line: str | None, token: str | None) -> int | None:
    if not line or not token:
        return None
    if token in ("identifier", "type name"):
        m = re.search(r"[A-Za-z_]", line)
        return m.start() + 1 if m else None
    if re.fullmatch(r"\w+", token):
        m = re.search(rf"\b{re.escape(token)}\b", line)
        return m.start() + 1 if m else None
    i = line.find(token)
    return i + 1 if i >= 0 else None


def _link_place(unit: _Unit, text: str) -> tuple[str, int | None, int | None, str | None]:
    """Where in the user's code a link-stage message belongs: the function it names."""
    m = re.search(r"\b([A-Za-z_]\w*)\(", text)
    if m is None:
        if "fragment shader output" in text:
            for a in unit.analyses:
                if a.global_outputs:
                    line, col = a.position(a.global_outputs[0])
                    return a.pass_.path, line, col, a.line_text(line)
        return unit.pass_.path, None, None, None
    name = m.group(1)
    want_def = "Recursion" in text
    for a in unit.analyses:
        if want_def and name in a.functions:
            off = a.definitions[name]
        else:
            if name not in a.prototypes:
                continue
            off = a.prototypes[name]
        line, col = a.position(off)
        return a.pass_.path, line, col, a.line_text(line)
    return unit.pass_.path, None, None, None


def _link_message(text: str) -> str:
    m = re.match(r"No function definition \(body\) found: ([A-Za-z_]\w*)\(", text)
    if m:
        return f"`{m.group(1)}` is declared and called but never defined (it has no body)"
    m = re.match(r"Recursion detected: ([A-Za-z_]\w*)\(\S* calling ([A-Za-z_]\w*)\(", text)
    if m:
        return (f"recursion is not allowed in GLSL ES: `{m.group(1)}` calls `{m.group(2)}`, "
                "which leads back to it")
    return re.sub(r"\s+", " ", text)


#: glslang errors ANGLE does not give: precision qualifiers differing between a function's
#: prototype and its definition (the site's `void mainImage( out vec4 c, in vec2 f );` against
#: `mainImage(out mediump vec4 o, ...)`) are no error in WebGL
#: glslang's words for an undefined name in an evaluated #if / #elif operand (ANGLE: `'NAME' :
#: unexpected token after conditional expression`); ESSL 3.00 section 3.4
_UNDEFINED_IN_IF_RE = re.compile(r"undefined macro in expression not allowed in es profile "
                                 r"([A-Za-z_]\w*)")

_NOT_IN_ANGLE_RE = re.compile(r"overloaded functions must have the same parameter precision "
                              r"qualifiers|function return is not matching type|overloaded "
                              r"functions must have the same return precision")

#: Names that are ordinary in WebGL2's GLSL ES 3.00 (ANGLE accepts them as variables and
#: functions) but that glslang in ES 300 mode reserves: ``shared`` (a keyword of ES 3.10), the
#: ``dmat`` types and cube-map-array samplers of desktop GLSL, and ES 3.10's built-in functions
#: (measured by declaring each as a variable and as a function in both). glslang gets the source
#: with each renamed to a name of the same length (columns and lines keep), and its messages get
#: the names back.
GLSLANG_RESERVED = ("shared", "dmat2", "dmat3", "dmat4",
                    *(f"dmat{c}x{r}" for c in "234" for r in "234"),
                    "samplerCubeArray", "isamplerCubeArray", "usamplerCubeArray",
                    "samplerCubeArrayShadow", "textureGather", "textureGatherOffset",
                    "textureGatherOffsets", "imageLoad", "imageStore", "memoryBarrier")
_RESERVED_RE = re.compile(r"\b(" + "|".join(sorted(GLSLANG_RESERVED, key=len, reverse=True))
                          + r")\b")


def _stand_in(word: str, source: str) -> str | None:
    for i in range(1, min(4, len(word))):
        for ch in "0123456789":
            cand = word[:-i] + ch * i
            if cand not in source:
                return cand
    return None


def glslang_source(source: str) -> tuple[str, dict[str, str]]:
    """The source glslang compiles for ``source``, and the stand-ins it uses (stand-in ->
    name)."""
    found = set(_RESERVED_RE.findall(source)) if any(
        w in source for w in ("shared", "dmat", "CubeArray", "textureGather", "image",
                              "memoryBarrier")) else set()
    names: dict[str, str] = {}
    for w in found:
        s = _stand_in(w, source)
        if s is not None:
            names[w] = s
    if not names:
        return source, {}
    return _RESERVED_RE.sub(lambda m: names.get(m.group(1), m.group(1)), source), {
        v: k for k, v in names.items()}


def _restore_names(messages: list[glslang.Message], stand_ins: dict[str, str]
                   ) -> list[glslang.Message]:
    if not stand_ins:
        return messages
    out = []
    for m in messages:
        token, text = m.token, m.text
        for s, w in stand_ins.items():
            token, text = token.replace(s, w), text.replace(s, w)
        out.append(dataclasses.replace(m, token=token, text=text))
    return out


def _compiler_diags(unit: _Unit, messages: list[glslang.Message]) -> list[Diagnostic]:
    out = []
    # (a compile that glslang failed, even only for a dropped message, has no link stage to
    # trust: its link messages are skipped)
    compile_failed = any(m.severity == "error" and not m.link for m in messages)
    messages = [m for m in messages if not _NOT_IN_ANGLE_RE.search(m.text)]
    if any(_UNDEFINED_IN_IF_RE.search(m.text) for m in messages):
        # glslang's preprocessor stops at the #if it could not evaluate, then reports the
        # conditional as unterminated: a consequence, not a second mistake (ANGLE reports one)
        messages = [m for m in messages if m.text.strip() != "missing #endif"]
    for msg in messages:
        if msg.link:
            if compile_failed:
                continue  # glslang links even after a failed compile; that says nothing new
            path, line, col, src = _link_place(unit, msg.text)
            out.append(Diagnostic(path, line, col, msg.severity, _link_message(msg.text),
                                  None, src))
            continue
        text, tok = _readable(msg.text)
        undefined = _UNDEFINED_IN_IF_RE.search(msg.text)
        if undefined:
            name = undefined.group(1)
            text, tok = (f"'{name}' is not a macro: WebGL2 (GLSL ES 3.00) rejects an undefined "
                         f"name in #if, where desktop GLSL reads it as 0; test it with "
                         f"defined({name}) or #ifdef"), name
        elif msg.token.startswith("non-constant global initializer"):
            text, tok = ("a global variable's initialiser must be a constant expression in "
                         "GLSL ES 3.00: assign it inside a function instead"), "="
        elif msg.text.strip() == "missing #endif" and (opener := _unterminated_if(unit)):
            a, offset = opener
            d = a.diag(offset, msg.severity, "this conditional has no #endif: the rest of the "
                       "code is inside it (the site says `unexpected end of file found in "
                       "conditional block`); add the #endif", "")
            out.append(dataclasses.replace(d, code=None))
            continue
        elif msg.token:
            token = _OPERATORS.get(msg.token, msg.token)
            tok = tok or token
            text = f"'{_escape(token)}': {text}"
        path, line, _ = unit.assembled.locate(
            unit.assembled.physical_line(msg.line or 0, msg.string))
        if line is None:
            out.append(Diagnostic(unit.pass_.path, None, None, msg.severity,
                                  f"in the site's code around the {unit.pass_.name} pass: {text}"))
            continue
        src = unit.assembled.user_source_line(path, line)
        out.append(Diagnostic(path, line, _column(src, tok), msg.severity,
                              text, None, src))
    return out


_CONDITIONAL_RE = re.compile(r"[ \t]*#[ \t]*(if|ifdef|ifndef|endif)\b")


def _unterminated_if(unit: _Unit) -> tuple[Analysis, int] | None:
    """The outermost ``#if`` / ``#ifdef`` / ``#ifndef`` of the unit's code (Common first) that
    no ``#endif`` closes: where ANGLE reports the missing #endif."""
    for a in unit.analyses:
        stack: list[int] = []
        for d in a.directives:
            m = _CONDITIONAL_RE.match(d.group())
            if m is None:
                continue
            if m.group(1) == "endif":
                if stack:
                    stack.pop()
            else:
                stack.append(d.start() + d.group().index("#"))
        if stack:
            return a, stack[0]
    return None


_ESCAPES = {"\v": "\\v", "\f": "\\f", "\t": "\\t", "\r": "\\r", "\n": "\\n"}


def _escape(token: str) -> str:
    """A token as a message can show it: control characters written as escapes."""
    return "".join(_ESCAPES.get(c, f"\\x{ord(c):02x}" if ord(c) < 32 else c) for c in token)


def _merge(site: list[Diagnostic], compiled: list[Diagnostic]) -> list[Diagnostic]:
    """Site checks first; a compiler message on a line a check already explains is dropped,
    and so are line-less ones of a file with a check error (e.g. the wrapper's call of a
    mis-declared mainImage). Repeats (Common's errors in every pass) are dropped."""
    lines = {(d.path, d.line) for d in site if d.severity == "error"}
    failed = {d.path for d in site if d.severity == "error"}
    out: list[Diagnostic] = []
    seen: set[tuple] = set()
    reserved = {d.path for d in site if d.code == "ST010"}
    for d in site + compiled:
        if d.code is None and ((d.path, d.line) in lines or (d.line is None and d.path in failed)):
            continue
        if d.code is None and d.path in reserved and 'underscores ("__")' in d.message:
            continue  # glslang's warning at every use of a name ST010 reported once
        key = (d.path, d.line, d.column, d.severity, d.message)
        if key in seen:
            continue
        seen.add(key)
        out.append(d)
    return out


def _display_path(path: str, cwd: str) -> str:
    if os.path.isabs(path):
        try:
            rel = os.path.relpath(path, cwd)
        except ValueError:
            return path
        if not rel.startswith(".."):
            return rel
    return path


def _sorted(shader: Shader, diags: list[Diagnostic]) -> list[Diagnostic]:
    order = {p.path: i for i, p in enumerate(shader.passes.values())}
    # stable: within a line, checks (by column) and then the compiler's messages in its order
    # (its first message is the cause, the next ones often follow from it)
    return sorted(diags, key=lambda d: (order.get(d.path, -1), d.line or 0))


def lint_shaders(shaders: Sequence[Shader], *, jobs: int | None = None,
                 validator: glslang.Validator | None = None,
                 manifest: bool | None = None) -> list[list[Diagnostic]]:
    """Diagnostics of each shader: site checks and glslang's verdict, merged."""
    validator = validator or glslang.find_validator()
    jobs = jobs or os.cpu_count() or 1
    per_shader = [_units(i, sh) for i, sh in enumerate(shaders)]
    units: list[_Unit] = [u for us in per_shader for u in us]
    sources = [glslang_source(u.assembled.source) for u in units]
    with ThreadPoolExecutor(max_workers=2) as pool:
        # glslang works in subprocesses: compile everything at once, and meanwhile do our own
        # checks and find the few passes whose link stage could fail (they need the code's
        # analysis, which takes as long as the compile)
        compiled_all = pool.submit(validator.run, [glslang.Unit(src) for src, _ in sources],
                                   max(1, jobs - 1))  # a core is left for our checks
        site: list[list[Diagnostic]] = []
        for sh, us in zip(shaders, per_shader):
            analyses = {u.pass_.name: u.analyses[-1] for u in us}
            diags = [d for name, p in sh.passes.items()
                     for d in checks.site_checks(p, sh, analysis=analyses[name])]
            site.append(diags + checks.channel_checks(sh, manifest))
        # after our checks, when this core is free again (before them, the link run's
        # processes took it from the checks while the compile still had the other)
        link = [i for i, u in enumerate(units) if needs_link(u.analyses)]
        linked = pool.submit(validator.run, [glslang.Unit(sources[i][0], True) for i in link],
                             jobs) if link else None
        messages = compiled_all.result()
        if linked is not None:  # a link run reports the compile's messages too
            for i, msgs in zip(link, linked.result()):
                messages[i] = msgs
    compiled: list[list[Diagnostic]] = [[] for _ in shaders]
    for u, msgs, (_, stand_in) in zip(units, messages, sources):
        compiled[u.shader_index] += _compiler_diags(u, _restore_names(msgs, stand_in))
    return [_sorted(sh, _merge(s, c)) for sh, s, c in zip(shaders, site, compiled)]


def lint_paths(specs: Sequence[str], *, jobs: int | None = None,
               glslang_path: str | None = None) -> LintResult:
    """Lint every shader named by ``specs`` (files, folders, chapter names)."""
    validator = glslang.find_validator(glslang_path)
    targets = collect(specs)
    shaders = [t for t in targets if isinstance(t, Shader)]
    per_shader = iter(lint_shaders(shaders, jobs=jobs, validator=validator))
    cwd = os.getcwd()
    result = LintResult(shaders=len(shaders))
    for t in targets:
        diags = next(per_shader) if isinstance(t, Shader) else [t]
        for d in diags:
            if not isinstance(t, Shader):
                result.input_errors.add(len(result.diagnostics))
            p = _display_path(d.path, cwd)
            result.diagnostics.append(d if p == d.path else Diagnostic(
                p, d.line, d.column, d.severity, d.message, d.code, d.source_line))
    return result


# --- output formats -------------------------------------------------------------------------

def _json_obj(d: Diagnostic) -> dict:
    return {k: v for k, v in asdict(d).items()}


def _github_escape(text: str, prop: bool = False) -> str:
    text = text.replace("%", "%25").replace("\r", "%0D").replace("\n", "%0A")
    if prop:
        text = text.replace(":", "%3A").replace(",", "%2C")
    return text


#: SARIF's rule of the compiler's own messages (they have no code), per engine
_COMPILER_RULES: dict[str, dict[str, Any]] = {
    "glslang": {"id": "glslang",
                "shortDescription": {"text": "GLSL ES 3.00 compile error (glslangValidator, "
                                             "as the site's WebGL2 compiler reports it)"},
                "defaultConfiguration": {"level": "error"}},
    "browser": {"id": "webgl2",
                "shortDescription": {"text": "GLSL ES 3.00 compile error (the browser's WebGL2 "
                                             "compiler, ANGLE, as the site sees it)"},
                "defaultConfiguration": {"level": "error"}},
}


#: SARIF's rule for a file that could not be checked at all (missing, unreadable, not GLSL)
INPUT_RULE_ID = "input"
INPUT_RULE = {"id": INPUT_RULE_ID,
              "shortDescription": {"text": "the file or folder could not be read or loaded as "
                                           "a shader, so it was not checked"},
              "defaultConfiguration": {"level": "error"}}


def _sarif_rules(engine: str = "glslang") -> list[dict]:
    """SARIF's ``tool.driver.rules``: one per site rule, then the compiler's, then input
    errors'."""
    return [{"id": r.code, "shortDescription": {"text": r.summary},
             "fullDescription": {"text": r.description},
             "defaultConfiguration": {"level": r.severity}}
            for r in checks.RULES] + [_COMPILER_RULES.get(engine, _COMPILER_RULES["glslang"]),
                                      INPUT_RULE]


def _sarif(result: LintResult) -> dict:
    rules = _sarif_rules(result.engine)
    index = {r["id"]: i for i, r in enumerate(rules)}
    results = []
    for i, d in enumerate(result.diagnostics):
        rule = result.rule_of(i)
        loc: dict = {"artifactLocation": {"uri": Path(d.path).as_posix()}}
        if d.line is not None:
            region: dict = {"startLine": d.line}
            if d.column is not None:
                region["startColumn"] = d.column
            loc["region"] = region
        results.append({
            "ruleId": rule, "ruleIndex": index[rule],
            "level": d.severity if d.severity in ("error", "warning") else "note",
            "message": {"text": d.message},
            "locations": [{"physicalLocation": loc}],
        })
    return {
        "$schema": "https://json.schemastore.org/sarif-2.1.0.json",
        "version": "2.1.0",
        "runs": [{
            "tool": {"driver": {"name": "shadertoy-lint", "version": __version__,
                                "informationUri": "https://www.shadertoy.com/howto",
                                "rules": rules}},
            "results": results,
        }],
    }


def format_report(result: LintResult, fmt: str = "gcc") -> str:
    """The diagnostics in one of :data:`FORMATS` (text ending in a newline, or empty)."""
    diags = result.diagnostics
    if fmt == "gcc":
        return "".join(d.format() + "\n" for d in diags)
    if fmt == "json":
        return json.dumps([_json_obj(d) for d in diags], indent=2) + "\n"
    if fmt == "sarif":
        return json.dumps(_sarif(result), indent=2) + "\n"
    if fmt == "github":
        lines = []
        for i, d in enumerate(diags):
            kind = {"error": "error", "warning": "warning"}.get(d.severity, "notice")
            props = [f"file={_github_escape(d.path, True)}"]
            if d.line is not None:
                props.append(f"line={d.line}")
                if d.column is not None:
                    props.append(f"col={d.column}")
            props.append(f"title={_github_escape(result.rule_of(i), True)}")
            lines.append(f"::{kind} {','.join(props)}::{_github_escape(d.message)}\n")
        return "".join(lines)
    raise ValueError(f"unknown format {fmt!r}")
