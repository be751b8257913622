"""Seeded, time-bounded fuzzing of what users hand the tool (issue 12): GLSL for lint and render,
``shadertoy.toml`` files, and the site's JSON.

Each test mutates known-good inputs with a seeded generator until it has tried ``MAX`` inputs
or spent ``BUDGET_S`` seconds, whichever comes first (the time only bounds the work; nothing
asserts on it). Every input must end as a result or as one of our own errors - one line, never
a traceback - and a failed import must leave nothing behind. ``$SHADERTOY_FUZZ_SEED`` picks
another seed, ``$SHADERTOY_FUZZ_BUDGET`` another budget (seconds per test); a failure names the
seed and the input, so it can be replayed and made a row of tests/test_bad_input.py.
"""

from __future__ import annotations

import copy
import json
import os
import random
import time
from pathlib import Path
from typing import Any, Callable, Iterator

import pytest
from click.testing import CliRunner

from shadertoy_cli.cli import cli
from shadertoy_cli.errors import ShadertoyError
from shadertoy_cli.shader import load_folder

SEED = int(os.environ.get("SHADERTOY_FUZZ_SEED", "20250101"))
BUDGET_S = float(os.environ.get("SHADERTOY_FUZZ_BUDGET", "3"))
#: inputs per test, times ``$SHADERTOY_FUZZ_SCALE`` (for a long run: SCALE=50, BUDGET=600)
SCALE = int(os.environ.get("SHADERTOY_FUZZ_SCALE", "1"))
SITE = Path(__file__).parent / "site_json_fixtures"
GOOD = """\
// a small shader with most of what GLSL ES offers
#define STEPS 4
const float K = 0.5;
struct Ray { vec3 o; vec3 d; };
float sdf(vec3 p) { return length(p) - K; }
vec3 normal(vec3 p) {
    vec2 e = vec2(1e-3, 0.0);
    return normalize(vec3(sdf(p + e.xyy) - sdf(p - e.xyy), sdf(p + e.yxy) - sdf(p - e.yxy),
                          sdf(p + e.yyx) - sdf(p - e.yyx)));
}
void mainImage(out vec4 fragColor, in vec2 fragCoord) {
    vec2 uv = (fragCoord - 0.5 * iResolution.xy) / iResolution.y;
    Ray r = Ray(vec3(0.0, 0.0, -2.0), normalize(vec3(uv, 1.0)));
    float t = 0.0;
    for (int i = 0; i < STEPS; i++) { t += sdf(r.o + r.d * t); }
    vec3 n = normal(r.o + r.d * t);
    fragColor = vec4(0.5 + 0.5 * n * sin(iTime + float(iFrame)), 1.0);
}
"""
TOKENS = ["(", ")", "{", "}", "[", "]", ";", ",", ".", "=", "+", "*", "/", "-", "?", ":", "#",
          "#define X", "#if", "#endif", "#else", "#line 9999999999", "#version 300 es",
          "uniform", "float", "int", "vec4", "out", "in", "return", "for", "while", "break",
          "discard", "iChannel0", "iTime", "mainImage", "texture(", "1e99999", "0x", "9" * 40,
          "__", "gl_FragColor", "\\", "\t", "\n", "\x00", "\x7f", "é", "\ufeff", "/*", "*/",
          "//", '"', "'", "shared", "precision", "highp", "layout(location=0)"]


def _deadline() -> Callable[[], bool]:
    end = time.monotonic() + BUDGET_S
    return lambda: time.monotonic() > end


def _mutants(rng: random.Random, text: str, count: int) -> Iterator[str]:
    lines = text.split("\n")
    for _ in range(count):
        s = text
        for _ in range(rng.randint(1, 4)):
            op = rng.randrange(6)
            i = rng.randrange(len(s) + 1)
            if op == 0:  # insert a token
                s = s[:i] + rng.choice(TOKENS) + s[i:]
            elif op == 1:  # delete a span
                s = s[:i] + s[i + rng.randint(1, 40):]
            elif op == 2:  # duplicate or drop a line
                ls = s.split("\n")
                k = rng.randrange(len(ls))
                ls.insert(k, ls[k]) if rng.random() < 0.5 else ls.pop(k)
                s = "\n".join(ls)
            elif op == 3:  # a line of another place
                s = s[:i] + "\n" + rng.choice(lines) + "\n" + s[i:]
            elif op == 4:  # a random byte
                s = s[:i] + chr(rng.randrange(1, 0x250)) + s[i:]
            else:  # a huge expression
                s = s[:i] + "+".join(["1.0"] * rng.randint(50, 3000)) + s[i:]
        yield s


def _one_line(text: str) -> bool:
    return "Traceback" not in text


# --- lint -----------------------------------------------------------------------------------

def test_fuzz_lint(tmp_path):
    rng = random.Random(SEED)
    done = _deadline()
    sources = []
    for i, s in enumerate(_mutants(rng, GOOD, 60 * SCALE)):
        p = tmp_path / f"m{i:03d}.glsl"
        p.write_text(s, encoding="utf-8", errors="surrogatepass")
        sources.append(p)
        if done():
            break
    r = CliRunner().invoke(cli, ["lint", "--format", "json", str(tmp_path)])
    assert r.exception is None or isinstance(r.exception, SystemExit), (
        f"seed {SEED}: {r.exception!r}")
    assert r.exit_code in (0, 1) and _one_line(r.output)
    for d in json.loads(r.stdout):
        assert d["severity"] in ("error", "warning", "note") and d["message"]
        assert d["line"] is None or isinstance(d["line"], int)


# --- render ---------------------------------------------------------------------------------

def test_fuzz_render(tmp_path):
    rng = random.Random(SEED + 1)
    done = _deadline()
    tried = 0
    for s in _mutants(rng, GOOD, 40 * SCALE):
        src = tmp_path / "m.glsl"
        src.write_text(s, encoding="utf-8", errors="surrogatepass")
        out = tmp_path / "m.png"
        r = CliRunner().invoke(cli, ["render", str(src), "-o", str(out), "--size", "8x8",
                                     "--timeout", "10", "--compile-timeout", "20"])
        assert r.exception is None or isinstance(r.exception, SystemExit), (
            f"seed {SEED + 1}, input:\n{s}\n{r.exception!r}")
        assert r.exit_code in (0, 1) and _one_line(r.output), f"seed {SEED + 1}:\n{s}\n{r.output}"
        assert out.exists() == (r.exit_code == 0)
        assert sorted(p.name for p in tmp_path.iterdir()) == sorted(
            ["m.glsl"] + (["m.png"] if r.exit_code == 0 else []))
        out.unlink(missing_ok=True)
        tried += 1
        if done():
            break
    assert tried >= 1


# --- shadertoy.toml -------------------------------------------------------------------------

_VALUES: list[Any] = [True, False, 0, -1, 3, 2**63, 1.5, float("inf"), float("nan"), "",
                      "media/t.png", "../outside.png", "/etc/passwd", "Buffer A", "Cube A",
                      "webcam", "nearest", "mipmap", "repeat", [], [0, 1, 2, True],
                      [[0, 1.0, 2.0, True]], [[0, 65, True]], {"pass": "Buffer A"},
                      {"texture": "media/t.png"}, {"volume": "v.bin"}, {"keyboard": True},
                      {"media": "webcam", "still": "media/t.png"}, {"cubemap": "sky"}]
_KEYS = ["image", "buffer_a", "cube_a", "sound", "common", "script", "name", "tags", "iChannel0",
         "iChannel3", "iChannel4", "pass", "texture", "filter", "wrap", "vflip", "srgb", "mouse",
         "keys", "unknown"]


def _toml(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return {float("inf"): "inf"}.get(v, "nan" if v != v else repr(v))
    if isinstance(v, int):
        return str(v)
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, list):
        return "[" + ", ".join(_toml(x) for x in v) + "]"
    return "{ " + ", ".join(f"{k} = {_toml(x)}" for k, x in v.items()) + " }"


def _random_manifest(rng: random.Random) -> str:
    lines = []
    for _ in range(rng.randint(1, 6)):
        if rng.random() < 0.5:
            lines.append(f"[{rng.choice(_KEYS)}]")
        for _ in range(rng.randint(0, 3)):
            value = rng.choice(_VALUES)
            if isinstance(value, dict) and rng.random() < 0.5:
                value = {**value, rng.choice(_KEYS): rng.choice(_VALUES[:12])}
            lines.append(f"{rng.choice(_KEYS)} = {_toml(value)}")
    text = "\n".join(lines) + "\n"
    if rng.random() < 0.2:  # broken TOML too
        i = rng.randrange(len(text))
        text = text[:i] + rng.choice(["[", "=", '"', "\n[[", "\x00"]) + text[i:]
    return text


def test_fuzz_shadertoy_toml(tmp_path):
    rng = random.Random(SEED + 2)
    done = _deadline()
    d = tmp_path / "s"
    (d / "media").mkdir(parents=True)
    (d / "image.glsl").write_text(GOOD)
    (d / "buffer_a.glsl").write_text(GOOD)
    from shadertoy_cli.media.output import write_still
    import numpy as np

    write_still(d / "media" / "t.png", np.zeros((2, 2, 4), np.uint8))
    loaded = refused = 0
    for _ in range(400 * SCALE):
        text = _random_manifest(rng)
        (d / "shadertoy.toml").write_text(text, encoding="utf-8", errors="surrogatepass")
        try:
            shader = load_folder(d)
        except ShadertoyError as e:
            assert str(e).startswith(f"{d / 'shadertoy.toml'}") and "\n" not in e.message, (
                f"seed {SEED + 2}:\n{text}\n{e}")
            refused += 1
        except Exception as e:  # pragma: no cover - the failure this test exists to find
            pytest.fail(f"seed {SEED + 2}: {e!r} for\n{text}")
        else:
            for p in shader.passes.values():
                for ch in p.channels:
                    if ch is not None and ch.kind.value in ("texture", "volume", "cubemap"):
                        assert os.path.realpath(ch.source).startswith(os.path.realpath(d))
            loaded += 1
        if done():
            break
    assert loaded + refused >= 1


# --- the site's JSON ------------------------------------------------------------------------

def _nodes(obj: Any, path: tuple = ()) -> Iterator[tuple]:
    yield path
    if isinstance(obj, dict):
        for k, v in obj.items():
            yield from _nodes(v, path + (k,))
    elif isinstance(obj, list):
        for i, v in enumerate(obj):
            yield from _nodes(v, path + (i,))


_JSON_VALUES: list[Any] = [None, True, 0, -5, 257, 2**40, 1.5, "", "x" * 300, "../../etc",
                           "/media/a/../x.png", "/media/a/ok.png", "buffer", "texture", "volume",
                           "cubemap", "webcam", "Buffer A", "4dXGR8", [], {}, [{}], {"a": 1},
                           "\u0000", "\ud800"]


def _mutate_json(rng: random.Random, data: Any) -> Any:
    data = copy.deepcopy(data)
    for _ in range(rng.randint(1, 4)):
        paths = list(_nodes(data))[1:]
        if not paths:  # mutated down to a scalar
            break
        path = rng.choice(paths)
        parent = data
        for k in path[:-1]:
            parent = parent[k]
        op = rng.randrange(3)
        if op == 0:
            parent[path[-1]] = copy.deepcopy(rng.choice(_JSON_VALUES))
        elif op == 1:
            del parent[path[-1]]
        else:
            parent[path[-1]] = [parent[path[-1]]] if rng.random() < 0.5 else {
                "x": parent[path[-1]]}
    return data


def test_fuzz_site_json(tmp_path):
    rng = random.Random(SEED + 3)
    done = _deadline()
    sources = [json.loads((SITE / f"{n}.json").read_text()) for n in
               ("multipass_api", "player_export", "sound_media")]
    out = tmp_path / "out"
    out.mkdir()
    for i in range(400 * SCALE):
        data = _mutate_json(rng, rng.choice(sources))
        src = tmp_path / "s.json"
        src.write_text(json.dumps(data), encoding="utf-8", errors="surrogatepass")
        dest = out / f"d{i}"
        r = CliRunner().invoke(cli, ["import", str(src), str(dest), "--media",
                                     str(SITE / "media")])
        assert r.exception is None or isinstance(r.exception, SystemExit), (
            f"seed {SEED + 3}: {r.exception!r} for\n{json.dumps(data)[:2000]}")
        assert r.exit_code in (0, 1) and _one_line(r.output)
        if r.exit_code == 0:
            load_folder(dest)  # what import wrote loads
        else:
            assert r.stderr.count("\n") == 1, r.stderr
            assert not dest.exists()
        assert all(not p.name.startswith(".") for p in out.iterdir())  # no temp dirs left
        if done():
            break
