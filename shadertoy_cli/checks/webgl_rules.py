"""Rules ST016-ST023: what WebGL2's compiler (ANGLE) refuses and glslang accepts, each
measured in headless Chromium (tools/webgl/probes; docs/webgl-agreement.md).

Registered in :data:`shadertoy_cli.checks.rules.RULES` like the others (this module is imported
at the end of ``rules``, so the codes stay in order).
"""

from __future__ import annotations

import re
from typing import Iterator

from shadertoy_cli.checks import typed
from shadertoy_cli.checks.analysis import Analysis
from shadertoy_cli.checks.registry import Context, rule
from shadertoy_cli.errors import Diagnostic
from shadertoy_cli.uniforms import uniforms_for

_STRUCT_PARAM_RE = re.compile(r"\(\s*[^()]*?\bstruct\b")
_PRAGMA_INVARIANT_RE = re.compile(
    r"[ \t]*#[ \t]*pragma[ \t]+STDGL[ \t]+invariant[ \t]*\(\s*all\s*\)")
_CALL_RE = re.compile(r"([A-Za-z_]\w*)\s*\(")


@rule("ST016", "error", "?: with struct, array or void operands")
def ternary_operands(a: Analysis, ctx: Context) -> Iterator[Diagnostic]:
    """`c ? a : b` whose operands are structs, arrays or void: ANGLE refuses them in WebGL
    (`ternary operator is not allowed for structures in ESSL 1.0 and webgl`), glslang accepts"""
    if "?" not in a.active or not typed.may_have_odd_operands(a.active):
        return
    for offset, what in typed.ternaries(typed.typer_of(a)):
        fix = ("call the functions in an if/else" if what == "void" else
               "choose with if/else instead (`if (a.d < b.d) r = a; else r = b;`)")
        yield a.diag(offset, "error", f"the site rejects `?:` with {what} as its operands "
                     f"(WebGL2: `ternary operator is not allowed for {what}`): {fix}", "ST016")


@rule("ST017", "error", "comma operator on void, arrays or structs holding arrays")
def sequence_operands(a: Analysis, ctx: Context) -> Iterator[Diagnostic]:
    """the comma operator (`(f(), x)`) with a void, array or array-holding struct operand:
    ANGLE refuses it (`sequence operator is not allowed for void, arrays, or structs containing
    arrays`), glslang accepts"""
    if not (typed.may_have_odd_operands(a.active, any_struct=False)
            and typed.may_have_sequences(a.active)):
        return  # (the typer only where it could find one)
    for offset, what in typed.sequences(typed.typer_of(a)):
        yield a.diag(offset, "error", f"the site rejects the comma operator with {what} as an "
                     "operand (WebGL2: `sequence operator is not allowed for void, arrays, or "
                     "structs containing arrays`): write the parts as separate statements",
                     "ST017")


@rule("ST018", "error", "struct defined in a parameter's type")
def struct_parameter(a: Analysis, ctx: Context) -> Iterator[Diagnostic]:
    """a function parameter whose type is a struct definition (`float f(struct P {...} p)`):
    ANGLE refuses it (`Function parameter type cannot be a structure definition`), glslang
    accepts"""
    if "struct" not in a.top:
        return
    for m in _STRUCT_PARAM_RE.finditer(a.top):
        head = a.top[:m.start()].rstrip()
        if not re.search(r"[A-Za-z_]\w*\s+[A-Za-z_]\w*$", head):
            continue  # not a function header
        at = m.end() - len("struct")
        yield a.diag(at, "error", "the site rejects a struct defined inside a parameter's type "
                     "(WebGL2: `Function parameter type cannot be a structure definition`): "
                     "define the struct before the function and use its name", "ST018")


@rule("ST019", "error", "switch on a non-integer, or a mismatched case label")
def case_label_type(a: Analysis, ctx: Context) -> Iterator[Diagnostic]:
    """a `case` label whose type (int or uint) differs from its `switch` expression's: ANGLE
    refuses it (`case label type does not match switch init-expression type`), glslang
    accepts; a `switch` on a float or a vector, which ANGLE reports at the switch and glslang
    at the first label"""
    if "switch" not in a.active:
        return
    for offset, label, switch in typed.switch_labels(typed.typer_of(a)):
        if not label:
            yield a.diag(offset, "error", f"a switch takes an int or a uint, not a {switch} "
                         "(the site says `init-expression in a switch statement must be a "
                         "scalar integer`): switch on `int(...)`, or use if/else", "ST019")
            continue
        fix = "add a `u` suffix to the label" if switch == "uint" else \
            f"drop the label's `u` or switch on `{label}(...)`"
        yield a.diag(offset, "error", f"this case label is {label} but the switch expression "
                     f"is {switch}: the site rejects it (WebGL2: `case label type does not "
                     f"match switch init-expression type`); {fix}", "ST019")


@rule("ST020", "error", "#pragma STDGL invariant(all) in a fragment shader")
def pragma_invariant(a: Analysis, ctx: Context) -> Iterator[Diagnostic]:
    """`#pragma STDGL invariant(all)`: every pass is a fragment shader, and ANGLE refuses the
    pragma there (`#pragma STDGL invariant(all) can not be used in fragment shader`)"""
    for d in a.directives:
        if a.is_active(d.start()) and _PRAGMA_INVARIANT_RE.match(d.group()):
            yield a.diag(d.start() + d.group().index("#"), "error", "remove this pragma: "
                         "every Shadertoy pass is a fragment shader, and WebGL2 refuses "
                         "`#pragma STDGL invariant(all)` there", "ST020")


@rule("ST021", "error", "function never called calls one only declared")
def uncalled_caller(a: Analysis, ctx: Context) -> Iterator[Diagnostic]:
    """a function the shader never calls, whose body calls a function that is declared but
    never defined: ANGLE refuses the shader all the same (`Function g() called by f() is
    undefined`); glslang only complains when the caller is called"""
    protos = a.prototypes
    if not protos:
        return
    defined = set(a.functions)
    if ctx.common is not None:
        defined |= set(ctx.common.functions)
    missing = {n for n in protos if n not in defined}
    if not missing:
        return
    reached = _reachable(a, ctx)
    for name, bodies in a.functions.items():
        if name in reached:
            continue  # glslang's link step reports it, at the prototype
        for lo, hi in bodies:
            for m in _CALL_RE.finditer(a.active, lo, hi):
                if m.group(1) in missing:
                    yield a.diag(m.start(), "error", f"`{m.group(1)}` is declared but never "
                                 f"defined, and `{name}` calls it: the site rejects the shader "
                                 f"although nothing calls `{name}` (WebGL2: `Function "
                                 f"{m.group(1)}() called by {name}() is undefined`); define "
                                 f"{m.group(1)} or remove the call", "ST021")
                    break
            else:
                continue
            break


def _reachable(a: Analysis, ctx: Context) -> set[str]:
    """Functions reachable from the pass's entry point (and every Common function: Common's
    callers are judged in each pass)."""
    from shadertoy_cli.passes import ENTRY_POINTS

    calls: dict[str, set[str]] = {}
    for x in (a, ctx.common):
        if x is None:
            continue
        for name, bodies in x.functions.items():
            for lo, hi in bodies:
                calls.setdefault(name, set()).update(
                    m.group(1) for m in _CALL_RE.finditer(x.active, lo, hi))
    entry = ENTRY_POINTS.get(a.pass_.kind, ("mainImage", ""))[0]
    todo = [entry] if a.pass_.kind.value != "common" else list(calls)
    seen: set[str] = set()
    while todo:
        n = todo.pop()
        if n in seen:
            continue
        seen.add(n)
        todo += list(calls.get(n, ()))
    return seen


#: GLSL ES 3.00's minimum of MAX_FRAGMENT_UNIFORM_VECTORS, which a WebGL2 device may have;
#: desktop GPUs commonly report 1024 or more, SwiftShader 4096 (measured)
MIN_UNIFORM_VECTORS = 224
MAX_UNIFORM_VECTORS = 4096
_UNIFORM_DECL_RE = re.compile(r"uniform\s+(?:(?:highp|mediump|lowp)\s+)?(\w+)\s+([^;]*);")
_ROWS = {"float": 1, "int": 1, "uint": 1, "bool": 1, "vec2": 1, "ivec2": 1, "uvec2": 1,
         "bvec2": 1, "vec3": 1, "ivec3": 1, "uvec3": 1, "bvec3": 1, "vec4": 1, "ivec4": 1,
         "uvec4": 1, "bvec4": 1, "mat2": 2, "mat3": 3, "mat4": 4, "mat2x3": 2, "mat2x4": 2,
         "mat3x2": 3, "mat3x4": 3, "mat4x2": 4, "mat4x3": 4}


def uniform_rows(a: Analysis) -> int:
    """A lower bound of the uniform vectors the pass uses: the site's uniforms and the user's
    that the code reads (ANGLE counts only those), an array element or a matrix column per
    row, scalars and vec2s four and two to a row when not in arrays."""
    text = a.active
    rows = 0
    loose = 0.0
    for u in uniforms_for(a.pass_.kind):
        if re.search(rf"\b{u.name}\b", text):
            if u.array:
                rows += u.array
            elif u.glsl_type in ("float", "int"):
                loose += 0.25
            else:
                rows += 1
    for m in _UNIFORM_DECL_RE.finditer(a.top):
        t = m.group(1)
        if t not in _ROWS:
            continue
        for decl in m.group(2).split(","):
            dm = re.match(r"\s*([A-Za-z_]\w*)\s*(?:\[\s*(\d+)\s*\])?\s*$", decl)
            if dm is None:
                continue
            if len(re.findall(rf"\b{dm.group(1)}\b", text)) < 2:
                continue  # declared only: not counted
            if dm.group(2):
                rows += _ROWS[t] * int(dm.group(2))
            elif _ROWS[t] == 1 and t in ("float", "int", "uint", "bool"):
                loose += 0.25
            elif t.endswith("2") and _ROWS[t] == 1:
                loose += 0.5
            else:
                rows += _ROWS[t]
    return rows + int(-(-loose // 1))


@rule("ST022", "warning", "more uniform vectors than WebGL2 guarantees")
def uniform_vectors(a: Analysis, ctx: Context) -> Iterator[Diagnostic]:
    """more uniform vectors than the 224 every WebGL2 device must offer
    (MAX_FRAGMENT_UNIFORM_VECTORS; the limit differs between devices, desktop GPUs commonly
    allow 1024 or more): the pass fails to link on a device with the smallest limit"""
    if "uniform" not in a.top:
        return
    rows = uniform_rows(a)
    if MIN_UNIFORM_VECTORS < rows <= MAX_UNIFORM_VECTORS:
        m = _UNIFORM_DECL_RE.search(a.top)
        yield a.diag(m.start() if m else 0, "warning", f"this pass uses at least {rows} uniform "
                     f"vectors; a WebGL2 device may allow as few as {MIN_UNIFORM_VECTORS} "
                     "(MAX_FRAGMENT_UNIFORM_VECTORS, the smallest limit WebGL2 permits; "
                     "desktop GPUs commonly allow 1024 or more), where the shader fails to link: "
                     "use a const array or a texture for the data", "ST022")


@rule("ST023", "error", "more uniform vectors than WebGL2 allows (4096)")
def too_many_uniform_vectors(a: Analysis, ctx: Context) -> Iterator[Diagnostic]:
    """more than 4096 uniform vectors, the largest MAX_FRAGMENT_UNIFORM_VECTORS measured
    (SwiftShader's): the pass fails to link (`FRAGMENT shader uniforms count exceeds
    MAX_FRAGMENT_UNIFORM_VECTORS`)"""
    if "uniform" not in a.top:
        return
    rows = uniform_rows(a)
    if rows > MAX_UNIFORM_VECTORS:
        m = _UNIFORM_DECL_RE.search(a.top)
        yield a.diag(m.start() if m else 0, "error", f"this pass uses at least {rows} uniform "
                     f"vectors, more than WebGL2 allows ({MAX_UNIFORM_VECTORS} at most, measured: "
                     "`FRAGMENT shader uniforms count exceeds MAX_FRAGMENT_UNIFORM_VECTORS`): "
                     "use a const array or a texture for the data", "ST023")
