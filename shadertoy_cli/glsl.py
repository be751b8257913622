"""A small GLSL tokenizer, and the rewrite that zero-initialises uninitialised variables.

WebGL guarantees a shader never sees leftover memory: Chrome's ANGLE initialises every local
variable the code leaves uninitialised to zero, and many community shaders depend on it
(SHADERTOY.md section 7). A desktop driver leaves them undefined, so we add the initialisers in
the source. Zero is always a legal value of an undefined variable, so the rewrite can only make a
render closer to the site's, never wrong.

The rewrite inserts text on the line where the declaration is and never adds or removes a line,
so line numbers stay valid; the columns it shifts are recorded for mapping messages back.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

_TOKEN_RE = re.compile(
    r"""
    (?P<ws>[ \t\r\f\v]+)
  | (?P<nl>\n)
  | (?P<lcomment>//[^\n]*)
  | (?P<bcomment>/\*.*?(?:\*/|\Z))
  | (?P<number>(?:\d+\.\d*|\.\d+|\d+)(?:[eE][+-]?\d+)?[uUfF]?|0[xX][0-9a-fA-F]+[uU]?)
  | (?P<ident>[A-Za-z_][A-Za-z0-9_]*)
  | (?P<punct>\+\+|--|<<=|>>=|<<|>>|<=|>=|==|!=|&&|\|\||\^\^|[-+*/%&|^]=|[{}()\[\];,.=<>!~?:+\-*/%&|^])
  | (?P<other>.)
    """,
    re.VERBOSE | re.DOTALL,
)


@dataclass(frozen=True)
class Token:
    kind: str  # ident | number | punct | other | pp (a whole preprocessor line)
    text: str
    start: int  # offset in the source
    line: int  # 1-based


def tokenize(code: str) -> list[Token]:
    """Significant tokens of ``code``: comments and whitespace dropped, each preprocessor
    directive (with its continuation lines) kept as one ``pp`` token."""
    tokens: list[Token] = []
    line = 1
    pos = 0
    at_line_start = True
    n = len(code)
    while pos < n:
        if at_line_start:
            m = re.compile(r"[ \t]*#").match(code, pos)
            if m:
                end = pos
                while True:
                    nl = code.find("\n", end)
                    if nl == -1:
                        end = n
                        break
                    if code[nl - 1] == "\\" or code[nl - 2 : nl] == "\\\r":
                        end = nl + 1
                        continue
                    end = nl
                    break
                text = code[pos:end]
                tokens.append(Token("pp", text, pos, line))
                line += text.count("\n")
                pos = end
                continue
        m = _TOKEN_RE.match(code, pos)
        assert m is not None
        kind = m.lastgroup or "other"
        text = m.group()
        if kind == "nl":
            at_line_start = True
            line += 1
        elif kind in ("ws", "bcomment", "lcomment"):
            line += text.count("\n")
            if kind == "bcomment" and "\n" in text:
                at_line_start = False
        else:
            at_line_start = False
            tokens.append(Token(kind, text, pos, line))
        pos = m.end()
    return tokens


_COMMENT_RE = re.compile(r"//[^\n]*|/\*.*?(?:\*/|\Z)", re.DOTALL)


def blank_text(text: str) -> str:
    """``text`` as spaces, its newlines kept."""
    if "\n" not in text:
        return " " * len(text)
    return "\n".join(" " * len(x) for x in text.split("\n"))


def expression_end(toks: list[Token], k: int) -> int:
    """The index of the ``,``, ``;`` or unmatched closing bracket that ends the expression
    starting at token ``k`` (``len(toks)`` if none does)."""
    level = 0
    while k < len(toks):
        x = toks[k].text
        if x in "([{":
            level += 1
        elif x in ")]}":
            if level == 0:
                return k
            level -= 1
        elif level == 0 and x in (",", ";"):
            return k
        k += 1
    return k


def blank_comments(code: str) -> str:
    """``code`` with every comment replaced by spaces: lines, columns and length are kept, so
    an offset in the result is an offset in ``code``. An unclosed ``/*`` runs to the end."""
    if "/" not in code:
        return code
    parts: list[str] = []
    prev = 0
    for m in _COMMENT_RE.finditer(code):
        parts.append(code[prev:m.start()])
        parts.append(blank_text(m.group()))
        prev = m.end()
    parts.append(code[prev:])
    return "".join(parts)


_DEFINE_RE = re.compile(r"^[ \t]*#[ \t]*define[ \t]+([A-Za-z_]\w*)(?![\w(])[ \t]*(.*)$", re.M)
_WORD_RE = re.compile(r"[A-Za-z_]\w*")


def object_macros(code: str) -> dict[str, str]:
    """The object-like macros ``code`` defines (``#define NAME replacement``), last one wins."""
    return {m.group(1): m.group(2).strip() for m in _DEFINE_RE.finditer(code)}


def expand_object_macros(code: str, macros: dict[str, str] | None = None
                         ) -> tuple[str, list[int]]:
    """``code`` outside its directive lines with object-like macros expanded as the
    preprocessor would (a macro is not expanded again inside its own expansion), and for each
    character of the result the offset in ``code`` it comes from (a replacement's characters
    come from the name it replaced). Function-like macros are left alone."""
    macros = object_macros(code) if macros is None else macros
    origin = list(range(len(code)))
    if not macros:
        return code, origin

    def expand(text: str, where: list[int], active: frozenset[str]) -> tuple[str, list[int]]:
        out: list[str] = []
        pos_out: list[int] = []
        prev = 0
        for m in _WORD_RE.finditer(text):
            name = m.group()
            if name not in macros or name in active:
                continue
            out.append(text[prev:m.start()])
            pos_out += where[prev:m.start()]
            body, body_where = expand(macros[name], [where[m.start()]] * len(macros[name]),
                                      active | {name})
            out.append(body)
            pos_out += body_where
            prev = m.end()
        out.append(text[prev:])
        pos_out += where[prev:]
        return "".join(out), pos_out

    parts: list[str] = []
    where: list[int] = []
    for line in re.finditer(r"[^\n]*\n?", code):
        if not line.group():
            continue
        if re.match(r"[ \t]*#", line.group()):
            parts.append(line.group())
            where += origin[line.start():line.end()]
        else:
            t, w = expand(line.group(), origin[line.start():line.end()], frozenset())
            parts.append(t)
            where += w
    return "".join(parts), where


# --- types and their zero values -------------------------------------------------------------

_SCALAR_ZERO = {"float": "0.0", "int": "0", "uint": "0u", "bool": "false"}
_VEC_RE = re.compile(r"^([biu]?)vec([234])$")
_MAT_RE = re.compile(r"^mat([234])(?:x([234]))?$")
_QUALIFIERS = {"highp", "mediump", "lowp", "precise", "invariant", "flat", "smooth",
               "centroid"}
_SKIP_QUALIFIERS = {"const", "uniform", "in", "out", "inout", "attribute", "varying", "buffer",
                    "shared", "layout"}
_PARAM_QUALIFIERS = {"in", "out", "inout", "const"}
_STATEMENT_KEYWORDS = {"return", "if", "else", "for", "while", "do", "switch", "case",
                       "default", "break", "continue", "discard", "struct", "precision"}


def builtin_zero(type_name: str) -> str | None:
    if type_name in _SCALAR_ZERO:
        return _SCALAR_ZERO[type_name]
    m = _VEC_RE.match(type_name)
    if m:
        inner = {"": "0.0", "i": "0", "u": "0u", "b": "false"}[m.group(1)]
        return f"{type_name}({inner})"
    if _MAT_RE.match(type_name):
        return f"{type_name}(0.0)"
    return None


@dataclass
class _Field:
    type_name: str
    array: str | None


@dataclass(frozen=True)
class Insertion:
    offset: int  # where in the original code the text goes
    text: str
    line: int


class _ZeroInit:
    def __init__(self, code: str, values: bool = True):
        self.code = code
        #: add zero values (False: only the rewrites Mesa needs to compile what ANGLE does)
        self.values = values
        self.anon = 0
        self.toks = tokenize(code)
        self.structs: dict[str, list[_Field]] = {}
        self.int_consts: dict[str, int] = {}
        self.insertions: list[Insertion] = []
        #: return type of the function header just seen at file scope (until its '{' or ';')
        self.pending_return: str | None = None

    # zero value of a type, or None when we cannot build one
    def zero(self, type_name: str, array: str | None = None, depth: int = 0) -> str | None:
        if depth > 8:
            return None
        if array is not None:
            count = self.array_len(array)
            if count is None or count > 64:
                return None
            elem = self.zero(type_name, None, depth + 1)
            if elem is None:
                return None
            return f"{type_name}[{count}](" + ", ".join([elem] * count) + ")"
        z = builtin_zero(type_name)
        if z is not None:
            return z
        fields = self.structs.get(type_name)
        if not fields:
            return None
        parts = [self.zero(f.type_name, f.array, depth + 1) for f in fields]
        if any(p is None for p in parts):
            return None
        return f"{type_name}(" + ", ".join(parts) + ")"  # type: ignore[arg-type]

    def array_len(self, expr: str) -> int | None:
        expr = expr.strip()
        if re.fullmatch(r"\d+[uU]?", expr):
            return int(expr.rstrip("uU"))
        return self.int_consts.get(expr)

    def is_type(self, text: str) -> bool:
        return builtin_zero(text) is not None or text in self.structs

    def run(self) -> list[Insertion]:
        toks = self.toks
        i = 0
        n = len(toks)
        depth = 0  # brace depth
        paren = 0
        stmt_start = True
        pending_out_params: list[tuple[str, str | None, str]] = []  # for the next '{'
        body_return: str | None = None  # return type of the function whose body we are in
        last_statement = ""  # first token of the body's latest top-level statement
        while i < n:
            t = toks[i]
            if stmt_start and depth == 1 and paren == 0 and t.kind != "pp" and t.text != "}":
                last_statement = t.text
            if t.kind == "pp":
                m = re.match(r"\s*#\s*define\s+(\w+)\s+(\d+)\s*$", t.text)
                if m:
                    self.int_consts[m.group(1)] = int(m.group(2))
                i += 1
                continue
            if stmt_start and paren == 0:
                j = self.try_statement(i, depth, pending_out_params)
                if j is not None and j > i:
                    i = j
                    stmt_start = True
                    continue
            stmt_start = False
            if t.text == "(":
                paren += 1
            elif t.text == ")":
                paren = max(0, paren - 1)
            elif t.text == "{":
                if depth == 0:
                    body_return, self.pending_return = self.pending_return, None
                    last_statement = ""
                depth += 1
                stmt_start = True
                if pending_out_params and self.values:
                    for name, arr, ty in pending_out_params:
                        z = self.zero(ty, arr)
                        if z is not None:
                            self.insert_after(t, f" {name} = {z};")
                    pending_out_params = []
            elif t.text == "}":
                depth = max(0, depth - 1)
                stmt_start = True
                if depth == 0 and body_return is not None:
                    # ANGLE adds a default return to a non-void function whose body does not
                    # end in one, so it returns zero in WebGL instead of garbage
                    z = self.zero(body_return) if last_statement != "return" and \
                        self.values else None
                    if z is not None:
                        self.insertions.append(Insertion(t.start, f"return {z}; ", t.line))
                    body_return = None
            elif t.text == ";":
                stmt_start = True
                pending_out_params = []
                if paren == 0:
                    self.pending_return = None
            i += 1
        return self.insertions

    def insert_after(self, tok: Token, text: str) -> None:
        self.insertions.append(Insertion(tok.start + len(tok.text), text, tok.line))

    def skip_brackets(self, i: int) -> tuple[int, str | None]:
        """If toks[i] is '[', return (index after ']', inner text)."""
        toks = self.toks
        if i < len(toks) and toks[i].text == "[":
            level = 0
            j = i
            while j < len(toks):
                if toks[j].text == "[":
                    level += 1
                elif toks[j].text == "]":
                    level -= 1
                    if level == 0:
                        inner = self.code[toks[i].start + 1 : toks[j].start]
                        return j + 1, inner
                j += 1
        return i, None

    def try_statement(self, i: int, depth: int, pending: list) -> int | None:
        """Recognise a declaration (or struct / function header) starting at token i.

        Returns the index just past what was handled, or None when it is not one."""
        toks = self.toks
        n = len(toks)
        j = i
        skip = False
        while j < n and toks[j].kind == "ident" and (
            toks[j].text in _QUALIFIERS or toks[j].text in _SKIP_QUALIFIERS
        ):
            if toks[j].text in _SKIP_QUALIFIERS:
                skip = True
            if toks[j].text == "layout":
                if j + 1 >= n or toks[j + 1].text != "(":
                    return None
                j = self.skip_initializer(j + 2)  # to the layout's ')'
            j += 1
        if j >= n:
            return None
        t = toks[j]
        if t.text == "struct":
            return self.parse_struct(j, skip, depth, pending)
        if skip and t.kind == "ident" and j + 1 < n and toks[j + 1].text == "{":
            # an interface block (`uniform Block { ... } name;`): its members take no values
            k = j + 1
            level = 0
            while k < n:
                level += {"{": 1, "}": -1}.get(toks[k].text, 0)
                if level == 0:
                    break
                k += 1
            while k < n and toks[k].text != ";":
                k += 1
            return k + 1
        if t.text == "void" and depth == 0 and j + 2 < n and toks[j + 2].text == "(":
            self.collect_out_params(j + 2, pending)
            return None
        if t.kind != "ident" or t.text in _STATEMENT_KEYWORDS or not self.is_type(t.text):
            return None
        type_name = t.text
        j += 1
        # `float[3] a;` style or a constructor expression: leave alone
        if j >= n or toks[j].kind != "ident":
            return None
        # function definition / prototype?
        if j + 1 < n and toks[j + 1].text == "(":
            if depth == 0:
                self.collect_out_params(j + 1, pending)
                self.pending_return = type_name
            return None
        # declarators
        while j < n and toks[j].kind == "ident":
            name_at = j
            j += 1
            j, array = self.skip_brackets(j)
            last = toks[j - 1]
            if j < n and toks[j].text == "=":
                j = self.skip_initializer(j + 1)
                if skip and toks[i].text == "const" and array is None and type_name == "int":
                    self.note_int_const(name_at)
            elif not skip and self.values:
                z = self.zero(type_name, array)
                if z is not None:
                    self.insert_after(last, f" = {z}")
            if j < n and toks[j].text == ",":
                j += 1
                continue
            break
        if j < n and toks[j].text == ";":
            return j + 1
        return None

    def note_int_const(self, name_at: int) -> None:
        """Remember ``const int N = <literal>;`` so ``float a[N];`` can be zeroed."""
        toks = self.toks
        if name_at + 3 < len(toks) and toks[name_at + 1].text == "=" and \
                toks[name_at + 2].kind == "number" and toks[name_at + 3].text in (";", ","):
            try:
                self.int_consts[toks[name_at].text] = int(toks[name_at + 2].text)
            except ValueError:
                pass

    def skip_initializer(self, j: int) -> int:
        return expression_end(self.toks, j)

    def parse_struct(self, j: int, skip: bool = False, depth: int = 0,
                     pending: list | None = None) -> int | None:
        """``struct [S] { fields } [declarators | f(...)]`` starting at token ``j``."""
        toks = self.toks
        n = len(toks)
        anonymous = j + 1 < n and toks[j + 1].text == "{"
        if anonymous:
            name = f"_st_anon{self.anon}"
            self.anon += 1
            brace = j + 1
        elif j + 2 < n and toks[j + 1].kind == "ident" and toks[j + 2].text == "{":
            name = toks[j + 1].text
            brace = j + 2
        else:
            return None
        fields: list[_Field] = []
        k = brace + 1
        while k < n and toks[k].text != "}":
            while k < n and toks[k].text in _QUALIFIERS:
                k += 1
            if k >= n:
                return None
            ftype = toks[k].text
            k += 1
            while k < n and toks[k].kind == "ident":
                k += 1
                k, arr = self.skip_brackets(k)
                fields.append(_Field(ftype, arr))
                if k < n and toks[k].text == ",":
                    k += 1
            if k < n and toks[k].text == ";":
                k += 1
            else:
                return None
        if k >= n:
            return None
        self.structs[name] = fields
        close = toks[k]
        k += 1
        named = False

        def give_name() -> None:  # an anonymous struct gets a name where one is needed
            nonlocal named
            if anonymous and not named:
                self.insert_after(toks[j], f" {name}")
                named = True

        if k + 1 < n and toks[k].kind == "ident" and toks[k + 1].text == "(":
            # `struct R {...} f(...)`: a function returning the struct it defines; ANGLE
            # accepts it, Mesa does not: define the struct on its own, then `R f(...)`
            give_name()
            self.insert_after(close, f"; {name}")
            if depth == 0 and pending is not None:
                self.collect_out_params(k + 1, pending)
                self.pending_return = name
            return k + 1
        # declarators after the brace: zero-initialised like any variable (ANGLE does)
        while k < n and toks[k].kind == "ident":
            k += 1
            k, array = self.skip_brackets(k)
            if k < n and toks[k].text == "=":
                k = self.skip_initializer(k + 1)
            elif not skip and self.values:
                z = self.zero(name, array)
                if z is not None:
                    give_name()
                    self.insert_after(toks[k - 1], f" = {z}")
            if k < n and toks[k].text == ",":
                k += 1
        while k < n and toks[k].text != ";":
            k += 1
        return k + 1

    def collect_out_params(self, j: int, pending: list) -> None:
        """Parameters qualified ``out`` (not inout) of a function header starting at '('."""
        toks = self.toks
        pending.clear()
        k = j + 1
        params: list[list[Token]] = [[]]
        level = 0
        while k < len(toks):
            x = toks[k].text
            if x == "(":
                level += 1
            elif x == ")":
                if level == 0:
                    break
                level -= 1
            if x == "," and level == 0:
                params.append([])
            else:
                params[-1].append(toks[k])
            k += 1
        if k + 1 >= len(toks) or toks[k + 1].text != "{":
            return
        for index, p in enumerate(params):
            words = [t.text for t in p]
            rest = [w for w in words if w not in _QUALIFIERS and w not in _PARAM_QUALIFIERS]
            if len(rest) == 1 and self.is_type(rest[0]):
                # an unnamed parameter in a definition: ANGLE accepts it, Mesa does not
                # ("formal parameter lacks a name"); the body cannot use it, so name it
                name = f"_st_unnamed{index}"
                self.insert_after(p[-1], f" {name}")
                rest.append(name)
            if "out" not in words:
                continue
            if len(rest) >= 2 and self.is_type(rest[0]):
                array = None
                if "[" in rest:
                    a = rest.index("[")
                    array = "".join(rest[a + 1 : rest.index("]")]) if "]" in rest else None
                    if array is None:
                        continue
                pending.append((rest[1], array, rest[0]))


def zero_init_insertions(code: str, values: bool = True) -> list[Insertion]:
    """The insertions that zero every uninitialised variable we can type (``values``), and
    those Mesa needs to compile what ANGLE accepts (always): names for unnamed parameters,
    a struct defined in a function's return type split from the function."""
    return _ZeroInit(code, values).run()


def apply_insertions(code: str, insertions: list[Insertion]) -> tuple[str, list[Insertion]]:
    """``code`` with ``insertions`` made, and them sorted by offset (equal offsets keep their
    order in the list)."""
    if not insertions:
        return code, []
    ordered = sorted(insertions, key=lambda x: x.offset)
    out = []
    prev = 0
    for ins in ordered:
        out.append(code[prev : ins.offset])
        out.append(ins.text)
        prev = ins.offset
    out.append(code[prev:])
    return "".join(out), ordered


def zero_init(code: str) -> tuple[str, list[Insertion]]:
    """``code`` with zero initialisers added to every uninitialised variable we can type.

    Returns the new code and the insertions made (for column mapping). Never changes the number
    of lines."""
    return apply_insertions(code, zero_init_insertions(code))
