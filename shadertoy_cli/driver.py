"""Source rewrites that make a desktop driver (Mesa) compile and compute what WebGL2 does.

ANGLE, the compiler behind the site's WebGL2, differs from Mesa in ways a shader can see:

* **Out-of-range dynamic indices.** ANGLE clamps a dynamic index into an array or a matrix to
  the valid range (``a[4]`` of ``float a[4]`` reads ``a[3]``, ``m[-1]`` reads ``m[0]``), for
  reads and writes; Mesa returns garbage or another element. Vector indices already agree
  (Mesa clamps them too). We wrap each dynamic array index in
  ``clamp(int(i), 0, a.length() - 1)`` and each matrix column index in ``clamp(int(i), 0, C - 1)``.
  The kind of what is indexed comes from the declarations in the code (names declared with
  conflicting kinds, and indices through calls or macros, are left alone).
* **Words Mesa refuses as names.** ``packed`` (a keyword of desktop GLSL), the ``dmat*`` types
  and the ``atomic*`` functions of later GLSL are ordinary names in WebGL2's GLSL ES 3.00; Mesa
  rejects them or resolves them to its own built-ins. Every occurrence gets a suffix.

Every rewrite is an insertion (``glsl.Insertion``) on the line it concerns: no line is added
or removed, and the columns it shifts are mapped back for messages. Measured in WebGL2 with the
probes ``index_clamp``, ``kw_packed`` and ``kw_dmat`` (tools/webgl).
"""

from __future__ import annotations

import re

from shadertoy_cli.glsl import Insertion, Token, builtin_zero, expression_end, tokenize

#: Names WebGL2 accepts that Mesa refuses, or takes for its own built-ins (measured by
#: declaring each candidate as a variable and as a function in both compilers).
MESA_REFUSED = frozenset(
    {"packed", "dmat2", "dmat3", "dmat4"}
    | {f"dmat{c}x{r}" for c in "234" for r in "234"}
    | {"atomicAdd", "atomicMin", "atomicMax", "atomicAnd", "atomicOr", "atomicXor",
       "atomicExchange", "atomicCompSwap"})
RENAME_SUFFIX = "_st_"

_MAT_RE = re.compile(r"^mat([234])(?:x[234])?$")
_WORD_RE = re.compile(r"\b(" + "|".join(sorted(MESA_REFUSED)) + r")\b")


def _columns(type_name: str) -> int | None:
    m = _MAT_RE.match(type_name)
    return int(m.group(1)) if m else None


class _Kind:
    """What a name holds: an array (of ``elem``), a matrix of ``cols`` columns, or other."""

    __slots__ = ("array", "cols", "elem_cols")

    def __init__(self, array: bool, cols: int | None, elem_cols: int | None):
        self.array = array
        self.cols = cols
        self.elem_cols = elem_cols

    def key(self) -> tuple:
        return (self.array, self.cols, self.elem_cols)


def _symbols(toks: list[Token], types: set[str]) -> dict[str, _Kind | None]:
    """name -> its kind, from every ``TYPE NAME``, ``TYPE NAME[...]`` and ``TYPE[...] NAME``
    (declarations, parameters, struct fields), declarator lists included; None where a name is
    declared with different kinds."""
    out: dict[str, _Kind | None] = {}

    def note(name: str, kind: _Kind) -> None:
        known = out.get(name)
        if name in out and (known is None or known.key() != kind.key()):
            out[name] = None
        else:
            out.setdefault(name, kind)

    n = len(toks)
    i = 0
    while i < n:
        t = toks[i]
        if t.kind != "ident" or t.text not in types:
            i += 1
            continue
        j = i + 1
        type_array = False
        if j < n and toks[j].text == "[":
            type_array = True
            j = _close(toks, j) + 1
        while j < n and toks[j].kind == "ident" and toks[j].text not in types:
            if j + 1 < n and toks[j + 1].text == "(":
                break  # a function
            name = toks[j].text
            k = j + 1
            array = type_array
            if k < n and toks[k].text == "[":
                array = True
                while k < n and toks[k].text == "[":
                    k = _close(toks, k) + 1
            cols = _columns(t.text)
            note(name, _Kind(True, None, cols) if array else _Kind(False, cols, None))
            if k < n and toks[k].text == "=":
                k = _skip_expression(toks, k + 1)
            if k < n and toks[k].text == "," and k + 1 < n and toks[k + 1].kind == "ident":
                j = k + 1
                continue
            break
        i = j if j > i else i + 1
    return out


def _close(toks: list[Token], i: int) -> int:
    """Index of the bracket closing the one at ``i`` (or the last token)."""
    open_, close = toks[i].text, {"[": "]", "(": ")", "{": "}"}[toks[i].text]
    level = 0
    for k in range(i, len(toks)):
        if toks[k].text == open_:
            level += 1
        elif toks[k].text == close:
            level -= 1
            if level == 0:
                return k
    return len(toks) - 1


def _open(toks: list[Token], i: int) -> int | None:
    """Index of the bracket opening the one closing at ``i``."""
    close, open_ = toks[i].text, {"]": "[", ")": "(", "}": "{"}[toks[i].text]
    level = 0
    for k in range(i, -1, -1):
        if toks[k].text == close:
            level += 1
        elif toks[k].text == open_:
            level -= 1
            if level == 0:
                return k
    return None


def _skip_expression(toks: list[Token], k: int) -> int:
    return expression_end(toks, k)


def _type_names(toks: list[Token]) -> set[str]:
    types = {t.text for t in toks if t.kind == "ident" and builtin_zero(t.text) is not None}
    types |= {"void"} | {f"mat{c}x{r}" for c in "234" for r in "234"}
    for a, b in zip(toks, toks[1:]):
        if a.text == "struct" and b.kind == "ident":
            types.add(b.text)
    return types


def clamp_insertions(code: str) -> list[Insertion]:
    """ANGLE's clamping of dynamic array and matrix indices, as insertions."""
    toks = [t for t in tokenize(code) if t.kind != "pp"]
    if not any(t.text == "[" for t in toks):
        return []
    types = _type_names(toks)
    symbols = _symbols(toks, types)
    out: list[Insertion] = []
    for i, t in enumerate(toks):
        if t.text != "[" or i == 0:
            continue
        prev = toks[i - 1]
        if prev.kind == "ident":
            if prev.text in types:
                continue  # `float[4]`: an array type
            if i >= 2 and toks[i - 2].kind == "ident" and toks[i - 2].text in types:
                continue  # `float a[4]`: a declaration
            if i >= 2 and toks[i - 2].text == "," and _in_declaration(toks, i - 2, types):
                continue  # `float a, b[4]`
        elif prev.text != "]":
            continue  # after `)`: a call or a parenthesised expression
        end = _close(toks, i)
        inner = toks[i + 1:end]
        if not inner or (len(inner) == 1 and inner[0].kind == "number"):
            continue  # constant: ANGLE checks it at compile time
        bound = _bound(toks, i, symbols, code)
        if bound is None:
            continue
        out.append(Insertion(inner[0].start, "clamp(int(", inner[0].line))
        out.append(Insertion(toks[end].start, f"), 0, {bound})", toks[end].line))
    return out


def _in_declaration(toks: list[Token], comma: int, types: set[str]) -> bool:
    """Whether the ``,`` at ``comma`` separates declarators of one declaration."""
    level = 0
    for k in range(comma - 1, -1, -1):
        x = toks[k].text
        if x in ")]}":
            level += 1
        elif x in "([{":
            if level == 0:
                return False
            level -= 1
        elif level == 0 and x == ";":
            return False
        elif level == 0 and toks[k].kind == "ident" and x in types and k + 1 < comma and \
                toks[k + 1].kind == "ident":
            return True
    return False


def _bound(toks: list[Token], i: int, symbols: dict[str, _Kind | None], code: str
           ) -> str | None:
    """The clamp's upper bound for the index opening at ``i``: ``BASE.length() - 1`` for an
    array, ``C - 1`` for a matrix's columns; None to leave it alone."""
    prev = toks[i - 1]
    if prev.kind == "ident":
        kind = symbols.get(prev.text)
        if kind is None:
            return None
        if kind.array:
            start = _chain_start(toks, i - 1)
            if start is None:
                return None
            base = "".join(t.text + (RENAME_SUFFIX if t.text in MESA_REFUSED else "")
                           for t in toks[start:i])
            return f"{base}.length() - 1"
        return f"{kind.cols - 1}" if kind.cols else None
    # after `]`: an element of an array; clamp when the elements are matrices
    k = _open(toks, i - 1)
    if k is None or k == 0 or toks[k - 1].kind != "ident":
        return None
    kind = symbols.get(toks[k - 1].text)
    if kind is None or not kind.array or kind.elem_cols is None:
        return None
    if k >= 2 and toks[k - 2].text == "]":
        return None  # an array of arrays
    return f"{kind.elem_cols - 1}"


def _chain_start(toks: list[Token], k: int) -> int | None:
    """Start of the member chain ending with the name at ``k`` (``a``, ``s.a``, ``s[j].a``);
    None when it goes through a call or a parenthesis (not safe to repeat)."""
    while True:
        if k >= 2 and toks[k - 1].text == ".":
            before = toks[k - 2]
            if before.kind == "ident":
                k -= 2
                continue
            if before.text == "]":
                o = _open(toks, k - 2)
                if o is None or o == 0 or toks[o - 1].kind != "ident":
                    return None
                k = o - 1
                continue
            return None
        return k


def rename_insertions(code: str) -> list[Insertion]:
    """A suffix for every name Mesa refuses (comments aside; in directives too, so a macro
    that expands to one is covered)."""
    if not _WORD_RE.search(code):
        return []
    from shadertoy_cli.glsl import blank_comments

    text = blank_comments(code)
    out = []
    for m in _WORD_RE.finditer(text):
        out.append(Insertion(m.end(), RENAME_SUFFIX, text.count("\n", 0, m.start()) + 1))
    return out


def insertions(code: str) -> list[Insertion]:
    """Every driver rewrite of ``code``."""
    return rename_insertions(code) + clamp_insertions(code)
