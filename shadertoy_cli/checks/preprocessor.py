"""The preprocessor, as far as the checks need it: which code the compiler sees.

:func:`regions` walks a pass's ``#if`` / ``#ifdef`` / ``#ifndef`` / ``#elif`` / ``#else`` /
``#endif`` directives and returns the spans of the branches not taken (or not decidable here,
e.g. on a macro of Common's in a pass compiled after it) and the object-like macros defined in
the code the compiler sees; :func:`evaluate` is the ``#if`` expression evaluator it uses.
"""

from __future__ import annotations

import operator
import re
from typing import Sequence

from shadertoy_cli.passes import PassKind

KEYWORD_RE = re.compile(r"[ \t]*#[ \t]*(\w*)")
NAME_RE = re.compile(r"[ \t]*([A-Za-z_]\w*)(\()?")
_PP_TOKEN_RE = re.compile(r"\s*(?:(0[xX][0-9a-fA-F]+|\d+)[uU]?|([A-Za-z_]\w*)|(&&|\|\||==|!=|<=|>=|"
                          r"<<|>>|[-+*/%<>!~&|^()]))")
#: what the site's prefix and ANGLE define before the user's code
PREDEFINED_MACROS = {"GL_ES": "1", "__VERSION__": "300", "GL_FRAGMENT_PRECISION_HIGH": "1"}
_UNKNOWN = object()  # a macro whose definition depends on something we could not decide
FUNCLIKE = object()  # a function-like macro: defined, but no number
_ACTIVE, _UNSURE, _INACTIVE = 2, 1, 0
# binary operators of #if expressions: precedence (higher binds tighter)
_PP_BINARY = {"||": 1, "&&": 2, "|": 3, "^": 4, "&": 5, "==": 6, "!=": 6, "<": 7, ">": 7,
              "<=": 7, ">=": 7, "<<": 8, ">>": 8, "+": 9, "-": 9, "*": 10, "/": 10, "%": 10}


_PP_OPS = {"||": lambda x, y: bool(x or y), "&&": lambda x, y: bool(x and y),
           "|": operator.or_, "^": operator.xor, "&": operator.and_, "==": operator.eq,
           "!=": operator.ne, "<": operator.lt, ">": operator.gt, "<=": operator.le,
           ">=": operator.ge, "<<": operator.lshift, ">>": operator.rshift, "+": operator.add,
           "-": operator.sub, "*": operator.mul}


class Undecidable(Exception):
    """An #if expression that cannot be decided here."""


def evaluate(text: str, macros: dict[str, object], strict: bool) -> int:
    """The value of an #if expression; :class:`Undecidable` when it depends on something
    unknown (a macro defined in code we could not decide, an identifier ANGLE would reject)."""
    toks: list[tuple[str, str]] = []  # (kind, text): "n" number, "i" identifier, "o" operator
    pos = 0
    text = text.rstrip()
    while pos < len(text):
        m = _PP_TOKEN_RE.match(text, pos)
        if m is None:
            if text[pos:].strip():
                raise Undecidable
            break
        pos = m.end()
        if m.group(1) is not None:
            toks.append(("n", m.group(1)))
        elif m.group(2) is not None:
            toks.append(("i", m.group(2)))
        else:
            toks.append(("o", m.group(3)))
    # defined(X) / defined X first, then object-like macros with a number as their value
    out: list[tuple[str, str]] = []
    i = 0
    while i < len(toks):
        kind, t = toks[i]
        if kind == "i" and t == "defined":
            j = i + 1
            paren = j < len(toks) and toks[j] == ("o", "(")
            j += paren
            if j >= len(toks) or toks[j][0] != "i":
                raise Undecidable
            name = toks[j][1]
            j += 1
            if paren:
                if j >= len(toks) or toks[j] != ("o", ")"):
                    raise Undecidable
                j += 1
            if name in macros:
                if macros[name] is _UNKNOWN:
                    raise Undecidable
                out.append(("n", "1"))
            elif strict:
                out.append(("n", "0"))
            else:
                raise Undecidable
            i = j
            continue
        if kind == "i":
            value = macros.get(t)
            for _ in range(8):  # a macro defined as another macro's name
                if isinstance(value, str) and value in macros:
                    value = macros[value]
                else:
                    break
            if not isinstance(value, str) or not re.fullmatch(r"(?:0[xX][0-9a-fA-F]+|\d+)[uU]?",
                                                              value.strip()):
                raise Undecidable  # undefined (an error in ANGLE), function-like or not a number
            out.append(("n", value.strip().rstrip("uU")))
        else:
            out.append((kind, t))
        i += 1

    value, pos = _pp_binary(out, 0, 0)
    if pos != len(out):
        raise Undecidable
    return value


def _pp_number(t: str) -> int:
    if t[:2] in ("0x", "0X"):
        return int(t, 16)
    return int(t, 8) if t[:1] == "0" and len(t) > 1 else int(t)


def _pp_unary(toks: list[tuple[str, str]], pos: int) -> tuple[int, int]:
    if pos >= len(toks):
        raise Undecidable
    kind, t = toks[pos]
    pos += 1
    if kind == "n":
        return _pp_number(t), pos
    if t == "(":
        v, pos = _pp_binary(toks, pos, 0)
        if pos >= len(toks) or toks[pos][1] != ")":
            raise Undecidable
        return v, pos + 1
    if t in ("-", "+", "!", "~"):
        v, pos = _pp_unary(toks, pos)
        return (-v if t == "-" else v if t == "+" else int(not v) if t == "!" else ~v), pos
    raise Undecidable


def _pp_binary(toks: list[tuple[str, str]], pos: int, min_prec: int) -> tuple[int, int]:
    left, pos = _pp_unary(toks, pos)
    while pos < len(toks) and toks[pos][0] == "o" and _PP_BINARY.get(toks[pos][1], 0) > min_prec:
        op = toks[pos][1]
        right, pos = _pp_binary(toks, pos + 1, _PP_BINARY[op])
        if op in ("/", "%"):
            if right == 0:
                raise Undecidable
            q = abs(left) // abs(right) * (1 if (left < 0) == (right < 0) else -1)
            left = q if op == "/" else left - q * right
        else:
            left = int(_PP_OPS[op](left, right))
    return left, pos


def regions(kind: PassKind, text: str, directives: Sequence[re.Match[str]], *,
            after_common: bool) -> tuple[list[tuple[int, int]], dict[str, object]]:
    """Spans of the code that the compiler may not see: inactive branches of #if / #ifdef /
    #ifndef / #elif / #else, and branches whose condition cannot be decided here (a macro of
    Common's in a pass compiled after it, an identifier that is no macro), and the macros
    defined in the code the compiler sees: name -> replacement text (or a marker).

    ``text`` is the pass's code with comments blanked, ``directives`` the matches of its
    preprocessor lines in it; ``after_common``: compiled after a Common pass whose macros are
    not known here."""
    macros: dict[str, object] = dict(PREDEFINED_MACROS)
    if kind is not PassKind.COMMON:
        macros["HW_PERFORMANCE"] = "1"
    else:
        macros["HW_PERFORMANCE"] = _UNKNOWN  # defined in the passes, not in Common alone
    strict = not after_common
    spans: list[tuple[int, int]] = []
    # stack of (state of the enclosing code, state of the branch, whether a branch was taken:
    # _ACTIVE yes, _UNSURE maybe, _INACTIVE no)
    stack: list[tuple[int, int, int]] = []
    state = _ACTIVE
    span_start = -1
    if not directives:
        return spans, macros
    for d in directives:
        km = KEYWORD_RE.match(d.group())
        assert km is not None  # the pattern matches any string (every part is optional)
        word = km.group(1)
        rest = d.group()[km.end():].replace("\\\n", " ")
        if word in ("if", "ifdef", "ifndef", "elif", "else", "endif"):
            prev = state
            if word in ("if", "ifdef", "ifndef"):
                outer = state
                cond = _INACTIVE
                if outer != _INACTIVE:
                    cond = _pp_condition(word, rest, macros, strict)
                state = min(outer, cond)
                stack.append((outer, state, state))
            elif not stack:
                continue  # a stray #elif/#else/#endif: the compiler reports it
            elif word == "endif":
                state = stack.pop()[0]
            else:
                outer, _, taken = stack[-1]
                if taken == _ACTIVE or outer == _INACTIVE:
                    branch = _INACTIVE
                else:
                    cond = (_ACTIVE if word == "else" else
                            _pp_condition("if", rest, macros, strict))
                    branch = min(outer, cond, _UNSURE if taken == _UNSURE else _ACTIVE)
                stack[-1] = (outer, branch, max(taken, branch))
                state = branch
            if prev != _ACTIVE and span_start >= 0:
                spans.append((span_start, d.start()))
                span_start = -1
            if state != _ACTIVE:
                span_start = d.end()
            continue
        if state == _INACTIVE:
            continue
        if word in ("define", "undef"):
            nm = NAME_RE.match(rest)
            if nm is None:
                continue
            name = nm.group(1)
            if state == _UNSURE:
                macros[name] = _UNKNOWN  # maybe defined, maybe not
            elif word == "define" and nm.group(2):
                macros[name] = FUNCLIKE
            elif word == "define":
                macros[name] = rest[nm.end():].strip()
            else:
                macros.pop(name, None)
    if span_start >= 0:
        spans.append((span_start, len(text)))
    return spans, macros


def _pp_condition(word: str, rest: str, macros: dict[str, object], strict: bool) -> int:
    if word in ("ifdef", "ifndef"):
        nm = NAME_RE.match(rest)
        if nm is None:
            return _UNSURE
        name = nm.group(1)
        if name in macros:
            if macros[name] is _UNKNOWN:
                return _UNSURE
            defined = True
        elif strict:
            defined = False
        else:
            return _UNSURE
        return _ACTIVE if defined == (word == "ifdef") else _INACTIVE
    try:
        return _ACTIVE if evaluate(rest, macros, strict) else _INACTIVE
    except (Undecidable, RecursionError, ValueError, OverflowError):
        return _UNSURE
