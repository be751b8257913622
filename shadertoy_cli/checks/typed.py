"""The few types the site's rules need: what kind of value an operand is, as far as the
declarations in the code tell (ANGLE's rules on ``?:``, ``,`` and ``case`` labels).

Not a type checker: a name's type comes from its nearest declaration before it in an enclosing
scope (variables, parameters, struct fields, functions' return types), and an operand is typed
only when it is a name, a member/index chain, a call or a constructor. Anything else is
``None`` (unknown), and the rules report nothing they are not sure of.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from functools import cached_property

from shadertoy_cli.checks.analysis import Analysis
from shadertoy_cli.glsl import Token, builtin_zero, expression_end, tokenize

_QUALIFIERS = {"const", "highp", "mediump", "lowp", "in", "out", "inout", "uniform", "flat",
               "smooth", "centroid", "invariant", "precise"}
_CONTROL = {"if", "for", "while", "switch", "return", "else", "do", "case", "default"}


@dataclass(frozen=True)
class Type:
    """``name`` (``float``, ``vec3``, a struct's name, ``void``) and whether it is an array."""

    name: str
    array: bool = False


@dataclass
class _Decl:
    name: str
    type: Type
    offset: int
    scope: tuple[int, int]  # offsets of the enclosing braces (file: 0, len)


@dataclass
class Typer:
    """Declarations of one pass's code (``Analysis.active``: comments, directives and inactive
    branches blanked, so token offsets are the user's)."""

    a: Analysis
    toks: list[Token] = field(init=False)
    structs: dict[str, dict[str, Type]] = field(init=False, default_factory=dict)
    functions: dict[str, Type] = field(init=False, default_factory=dict)
    decls: dict[str, list[_Decl]] = field(init=False, default_factory=dict)

    def __post_init__(self) -> None:
        self.toks = [t for t in tokenize(self.a.active) if t.kind != "pp"]
        # the index of the bracket closing each opening one (the last token when unclosed)
        self._match: dict[int, int] = {}
        stack: list[int] = []
        for i, t in enumerate(self.toks):
            if t.text in "([{":
                stack.append(i)
            elif t.text in ")]}" and stack:
                self._match[stack.pop()] = i
        self._scan()

    def close(self, i: int) -> int:
        return self._match.get(i, len(self.toks) - 1)

    # -- declarations --------------------------------------------------------------------
    @cached_property
    def _scopes(self) -> list[tuple[int, int]]:
        out, stack = [], []
        for t in self.toks:
            if t.text == "{":
                stack.append(t.start)
            elif t.text == "}" and stack:
                out.append((stack.pop(), t.start))
        return sorted(out)

    def scope_at(self, offset: int) -> tuple[int, int]:
        best = (0, len(self.a.active))
        for lo, hi in self._scopes:
            if lo < offset < hi and lo >= best[0]:
                best = (lo, hi)
        return best

    def is_type(self, name: str) -> bool:
        return name in self.structs or builtin_zero(name) is not None or name == "void"

    def _scan(self) -> None:
        toks = self.toks
        n = len(toks)
        # structs first (a field's type may be a struct declared later? no: GLSL declares first)
        for i, t in enumerate(toks):
            if t.text == "struct" and i + 2 < n and toks[i + 1].kind == "ident" and \
                    toks[i + 2].text == "{":
                fields: dict[str, Type] = {}
                k = i + 3
                while k < n and toks[k].text != "}":
                    while k < n and toks[k].text in _QUALIFIERS:
                        k += 1
                    ftype = toks[k].text if k < n else ""
                    k += 1
                    while k < n and toks[k].kind == "ident":
                        name = toks[k].text
                        k += 1
                        arr = k < n and toks[k].text == "["
                        while k < n and toks[k].text == "[":
                            k = self.close(k) + 1
                        fields[name] = Type(ftype, arr)
                        if k < n and toks[k].text == ",":
                            k += 1
                    if k < n and toks[k].text == ";":
                        k += 1
                    else:
                        break
                self.structs[toks[i + 1].text] = fields
        depth = 0
        i = 0
        while i < n:
            t = toks[i]
            if t.text == "{":
                depth += 1
            elif t.text == "}":
                depth -= 1
            if t.kind == "ident" and self.is_type(t.text) and (
                    i == 0 or toks[i - 1].text not in (".", "struct")):
                j = i + 1
                type_array = j < n and toks[j].text == "["
                if type_array:
                    j = self.close(j) + 1
                if j < n and toks[j].kind == "ident" and not self.is_type(toks[j].text):
                    if j + 1 < n and toks[j + 1].text == "(":
                        if depth == 0:
                            self.functions.setdefault(toks[j].text, Type(t.text, type_array))
                            self._params(j + 1)
                        i = j + 1
                        continue
                    self._declarators(i, j, Type(t.text, type_array))
            i += 1

    def _declarators(self, type_at: int, j: int, base: Type) -> None:
        toks = self.toks
        n = len(toks)
        scope = self.scope_at(toks[type_at].start)
        while j < n and toks[j].kind == "ident":
            name_tok = toks[j]
            k = j + 1
            arr = base.array
            if k < n and toks[k].text == "[":
                arr = True
                while k < n and toks[k].text == "[":
                    k = self.close(k) + 1
            self.decls.setdefault(name_tok.text, []).append(
                _Decl(name_tok.text, Type(base.name, arr), name_tok.start, scope))
            if k < n and toks[k].text == "=":
                k = _skip(toks, k + 1)
            if k < n and toks[k].text == "," and k + 1 < n and toks[k + 1].kind == "ident" \
                    and not (k + 2 < n and toks[k + 2].text == "("):
                j = k + 1
                continue
            break

    def _params(self, open_: int) -> None:
        """Parameters of the function whose ``(`` is at ``open_``, scoped to its body."""
        toks = self.toks
        close = self.close(open_)
        if close + 1 >= len(toks) or toks[close + 1].text != "{":
            return
        body = self.close(close + 1)
        scope = (toks[close + 1].start, toks[body].start)
        k = open_ + 1
        while k < close:
            while k < close and toks[k].text in _QUALIFIERS:
                k += 1
            if k + 1 < close and toks[k].kind == "ident" and toks[k + 1].kind == "ident":
                arr = k + 2 < close and toks[k + 2].text == "["
                self.decls.setdefault(toks[k + 1].text, []).append(
                    _Decl(toks[k + 1].text, Type(toks[k].text, arr), toks[k + 1].start, scope))
            while k < close and toks[k].text != ",":
                k += 1
            k += 1

    def lookup(self, name: str, offset: int) -> Type | None:
        best = None
        for d in self.decls.get(name, ()):
            if d.offset <= offset and d.scope[0] <= offset <= d.scope[1]:
                if best is None or d.scope[0] >= best.scope[0]:
                    best = d
        return best.type if best else None

    # -- operands ------------------------------------------------------------------------
    def operand(self, lo: int, hi: int) -> Type | None:
        """The type of the expression made of tokens ``lo`` to ``hi`` (exclusive), or None."""
        toks = self.toks
        while hi - lo >= 2 and toks[lo].text == "(" and self.close(lo) == hi - 1:
            lo, hi = lo + 1, hi - 1
        if lo >= hi:
            return None
        t = toks[lo]
        if t.kind != "ident":
            return None
        k = lo + 1
        # constructor / call
        if self.is_type(t.text) and k < hi and toks[k].text == "[":
            k = self.close(k) + 1
            if k < hi and toks[k].text == "(" and self.close(k) == hi - 1:
                return Type(t.text, True)
            return None
        if k < hi and toks[k].text == "(":
            end = self.close(k)
            if t.text in self.structs:
                cur: Type | None = Type(t.text)
            elif t.text in self.functions:
                cur = self.functions[t.text]
            elif builtin_zero(t.text) is not None:
                cur = Type(t.text)
            else:
                return None
            k = end + 1
        else:
            cur = self.lookup(t.text, t.start)
        # member and index chain
        while cur is not None and k < hi:
            x = toks[k].text
            if x == "[":
                k = self.close(k) + 1
                cur = Type(cur.name) if cur.array else None  # vector/matrix element: unknown
            elif x == "." and k + 1 < hi and toks[k + 1].kind == "ident":
                if cur.array:
                    return None  # .length()
                fields = self.structs.get(cur.name)
                if fields is not None:
                    cur = fields.get(toks[k + 1].text)
                else:
                    cur = _swizzle(cur.name, toks[k + 1].text)
                k += 2
            else:
                return None
        return cur

    def contains_array(self, t: Type, depth: int = 0) -> bool:
        if t.array:
            return True
        if depth > 8 or t.name not in self.structs:
            return False
        return any(self.contains_array(f, depth + 1) for f in self.structs[t.name].values())


_VEC_RE = re.compile(r"^([biu]?)vec([234])$")
_SWIZZLE_RE = re.compile(r"^(?:[xyzw]{1,4}|[rgba]{1,4}|[stpq]{1,4})$")


def _swizzle(vector: str, sw: str) -> Type | None:
    """The type of ``v.sw`` for a vector type ``vector``."""
    m = _VEC_RE.match(vector)
    if m is None or not _SWIZZLE_RE.match(sw):
        return None
    scalar = {"": "float", "i": "int", "u": "uint", "b": "bool"}[m.group(1)]
    return Type(scalar if len(sw) == 1 else f"{m.group(1)}vec{len(sw)}")


def typer_of(a: Analysis) -> Typer:
    """The pass's :class:`Typer`, made once per analysis (three rules read it)."""
    t = a.__dict__.get("_typer")
    if t is None:
        t = a.__dict__["_typer"] = Typer(a)
    return t


def _skip(toks: list[Token], k: int) -> int:
    return expression_end(toks, k)


def _operand_end(toks: list[Token], k: int, stop_colon: bool) -> int:
    """End (exclusive) of a ternary operand starting at ``k``."""
    level = 0
    nested = 0
    while k < len(toks):
        x = toks[k].text
        if x in "([{":
            level += 1
        elif x in ")]}":
            if level == 0:
                return k
            level -= 1
        elif level == 0:
            if x == "?":
                nested += 1
            elif x == ":":
                if not nested:
                    return k
                nested -= 1
            elif x in (",", ";") or (x in ("=", "+=", "-=", "*=", "/=") and not stop_colon):
                return k
        k += 1
    return k


def ternaries(typer: Typer) -> list[tuple[int, str]]:
    """(offset of ``?``, what) for each ``?:`` whose operands are structs, arrays or void."""
    toks = typer.toks
    out = []
    for i, t in enumerate(toks):
        if t.text != "?":
            continue
        colon = _operand_end(toks, i + 1, True)
        if colon >= len(toks) or toks[colon].text != ":":
            continue
        end = _operand_end(toks, colon + 1, False)
        for lo, hi in ((i + 1, colon), (colon + 1, end)):
            ty = typer.operand(lo, hi)
            if ty is None:
                continue
            if ty.array:
                out.append((t.start, "arrays"))
            elif ty.name in typer.structs:
                out.append((t.start, "structures"))
            elif ty.name == "void":
                out.append((t.start, "void"))
            else:
                continue
            break
    return out


#: (no ``\b`` before ``void``: it would cost the regex its fast search for the word, 50x here;
#: a name found inside a longer word only makes the gate pass more often)
_VOID_FUNCTION_RE = re.compile(r"void\s+([A-Za-z_]\w*)\s*\(")


def may_have_odd_operands(code: str, *, any_struct: bool = True) -> bool:
    """Whether an operand in ``code`` (a pass's ``active`` text) could be a struct, an array
    or void, the types :func:`ternaries` looks for, judged from the text alone (so the
    :class:`Typer` is made only where one could be): the typer takes a struct from a
    ``struct`` declaration, an array from ``[``, void from a call of a function declared
    ``void`` (``mainImage``, named once, is never one). ``any_struct=False`` for
    :func:`sequences`, to which a struct matters only if it holds an array: ``[`` again."""
    if "[" in code or (any_struct and "struct" in code):
        return True
    return any(code.count(name) > 1 for name in _VOID_FUNCTION_RE.findall(code))


_ID_CHARS = frozenset("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789_")
_SPACE = frozenset(" \t\r\n\f\v")
_BRACKET_RE = re.compile(r"[()\[\]{},]")


def may_have_sequences(code: str) -> bool:
    """Whether :func:`sequences` could find anything in ``code`` (a pass's ``active`` text),
    judged from the text alone, so the :class:`Typer` (which tokenizes the whole pass: ~3 ms,
    twice what glslang takes to compile it) is made only where it could. A superset of the
    parentheses it reads: every ``(`` not after ``]`` or an identifier (a control keyword
    aside), holding a comma outside any inner bracket."""
    if "," not in code:
        return False
    find = code.find
    i = find("(")
    while i != -1:
        k = i - 1
        while k >= 0 and code[k] in _SPACE:
            k -= 1
        grouping = True
        if k >= 0 and code[k] == "]":
            grouping = False
        elif k >= 0 and code[k] in _ID_CHARS:
            s = k
            while s > 0 and code[s - 1] in _ID_CHARS:
                s -= 1
            word = code[s:k + 1]  # an identifier, unless a number ends there
            grouping = word in _CONTROL or not (word[0].isalpha() or word[0] == "_")
        if grouping:
            comma = find(",", i + 1)
            if comma == -1:
                return False  # no comma after this one: none in any later either
            close = find(")", i + 1)
            if close == -1 or comma < close or any(find(b, i + 1, close) != -1 for b in "([{"):
                if _comma_inside(code, i):
                    return True
        i = find("(", i + 1)
    return False


def _comma_inside(code: str, i: int) -> bool:
    """Whether the brackets opening at ``i`` hold a comma outside any inner bracket (or are
    never closed: then, to be safe, yes)."""
    level = 0
    for m in _BRACKET_RE.finditer(code, i + 1):
        c = m.group()
        if c in "([{":
            level += 1
        elif c in ")]}":
            if level == 0:
                return False
            level -= 1
        elif level == 0:
            return True
    return True


def sequences(typer: Typer) -> list[tuple[int, str]]:
    """(offset of ``,``, what) for each comma operator with a void, array or array-holding
    struct operand, in parentheses that are not a call's or a constructor's, and in ``for``
    headers."""
    toks = typer.toks
    out = []
    for i, t in enumerate(toks):
        if t.text != "(":
            continue
        prev = toks[i - 1] if i else None
        if prev is not None and (prev.text == "]" or (
                prev.kind == "ident" and prev.text not in _CONTROL)):
            continue  # a call, a constructor or a function header
        close = typer.close(i)
        parts: list[tuple[int, int]] = []
        level, lo = 0, i + 1
        commas: list[int] = []
        for k in range(i + 1, close):
            x = toks[k].text
            if x in "([{":
                level += 1
            elif x in ")]}":
                level -= 1
            elif level == 0 and x in (",", ";"):
                parts.append((lo, k))
                if x == ",":
                    commas.append(k)
                lo = k + 1
        parts.append((lo, close))
        if not commas:
            continue
        if prev is not None and prev.text == "for":
            # only the init and increment clauses' commas are operators; an init that is a
            # declaration (`int i = 0, j = 0`) has declarators, not a sequence
            first = toks[i + 1] if i + 1 < close else None
            if first is not None and typer.is_type(first.text):
                parts = [p for p in parts if p[0] > next(
                    (k for k in range(i + 1, close) if toks[k].text == ";"), close)]
        for lo, hi in parts:
            ty = typer.operand(lo, hi)
            if ty is None:
                continue
            what = None
            if ty.name == "void" and not ty.array:
                what = "void"
            elif ty.array:
                what = "arrays"
            elif ty.name in typer.structs and typer.contains_array(ty):
                what = "structs containing arrays"
            if what:
                comma = next((c for c in commas if c >= hi), commas[-1])
                out.append((toks[comma].start, what))
                break
    return out


def switch_labels(typer: Typer) -> list[tuple[int, str, str]]:
    """(offset of the label, label type, switch type) for each ``case`` whose integer type
    differs from its ``switch``'s (``int`` against ``uint``); and (offset of the expression, "",
    its type) for a ``switch`` on something else than an integer scalar."""
    toks = typer.toks
    out = []
    for i, t in enumerate(toks):
        if t.text != "switch" or i + 1 >= len(toks) or toks[i + 1].text != "(":
            continue
        close = typer.close(i + 1)
        st = _scalar(typer, i + 2, close)
        if st is None:
            ty = typer.operand(i + 2, close)
            if ty is not None and (ty.array or ty.name not in ("int", "uint")) and \
                    close > i + 2:
                out.append((toks[i + 2].start, "", ty.name + ("[]" if ty.array else "")))
            continue
        if close + 1 >= len(toks) or toks[close + 1].text != "{":
            continue
        body_end = typer.close(close + 1)
        level = 0
        for k in range(close + 2, body_end):
            x = toks[k].text
            if x == "{":
                level += 1
            elif x == "}":
                level -= 1
            elif x == "switch":
                level += 100  # a nested switch: its labels are its own
            if x != "case" or level:
                continue
            colon = next((c for c in range(k + 1, body_end) if toks[c].text == ":"), None)
            if colon is None:
                continue
            lt = _scalar(typer, k + 1, colon)
            if lt is not None and lt != st:
                out.append((toks[k + 1].start, lt, st))
    return out


def _scalar(typer: Typer, lo: int, hi: int) -> str | None:
    """``int`` or ``uint`` for an integer expression we can type, else None."""
    toks = typer.toks
    if hi - lo == 2 and toks[lo].text == "-":
        lo += 1
    if hi - lo == 1 and toks[lo].kind == "number":
        x = toks[lo].text
        if "." in x or ("e" in x.lower() and not x.lower().startswith("0x")):
            return None
        return "uint" if x.lower().endswith("u") else "int"
    ty = typer.operand(lo, hi)
    if ty is None or ty.array or ty.name not in ("int", "uint"):
        return None
    return ty.name
