"""ANGLE's limits that WebGL enforces and desktop compilers do not (ST012-ST014).

- ST012, :func:`complexity`: a statement whose AST is deeper than ``MaxExpressionComplexity``
  (256; the site says ``Expression too complex.``), by precedence climbing over the statement;
- ST013, :func:`call_depth`: a chain of calls deeper than ``MaxCallStackDepth`` (256; ``Call
  stack too deep``);
- ST014, :func:`variable_sizes`: a private variable of 64 KiB or more (``Size of declared
  private variable exceeds implementation-defined limit``).

Each computes a lower bound of ANGLE's figure and reports only what certainly exceeds it.
"""

from __future__ import annotations

import dataclasses
import itertools
import re
import sys

from shadertoy_cli.checks.analysis import BRACE_RE, Analysis
from shadertoy_cli.errors import Diagnostic
from shadertoy_cli.passes import ENTRY_POINTS
from shadertoy_cli.checks.preprocessor import PREDEFINED_MACROS, Undecidable, evaluate

# (no leading \b in patterns run over whole files: it defeats re's literal-prefix search)
_CALL_RE = re.compile(r"([A-Za-z_]\w*)\s*\(")
_CONST_STMT_RE = re.compile(r"const\b[^;{}]*")
_IDENT_RE = re.compile(r"[A-Za-z_]\w*")
_STRUCT_RE = re.compile(r"struct\s+([A-Za-z_]\w*)")
_BLOCK_KEYWORD_RE = re.compile(r"\b(?:else|do)\Z")

#: ANGLE's ``MaxExpressionComplexity`` (the AST depth, the root block at 0) and
#: ``MaxCallStackDepth`` in WebGL; a private variable must be smaller than 64 KiB
MAX_AST_DEPTH = 256
MAX_CALL_DEPTH = 256
MAX_VARIABLE_BYTES = 64 * 1024
#: statements shorter than this (non-blank characters) are not parsed for their depth
_LONG_STATEMENT = 200
_AT_LEAST_LONG = _LONG_STATEMENT.__le__
_SEGMENT_RE = re.compile(r"[^;{}]+")
_EXPR_TOKEN_RE = re.compile(
    r"(0[xX][0-9a-fA-F]+[uU]?|\d+\.?\d*(?:[eE][+-]?\d+)?[fFuU]?|\.\d+(?:[eE][+-]?\d+)?[fF]?)"
    r"|([A-Za-z_]\w*)"
    r"|(<<=|>>=|\+\+|--|<<|>>|<=|>=|==|!=|&&|\|\||\^\^|[-+*/%&|^]=|[-+*/%<>=!~&|^?:.,()\[\]])")
_SWIZZLE_RE = re.compile(r"[xyzw]{1,4}|[rgba]{1,4}|[stpq]{1,4}")
_BASIC_TYPES = {
    "float": 1, "int": 1, "uint": 1, "bool": 1,
    "vec2": 2, "ivec2": 2, "uvec2": 2, "bvec2": 2, "vec3": 3, "ivec3": 3, "uvec3": 3,
    "bvec3": 3, "vec4": 4, "ivec4": 4, "uvec4": 4, "bvec4": 4,
    "mat2": 4, "mat2x2": 4, "mat3": 9, "mat3x3": 9, "mat4": 16, "mat4x4": 16,
    "mat2x3": 6, "mat3x2": 6, "mat2x4": 8, "mat4x2": 8, "mat3x4": 12, "mat4x3": 12,
}
_QUALIFIERS = {"const", "highp", "mediump", "lowp", "in", "out", "inout", "uniform", "flat",
               "smooth", "centroid", "invariant", "precise"}
_ASSIGN_OPS = {"=", "+=", "-=", "*=", "/=", "%=", "<<=", ">>=", "&=", "^=", "|="}
#: binary operators: precedence (higher binds tighter); assignments are right-associative
_BINARY_PREC = {",": 1, **{op: 2 for op in _ASSIGN_OPS}, "||": 4, "^^": 5, "&&": 6, "|": 7,
                "^": 8, "&": 9, "==": 10, "!=": 10, "<": 11, ">": 11, "<=": 11, ">=": 11,
                "<<": 12, ">>": 12, "+": 13, "-": 13, "*": 14, "/": 14, "%": 14}


class _Unparsable(Exception):
    """Code the depth parser does not model (a macro, an unknown construct): not reported."""


@dataclasses.dataclass(frozen=True)
class _Node:
    """A parsed subexpression: a lower bound of its height in ANGLE's AST (a leaf is 1),
    whether it may be folded to a constant, whether it is a swizzle (ANGLE merges a swizzle
    of a swizzle) and whether it certainly has side effects (ANGLE drops a comma's left side
    without them)."""

    height: int
    const: bool = False
    swizzle: bool = False
    effects: bool = False


_CONST_LEAF = _Node(1, True)


class _DepthParser:
    """Precedence climbing over one statement's tokens, computing :class:`_Node`s.

    Lower bounds only: a subtree whose leaves may all be constants counts as one (folded)
    node, a swizzle of several components as none (it may be a no-op), unary ``+`` as none."""

    def __init__(self, toks: list[tuple[str, str]], ctx: _DepthContext):
        self.toks = toks
        self.i = 0
        self.ctx = ctx

    def peek(self, k: int = 0) -> tuple[str, str]:
        j = self.i + k
        return self.toks[j] if j < len(self.toks) else ("", "")

    def take(self, text: str) -> None:
        if self.peek()[1] != text:
            raise _Unparsable
        self.i += 1

    def expr(self, min_prec: int = 1) -> _Node:
        left = self.unary()
        while True:
            kind, t = self.peek()
            if kind != "o":
                return left
            if t == "?":
                if min_prec > 3:
                    return left
                self.i += 1
                a = self.expr(1)
                self.take(":")
                b = self.expr(3)
                if left.const:  # folded to one of the branches
                    left = a if a.height <= b.height else b
                else:
                    left = _Node(1 + max(left.height, a.height, b.height),
                                 effects=left.effects or a.effects or b.effects)
                continue
            prec = _BINARY_PREC.get(t)
            if prec is None or prec < min_prec:
                return left
            self.i += 1
            right = self.expr(prec if prec == 2 else prec + 1)
            left = self.binary(t, left, right)

    @staticmethod
    def binary(op: str, left: _Node, right: _Node) -> _Node:
        effects = left.effects or right.effects
        if op == ",":
            if not left.effects:
                return right  # ANGLE may drop a left side without side effects
            return _Node(1 + max(left.height, right.height), effects=True)
        if op in _ASSIGN_OPS:
            return _Node(1 + max(left.height, right.height), effects=True)
        if left.const and (right.const or op in ("&&", "||", "^^")):
            return _Node(1, right.const, effects=effects)
        return _Node(1 + max(left.height, right.height), effects=effects)

    def unary(self) -> _Node:
        kind, t = self.peek()
        self.i += 1
        if kind == "n":
            node = _CONST_LEAF
        elif kind == "i":
            node = self.name(t)
        elif t == "(":
            node = self.expr(1)
            self.take(")")
        elif t in ("-", "!", "~"):
            e = self.unary()
            node = _CONST_LEAF if e.const else _Node(1 + e.height, effects=e.effects)
        elif t == "+":
            node = self.unary()
        elif t in ("++", "--"):
            node = _Node(1 + self.unary().height, effects=True)
        else:
            raise _Unparsable
        return self.postfix(node)

    def name(self, t: str) -> _Node:
        ctx = self.ctx
        if t in ctx.macros:
            raise _Unparsable
        if t in ("true", "false"):
            return _CONST_LEAF
        nxt = self.peek()[1]
        if nxt == "[" and (t in _BASIC_TYPES or t in ctx.structs):
            # an array constructor: T[](...) or T[N](...)
            depth = 0
            while True:
                k, x = self.peek()
                if not k:
                    raise _Unparsable
                self.i += 1
                depth += (x == "[") - (x == "]")
                if depth == 0:
                    break
            nxt = self.peek()[1]
            if nxt != "(":
                raise _Unparsable
        if nxt == "(":
            self.i += 1
            args: list[_Node] = []
            if self.peek()[1] != ")":
                while True:
                    args.append(self.expr(2))
                    if self.peek()[1] != ",":
                        break
                    self.i += 1
            self.take(")")
            user = t in ctx.functions
            if not user and args and all(a.const for a in args):
                return _CONST_LEAF  # a constructor or built-in of constants: folded
            return _Node(1 + max((a.height for a in args), default=0), effects=user or any(
                a.effects for a in args))
        return _CONST_LEAF if t in ctx.consts or t.startswith("gl_Max") else _Node(1)

    def postfix(self, node: _Node) -> _Node:
        while True:
            kind, t = self.peek()
            if t == "[":
                self.i += 1
                index = self.expr(1)
                self.take("]")
                node = (_CONST_LEAF if node.const and index.const else
                        _Node(1 + max(node.height, index.height),
                              effects=node.effects or index.effects))
            elif t == ".":
                self.i += 1
                k, field = self.peek()
                if k != "i":
                    raise _Unparsable
                self.i += 1
                if field == "length" and self.peek()[1] == "(":
                    self.take("(")
                    self.take(")")
                    node = _CONST_LEAF
                elif _SWIZZLE_RE.fullmatch(field):
                    grows = len(field) == 1 and not node.swizzle and not node.const
                    node = _Node(node.height + grows, node.const, True, node.effects)
                else:
                    node = _Node(1 if node.const else node.height + 1, node.const,
                                 effects=node.effects)
            elif t in ("++", "--"):
                self.i += 1
                node = _Node(1 + node.height, effects=True)
            else:
                return node


@dataclasses.dataclass
class _DepthContext:
    macros: set[str]
    functions: set[str]
    consts: set[str]
    structs: set[str]


def _statement_depth(toks: list[tuple[str, str]], ctx: _DepthContext) -> int:
    """How far below the statement's own node its deepest AST node lies (a lower bound), for
    the forms ANGLE's AST gives a known shape: declarations, expression statements, ``return``,
    ``if`` / ``while`` / ``else`` / ``do`` without braces, the statement after a ``for``
    header; :class:`_Unparsable` otherwise."""
    p = _DepthParser(toks, ctx)
    extra = 0
    deepest = 0
    # the end of a for header: `i++) statement`
    depth = 0
    for j, (k, x) in enumerate(toks):
        depth += (x == "(") - (x == ")")
        if depth < 0:
            p.i = j + 1
            extra = 2  # loop, its body block, the statement
            break
    while True:
        k, t = p.peek()
        if t == "else" or t == "do":
            p.i += 1
            extra += 2
        elif t in ("if", "while", "switch"):
            p.i += 1
            p.take("(")
            cond = p.expr(1)
            p.take(")")
            deepest = max(deepest, extra + cond.height)  # the condition hangs below the node
            extra += 2
        elif t in ("case", "default"):
            while p.peek()[1] not in (":", ""):
                p.i += 1
            p.take(":")
        else:
            break
    k, t = p.peek()
    if not k:
        return deepest
    if t == "return":
        p.i += 1
        if p.peek()[0]:
            deepest = max(deepest, extra + p.expr(1).height)
        return deepest
    if t in ("for", "struct", "precision"):
        raise _Unparsable
    j = p.i
    while p.peek(0)[1] in _QUALIFIERS:
        p.i += 1
    k, t = p.peek()
    nxt = p.peek(1)[1]
    if k == "i" and (t in _BASIC_TYPES or t in ctx.structs) and (p.peek(1)[0] == "i" or nxt == "["):
        p.i += 1
        if p.peek()[1] == "[":
            while p.peek()[1] not in ("]", ""):
                p.i += 1
            p.take("]")
        while True:  # declarators: name [dims] [= initialiser]
            if p.peek()[0] != "i":
                raise _Unparsable
            p.i += 1
            while p.peek()[1] == "[":
                while p.peek()[1] not in ("]", ""):
                    p.i += 1
                p.take("]")
            if p.peek()[1] == "=":
                p.i += 1
                # the declaration, its `=` node, the initialiser
                deepest = max(deepest, extra + 1 + p.expr(2).height)
            if p.peek()[1] != ",":
                break
            p.i += 1
        return deepest
    p.i = j
    return max(deepest, extra + p.expr(1).height - 1)


def _depth_context(a: Analysis, common: Analysis | None) -> _DepthContext:
    macros = set(a.macros)
    functions = set(a.functions)
    text = a.active
    if common is not None:
        macros |= common.macros
        functions |= set(common.functions)
        text = common.active + "\n" + text
    consts: set[str] = set()
    for m in _CONST_STMT_RE.finditer(text):
        consts.update(_IDENT_RE.findall(m.group()))
    return _DepthContext(macros, functions, consts, set(_STRUCT_RE.findall(text)))


def _brace_depth(a: Analysis, offset: int) -> int | None:
    """The AST depth of a statement at ``offset`` (file scope 1, a function body's statements
    3, +2 in the block of an ``if`` / ``for`` / ``while`` / ``else`` / ``do`` / ``switch``, +1 in
    a bare block); None inside a struct or anything else that is not a function body."""
    text = a.active
    stack: list[int] = []
    outer = -1
    for m in BRACE_RE.finditer(text, 0, offset):
        if m.group() == "}":
            if stack:
                stack.pop()
        elif not stack:
            outer = m.end()
            stack.append(0)
        else:
            head = text[max(0, m.start() - 8):m.start()].rstrip()
            stack.append(2 if head.endswith(")") or _BLOCK_KEYWORD_RE.search(head) else 1)
    if not stack:
        return 1
    if outer not in {s for spans in a.functions.values() for s, _ in spans}:
        return None
    return 3 + sum(stack[1:])


def _has_long_statement(text: str) -> bool:
    """Whether some run between ``;``, ``{`` and ``}`` has ``_LONG_STATEMENT`` non-blank
    characters (C-speed filters first: most statements are short)."""
    parts = text.split(";")
    for x in itertools.compress(parts, map(_AT_LEAST_LONG, map(len, parts))):
        if len(x) - x.count(" ") - x.count("\n") < _LONG_STATEMENT:
            continue
        for y in x.replace("{", ";").replace("}", ";").split(";"):
            if len(y) - y.count(" ") - y.count("\n") >= _LONG_STATEMENT:
                return True
    return False


def complexity(a: Analysis, common: Analysis | None) -> list[Diagnostic]:
    """ST012: statements whose AST ANGLE finds deeper than 256 (``Expression too complex.``)."""
    text = a.active
    if not _has_long_statement(text):
        return []
    ctx: _DepthContext | None = None
    out = []
    limit = sys.getrecursionlimit()
    sys.setrecursionlimit(max(limit, 20000))
    try:
        for m in _SEGMENT_RE.finditer(text):
            seg = m.group()
            if (len(seg) < _LONG_STATEMENT or
                    len(seg) - seg.count(" ") - seg.count("\n") < _LONG_STATEMENT):
                continue
            base = _brace_depth(a, m.start())
            if base is None:
                continue
            ctx = ctx or _depth_context(a, common)
            toks = [("n", x) if x else ("i", y) if y else ("o", z)
                    for x, y, z in _EXPR_TOKEN_RE.findall(seg)]
            try:
                depth = base + _statement_depth(toks, ctx)
            except (_Unparsable, RecursionError):
                continue
            if depth > MAX_AST_DEPTH:
                start = m.start() + len(seg) - len(seg.lstrip())
                out.append(a.diag(start, "error", f"expression too complex for WebGL: this "
                                  f"statement's syntax tree is {depth} levels deep and ANGLE "
                                  f"allows {MAX_AST_DEPTH} (the site says `Expression too "
                                  "complex.`); split it into several statements with "
                                  "temporary variables", "ST012"))
    finally:
        sys.setrecursionlimit(limit)
    return out


def call_depth(a: Analysis, common: Analysis | None) -> list[Diagnostic]:
    """ST013: a call chain deeper than ANGLE's 256 (``Call stack too deep``), counting the
    site's main() above the entry point. A function's depth is its longest chain of calls to
    this pass's functions (0 for one that calls none); ANGLE fails any function of depth 256
    or more, called or not."""
    funcs = a.functions
    if sum(len(v) for v in funcs.values()) < MAX_CALL_DEPTH - 1:
        return []
    text = a.active
    macros = a.macros | (common.macros if common is not None else set())
    bodies = sorted((s, e, name) for name, spans in funcs.items() for s, e in spans)
    left = {name: len(spans) for name, spans in funcs.items()}  # overloads not yet seen
    depth: dict[str, int] = {}  # by name: the least over its overloads, once all are seen
    best: dict[str, str] = {}
    seen_min: dict[str, tuple[int, str | None]] = {}
    first_over: tuple[int, str, int] | None = None
    for s, e, name in bodies:
        d, via = 0, None
        for m in _CALL_RE.finditer(text, s, e):
            callee = m.group(1)
            if callee == name or callee not in funcs or callee in macros:
                continue
            cd = depth.get(callee, 0) + 1  # a callee not complete yet: at least 0 deep
            if cd > d:
                d, via = cd, callee
        prev = seen_min.get(name)
        if prev is None or d < prev[0]:
            seen_min[name] = (d, via)
        left[name] -= 1
        if left[name] == 0:
            depth[name], v = seen_min[name]
            if v is not None:
                best[name] = v
            if depth[name] >= MAX_CALL_DEPTH and first_over is None:
                first_over = (a.definitions[name], name, depth[name])
    entry = ENTRY_POINTS.get(a.pass_.kind, ("", ""))[0]
    if first_over is None and entry in depth and depth[entry] + 1 >= MAX_CALL_DEPTH:
        first_over = (a.definitions[entry], entry, depth[entry])
    if first_over is None:
        return []
    off, name, d = first_over
    chain = [name]
    while chain[-1] in best and len(chain) <= d:
        chain.append(best[chain[-1]])
    shown = " → ".join(chain) if len(chain) <= 6 else (
        " → ".join(chain[:3]) + " → … → " + " → ".join(chain[-2:]))
    if d >= MAX_CALL_DEPTH:
        what = f"`{name}` starts a chain of calls {d + 1} functions deep ({shown})"
    else:
        what = (f"the site's main() calls `{name}`, which starts a chain of calls {d + 1} "
                f"functions deep ({shown}), {d + 2} with main()")
    return [a.diag(off, "error", f"{what}: WebGL allows call stacks {MAX_CALL_DEPTH} deep at "
                   "most (the site says `Call stack too deep`); merge some of these functions "
                   "or make the chain shorter", "ST013")]


_BIG_DIM_RE = re.compile(r"\[\s*(?:[1-9]\d{2,}|0[xX][0-9a-fA-F]{2,})")
_CONST_INT_RE = re.compile(r"const\s+(?:(?:highp|mediump|lowp)\s+)?u?int\s+([A-Za-z_]\w*)\s*=\s*"
                           r"([^;,]*)")
_BIG_VALUE_RE = re.compile(r"\(?\s*(?:[1-9]\d{2,}|0[xX][0-9a-fA-F]{2,})[uU]?(?![.\w])")
#: a `const int` sizing an array is only looked for where one of these occurs
_CONST_INT_HINTS = ("const int", "const uint", "const highp", "const mediump", "const lowp")
_DECL_HEAD_RE = re.compile(r"\s*((?:(?:const|highp|mediump|lowp|in|out|inout|flat|smooth|"
                           r"centroid|invariant|precise|uniform)\s+)*)([A-Za-z_]\w*)\s*"
                           r"([A-Za-z_]\w*)?\s*\Z")
_DIM_RE = re.compile(r"\s*\[([^\[\]]*)\]")
_NAME_AT_RE = re.compile(r"\s*([A-Za-z_]\w*)")
_STRUCT_BODY_RE = re.compile(r"struct\s+([A-Za-z_]\w*)\s*\{([^{}]*)\}")
_MEMBER_RE = re.compile(r"\s*(?:(?:highp|mediump|lowp|precise)\s+)*([A-Za-z_]\w*)\s*"
                        r"((?:\[[^\]]*\]\s*)*)(.*)\Z", re.S)


def _int_value(text: str, env: dict[str, object]) -> int | None:
    try:
        v = evaluate(text, env, strict=False)
    except (Undecidable, RecursionError, ValueError, OverflowError):
        return None
    return v if v > 0 else None


def _struct_sizes(text: str, env: dict[str, object]) -> dict[str, int]:
    """Bytes of each struct whose members are all of known size (tightly packed, as ANGLE
    counts them)."""
    sizes: dict[str, int] = {}
    for m in _STRUCT_BODY_RE.finditer(text):
        total = 0
        for member in m.group(2).split(";"):
            if not member.strip():
                continue
            mm = _MEMBER_RE.match(member)
            if mm is None:
                total = -1
                break
            t = mm.group(1)
            size = 4 * _BASIC_TYPES[t] if t in _BASIC_TYPES else sizes.get(t)
            if size is None:
                total = -1
                break
            for dim in _DIM_RE.findall(mm.group(2)):
                n = _int_value(dim, env)
                if n is None:
                    total = -1
                    break
                size *= n
            names = [x for x in mm.group(3).split(",") if x.strip()]
            for x in names:
                k = size
                for dim in _DIM_RE.findall(x):
                    n = _int_value(dim, env)
                    k = k * n if n is not None and k > 0 else -1
                if k < 0 or size < 0:
                    total = -1
                    break
                total += k
            if total < 0:
                break
        if total > 0:
            sizes[m.group(1)] = total
    return sizes


def variable_sizes(a: Analysis) -> list[Diagnostic]:
    """ST014: a variable of 64 KiB or more (ANGLE: ``Size of declared private variable exceeds
    implementation-defined limit``): locals, globals, constants and parameters, their size the
    components times 4 bytes, tightly packed (measured: ``float[16383]`` and ``vec3[5461]``
    pass, ``float[16384]``, ``vec2[8192]``, ``mat3[1821]`` fail). Only arrays whose sizes are
    integer literals, ``#define``d numbers or ``const int``s; uniforms are not private."""
    text = a.active
    env: dict[str, object] | None = None
    candidates = [m.start() for m in _BIG_DIM_RE.finditer(text)]
    named: list[str] = []
    for name, value in a.macro_env.items():
        if isinstance(value, str) and name not in PREDEFINED_MACROS and _BIG_VALUE_RE.match(value):
            named.append(name)
    has_const_int = any(x in text for x in _CONST_INT_HINTS)
    if has_const_int:
        for m in _CONST_INT_RE.finditer(text):
            if _BIG_VALUE_RE.match(m.group(2)):
                named.append(m.group(1))
    for name in named:
        candidates += [m.start() for m in re.finditer(r"\[\s*" + re.escape(name) + r"\b", text)]
    if not candidates:
        return []
    env = dict(a.macro_env)
    for m in _CONST_INT_RE.finditer(text) if has_const_int else ():
        v = _int_value(m.group(2), env)
        if v is not None:
            env[m.group(1)] = str(v)
    structs: dict[str, int] | None = None
    out = []
    done: set[int] = set()
    for p in sorted(set(candidates)):
        start = max(text.rfind(c, 0, p) for c in ";{}(,") + 1
        head = _DECL_HEAD_RE.match(text, start, p)
        if head is None:
            continue
        quals, type_, name = head.group(1).split(), head.group(2), head.group(3)
        if "uniform" in quals or type_ in _QUALIFIERS or type_ in ("return", "else"):
            continue
        if type_ in _BASIC_TYPES:
            elem = 4 * _BASIC_TYPES[type_]
        else:
            if structs is None:
                structs = _struct_sizes(a.statements, env)
            if type_ not in structs:
                continue
            elem = structs[type_]
        count = 1
        pos = p
        dims = []
        while True:
            dm = _DIM_RE.match(text, pos)
            if dm is None:
                break
            dims.append(dm.group(1))
            pos = dm.end()
        name_at = head.start(3)
        if name is None:  # `float[N] a`
            nm = _NAME_AT_RE.match(text, pos)
            if nm is None:
                continue
            name, name_at = nm.group(1), nm.start(1)
        for dim in dims:
            n = _int_value(dim, env)
            if n is None:
                count = 0
                break
            count *= n
        size = elem * count
        if size < MAX_VARIABLE_BYTES or name_at in done:
            continue
        done.add(name_at)
        what = f"{count} × {type_}" if count > 1 else type_
        out.append(_too_big(a, name_at, name, size, what))
    # a single variable of a struct that is itself 64 KiB or more (`struct B { vec4 a[2048];
    # vec4 b[2048]; }; B b;`)
    if structs is None and "struct" in text:
        structs = _struct_sizes(a.statements, env)
    for type_, size in (structs or {}).items():
        if size < MAX_VARIABLE_BYTES:
            continue
        for m in re.finditer(rf"\b{re.escape(type_)}\s+([A-Za-z_]\w*)\s*(?=[;,=)])", text):
            before = text[max(0, m.start() - 12):m.start()]
            if re.search(r"\b(?:struct|uniform)\s*$", before) or m.start(1) in done:
                continue
            done.add(m.start(1))
            out.append(_too_big(a, m.start(1), m.group(1), size, f"struct {type_}"))
    return out


def _too_big(a: Analysis, at: int, name: str, size: int, what: str) -> Diagnostic:
    return a.diag(at, "error", f"`{name}` takes {size} bytes ({what}): WebGL rejects a variable "
                  f"of 64 KiB ({MAX_VARIABLE_BYTES} bytes) or more (the site says `Size of "
                  "declared private variable exceeds implementation-defined limit`); make it "
                  "smaller, or compute the values instead of storing them", "ST014")


#: A statement nested this deep (function body's statements at 1, a block +1, an `if`, `for`,
#: `while` or `do` branch +2) is too deep for ANGLE: measured, an assignment inside 252 nested
#: blocks or 126 nested `if`s / `for`s / `while`s compiles, inside 253 / 127 it does not
MAX_STATEMENT_LEVEL = 253


def nesting(a: Analysis) -> list[Diagnostic]:
    """ST012 for nesting: the first statement (an assignment or a call) whose level exceeds
    :data:`MAX_STATEMENT_LEVEL`; ``else if`` chains nest too (each +2)."""
    text = a.active
    if text.count("{") < 100 and len(re.findall(r"\b(?:if|for|while)\b", text)) < 120:
        return []
    from shadertoy_cli.glsl import tokenize

    toks = [t for t in tokenize(text) if t.kind != "pp"]
    n = len(toks)
    found: list[tuple[int, int]] = []

    def skip_parens(i: int) -> int:
        level = 0
        while i < n:
            level += {"(": 1, ")": -1}.get(toks[i].text, 0)
            i += 1
            if level == 0:
                return i
        return i

    def block(i: int, level: int) -> int:  # toks[i] == "{": its statements at level + 1
        i += 1
        while i < n and toks[i].text != "}":
            i = statement(i, level + 1)
        return i + 1

    def branch(i: int, level: int) -> int:  # a control statement's body: a block below it
        if i < n and toks[i].text == "{":
            return block(i, level + 1)
        return statement(i, level + 2)

    def statement(i: int, level: int) -> int:
        if i >= n:
            return i
        t = toks[i].text
        if t == "{":
            return block(i, level)
        if t in ("if", "while", "for", "switch") and i + 1 < n and toks[i + 1].text == "(":
            i = branch(skip_parens(i + 1), level)
            if t == "if" and i < n and toks[i].text == "else":
                i = branch(i + 1, level)
            return i
        if t == "do":
            i = branch(i + 1, level)
            if i < n and toks[i].text == "while":
                i = skip_parens(i + 1)
            return i + 1 if i < n and toks[i].text == ";" else i
        start = i
        depth = 0
        while i < n and not (depth == 0 and toks[i].text in (";", "}")):
            depth += {"(": 1, ")": -1, "[": 1, "]": -1}.get(toks[i].text, 0)
            if depth == 0 and toks[i].text == "{":
                return block(i, level)  # a function body or a struct: not a statement
            i += 1
        if level > MAX_STATEMENT_LEVEL and not found and any(
                toks[k].text in ("=", "+=", "-=", "*=", "/=", "(") for k in range(start, i)):
            found.append((toks[start].start, level))
        return i + 1 if i < n and toks[i].text == ";" else i

    limit = sys.getrecursionlimit()
    sys.setrecursionlimit(max(limit, 20000))
    try:
        i = 0
        while i < n and not found:  # file scope: each function's body at level 0
            if toks[i].text == "{":
                i = block(i, 0)
            else:
                i += 1
    except RecursionError:
        return []
    finally:
        sys.setrecursionlimit(limit)
    return [a.diag(at, "error", f"expression too complex for WebGL: this statement is nested "
                   f"{level} levels deep (each block 1, each if/for/while 2) and ANGLE allows "
                   f"{MAX_STATEMENT_LEVEL} (the site says `Expression too complex.`); move the "
                   "inner part into a function", "ST012") for at, level in found]
