"""The tutorial chapters: their files follow the rules, and their renders show the idea.

Every render check here looks for something only a correct picture has (the orbiting sphere's
path, the checkerboard's alternation, the lit side of a sphere ...), at small sizes so the whole
file runs in well under a minute on llvmpipe. Variants of a chapter are made by editing one
``#define`` or constant in its source, which is also what the chapter READMEs suggest trying.
"""

from __future__ import annotations

import functools
import re
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from shadertoy_cli.frame import FrameInputs
from shadertoy_cli.render.api import render_frame
from shadertoy_cli.shader import Shader

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

CHAPTERS = Path(__file__).resolve().parent.parent / "chapters"
CHAPTER_DIRS = sorted(p for p in CHAPTERS.iterdir() if p.is_dir() and re.match(r"\d\d-", p.name))
NAMES = [p.name for p in CHAPTER_DIRS]
SIZE = (160, 90)
W, H = SIZE

# The wrapper shadertoy.com puts around an Image pass (what glslangValidator must accept).
SITE_WRAPPER = """#version 300 es
#ifdef GL_ES
precision highp float;
precision highp int;
precision mediump sampler3D;
#endif
#define HW_PERFORMANCE 1
uniform vec3 iResolution; uniform float iTime; uniform float iChannelTime[4];
uniform vec4 iMouse; uniform vec4 iDate; uniform float iSampleRate;
uniform vec3 iChannelResolution[4]; uniform int iFrame; uniform float iTimeDelta;
uniform float iFrameRate;
uniform sampler2D iChannel0; uniform sampler2D iChannel1;
uniform sampler2D iChannel2; uniform sampler2D iChannel3;
void mainImage(out vec4 c, in vec2 f);
out vec4 shadertoy_out_color;
void main(){ vec4 color = vec4(0.0,0.0,0.0,1.0); mainImage(color, gl_FragCoord.xy);
  shadertoy_out_color = vec4(color.xyz, 1.0); }
"""


def chapter(prefix: str) -> Path:
    for p in CHAPTER_DIRS:
        if p.name.startswith(prefix):
            return p
    raise AssertionError(f"no chapter {prefix}")


def source(prefix: str) -> str:
    return (chapter(prefix) / "image.glsl").read_text(encoding="utf-8")


def variant(prefix: str, *edits: tuple[str, str]) -> str:
    """The chapter's source with each (old, new) edit applied; each old text must be there."""
    code = source(prefix)
    for old, new in edits:
        assert old in code, f"{prefix}: expected to find {old!r} in image.glsl"
        code = code.replace(old, new)
    return code


@functools.lru_cache(maxsize=None)
def render(prefix: str, time: float, edits: tuple[tuple[str, str], ...] = ()) -> np.ndarray:
    """RGB float image in 0..255, row 0 = top."""
    shader = Shader.from_code(variant(prefix, *edits), path=f"{prefix}/image.glsl")
    img = render_frame(shader, size=SIZE, inputs=FrameInputs(time=time))
    return img[:, :, :3].astype(np.float64)


def centroid(mask: np.ndarray) -> tuple[float, float]:
    ys, xs = np.nonzero(mask)
    assert len(xs) > 0, "mask is empty"
    return float(xs.mean()), float(ys.mean())


def reds(img: np.ndarray) -> np.ndarray:
    r, g, b = img[..., 0], img[..., 1], img[..., 2]
    return (r > 1.4 * g) & (r > 1.4 * b)


def luminance(img: np.ndarray) -> np.ndarray:
    return img @ np.array([0.2126, 0.7152, 0.0722])


NO_FOG = ("float fog = clamp(d / MAX_DIST, 0.0, 1.0);", "float fog = 0.0;")
NO_GROUND = ("planeSDF(p, 0.0)", "planeSDF(p, -1000.0)")


# --- the files --------------------------------------------------------------------------------

def test_twelve_chapters_in_order():
    assert [n[:2] for n in NAMES] == [f"{i:02d}" for i in range(1, 13)]
    for n in NAMES:
        assert re.fullmatch(r"\d\d-[a-z0-9]+(-[a-z0-9]+)*", n), n


@pytest.mark.parametrize("name", NAMES)
def test_chapter_toml_schema(name):
    meta = tomllib.loads((CHAPTERS / name / "chapter.toml").read_text(encoding="utf-8"))
    assert set(meta) == {"title", "size", "still_time", "gif", "golden"}
    assert isinstance(meta["title"], str) and meta["title"]
    assert len(meta["size"]) == 2 and all(isinstance(v, int) and v > 0 for v in meta["size"])
    assert isinstance(meta["still_time"], float)
    assert set(meta["gif"]) == {"duration", "fps"}
    assert meta["gif"]["duration"] > 0 and meta["gif"]["fps"] > 0
    # times, plus any tolerance key of docs/golden.md
    assert "times" in meta["golden"] and set(meta["golden"]) <= {
        "times", "size", "fps", "max_abs", "rmse", "pixel_threshold", "max_differing", "flip_mean"}
    times = meta["golden"]["times"]
    assert len(times) >= 2 and all(isinstance(t, float) for t in times)


@pytest.mark.parametrize("name", NAMES)
def test_image_glsl_pastes_into_the_site(name):
    raw = (CHAPTERS / name / "image.glsl").read_bytes()
    code = raw.decode("ascii")  # ASCII throughout, comments included
    no_comments = re.sub(r"//[^\n]*|/\*.*?\*/", "", code, flags=re.S)
    assert "#version" not in no_comments
    assert not re.search(r"\buniform\b", no_comments)
    assert "#include" not in no_comments
    assert not re.search(r"\b(texture2D|gl_FragColor)\b", no_comments)
    assert re.search(r"void\s+mainImage\s*\(\s*out\s+vec4\s+fragColor\s*,\s*in\s+vec2\s+fragCoord\s*\)",
                     no_comments)
    for const in (r"const int MAX_STEPS", r"const float SURFACE_DIST", r"const float MAX_DIST"):
        assert re.search(const + r"\s*=", no_comments), f"{name}: missing {const}"
    assert re.search(r"\brayMarch\s*\(", no_comments)


def test_the_tutorials_function_names():
    assert "getDistanceToScene(" in source("01") and "unionSDF(" in source("01")
    for prefix in ["02", "03", "04", "05", "06", "07", "08", "09", "10", "11", "12"]:
        code = source(prefix)
        assert "getClosestObject(" in code and "unionObject(" in code, prefix
    for prefix in ["03", "04", "05", "06", "07", "08", "09", "10", "11", "12"]:
        assert "vec3 getNormal(" in source(prefix), prefix
    for prefix in ["04", "05", "06", "07", "08", "09", "10", "11", "12"]:
        assert "vec3 getLighting(" in source(prefix), prefix
    assert "#define CENTRAL_DIFFERENCES" in source("03")
    assert "#define LIGHT_MODE" in source("04")
    assert "#define SOFT_SHADOWS" in source("07")
    assert "#define AMBIENT_OCCLUSION" in source("08")


def test_noise_hashes_use_no_sine():
    for prefix in ("11", "12"):
        hash_fn = re.search(r"float hash13\(vec3 p\) \{(.*?)\n\}", source(prefix), re.S)
        assert hash_fn and "sin" not in hash_fn.group(1)
        assert "43758" not in source(prefix)


@pytest.mark.skipif(shutil.which("glslangValidator") is None, reason="glslangValidator not installed")
@pytest.mark.parametrize("name", NAMES)
def test_glslang_accepts_wrapped_source(name, tmp_path):
    f = tmp_path / "image.frag"
    f.write_text(SITE_WRAPPER + source(name[:2]), encoding="ascii")
    r = subprocess.run(["glslangValidator", str(f)], capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr


@pytest.mark.parametrize("name", NAMES)
def test_readme_embeds_a_small_still(name):
    from PIL import Image

    readme = (CHAPTERS / name / "README.md").read_text(encoding="utf-8")
    assert "![](still.png)" in readme
    assert "Things to try" in readme
    still = CHAPTERS / name / "still.png"
    assert still.stat().st_size < 60_000
    with Image.open(still) as im:
        assert im.size == (320, 180)


# --- what the renders show --------------------------------------------------------------------

def test_01_sphere_orbits_in_a_circle():
    # Without the ground, only the sphere is lit (brighter than the black of "nothing hit").
    only_sphere = (("return unionSDF(sphere, ground);", "return sphere;"),)
    masks = {t: render("01", t, only_sphere).max(axis=2) > 10 for t in (0.0, 1.0, 2.0, 3.0)}
    (x0, y0), (x2, y2) = centroid(masks[0.0]), centroid(masks[2.0])
    # t = 0 and t = 2 are opposite ends of the circle: mirror images left and right.
    assert x0 > W / 2 + 10 and x2 < W / 2 - 10
    assert abs((x0 - W / 2) + (x2 - W / 2)) < 2
    assert abs(y0 - y2) < 1
    # t = 1 is the near side of the circle (bigger), t = 3 the far side (smaller).
    assert masks[1.0].sum() > 2 * masks[3.0].sum()
    assert abs(centroid(masks[1.0])[0] - W / 2) < 2 and abs(centroid(masks[3.0])[0] - W / 2) < 2


def test_01_grey_is_distance():
    img = render("01", 2.0)
    assert img[0].max() < 1  # sky: the rays reached MAX_DIST
    column = img[H // 2:, W - 5, 0]  # ground only, right edge: brighter the nearer it is
    assert np.all(np.diff(column) >= -1) and column[-1] > column[0] + 30
    assert np.ptp(img, axis=2).max() == 0  # grey


def test_02_checkerboard_and_fog():
    img = render("02", 2.0)
    row = luminance(img[-3])  # nearest ground
    light = row > row.mean()
    assert np.count_nonzero(np.diff(light.astype(int))) >= 4  # alternates across the row
    assert luminance(img[-3]).max() - luminance(img[-3]).min() > 80
    sky = img[0].mean(axis=0)
    assert np.allclose(sky, 255 * np.array([0.62, 0.74, 0.86]), atol=2)
    # The red sphere is where chapter 1's sphere is (at t = 2, left of centre).
    assert centroid(reds(img))[0] < W / 2 - 10
    # Fog: far ground is closer to the sky colour than near ground.
    assert np.abs(img[H // 2 - 8] - sky).mean() < np.abs(img[-3] - sky).mean()


def test_03_normals_as_colours():
    img = render("03", 1.0, (NO_FOG,))  # sphere straight ahead at t = 1
    sphere = img[H // 2 - 12:H // 2 + 12, W // 2 - 3:W // 2 + 3]
    r, g, b = sphere[..., 0].mean(), sphere[..., 1].mean(), sphere[..., 2].mean()
    assert b > 220 and b > r + 60 and b > g + 50  # facing the camera (+z)
    floor = img[-2, 5]
    assert floor[1] > 250 and abs(floor[0] - 128) < 3 and abs(floor[2] - 128) < 3  # up (+y)
    # The sphere's right edge leans to +x (red), its left edge to -x.
    xs = np.nonzero(reds(img).any(axis=0) | (img[..., 2] > 200).any(axis=0))[0]
    row = img[H // 2 - 5]
    assert row[xs.max() - 2, 0] > row[xs.min() + 2, 0] + 100


def test_03_forward_and_central_differences_agree():
    central = render("03", 1.0)
    forward = render("03", 1.0, (("#define CENTRAL_DIFFERENCES", ""),))
    diff = np.abs(central - forward)
    assert diff.mean() < 1.0 and diff.max() < 40


@pytest.mark.parametrize("mode", ["0", "1"])
def test_04_lit_side_is_brighter(mode):
    # At t = 1 the sphere is straight ahead and both lights are off to the left (-x);
    # at t = 3 they are to the right.
    for t, lit_left in ((1.0, True), (3.0, False)):
        img = render("04", t, (("#define LIGHT_MODE 1", f"#define LIGHT_MODE {mode}"),))
        mask = reds(img)
        cx, _ = centroid(mask)
        lum = luminance(img)
        left = lum[mask & (np.arange(W) < cx - 2)[None, :]].mean()
        right = lum[mask & (np.arange(W) > cx + 2)[None, :]].mean()
        margin = 25 if mode == "0" else 12  # the point light is higher up: less contrast
        assert (left > right + margin) if lit_left else (right > left + margin), (t, left, right)


def test_04_toon_lighting_has_few_levels():
    toon = render("04", 1.0, (("#define LIGHT_MODE 1", "#define LIGHT_MODE 2"), NO_FOG))
    smooth = render("04", 1.0, (NO_FOG,))
    def levels(img):
        return len(np.unique(img[reds(img)].astype(np.uint8), axis=0))
    assert levels(toon) <= 4  # TOON_LEVELS bands plus the unlit ambient
    assert levels(smooth) > 20


def test_04_light_moves():
    assert np.abs(render("04", 0.5) - render("04", 1.5)).mean() > 2


def classify_05(img):
    r, g, b = img[..., 0], img[..., 1], img[..., 2]
    return {
        "red": (r > 1.4 * g) & (r > 1.4 * b),
        "green": (g > 1.25 * r) & (g > 1.2 * b),
        "blue": (b > 1.4 * r) & (b > 1.15 * g),
    }


def test_05_three_transformed_objects():
    m = classify_05(render("05", 2.0))
    xs = {k: centroid(v)[0] for k, v in m.items()}
    assert xs["red"] < W / 3 < xs["green"] < 2 * W / 3 < xs["blue"]
    assert abs(xs["green"] - W / 2) < 2
    # Translation: the sphere goes round a circle (up at t = 1, down at t = 3).
    up, down = classify_05(render("05", 1.0))["red"], classify_05(render("05", 3.0))["red"]
    assert centroid(up)[1] < centroid(down)[1] - 3
    # Scale: the box is biggest at t = 1 (scale 1.35) and smallest at t = 3 (0.65).
    big, small = classify_05(render("05", 1.0))["green"], classify_05(render("05", 3.0))["green"]
    assert big.sum() > 3 * small.sum()
    # Rotation: the box's outline changes as it tumbles.
    b05, b15 = classify_05(render("05", 0.5))["blue"], classify_05(render("05", 1.5))["blue"]
    assert (b05 ^ b15).sum() > 0.2 * b05.sum()


def test_06_repetition_is_periodic():
    a, b, c = render("06", 0.5), render("06", 2.5), render("06", 4.5)
    unfogged = render("06", 0.5, (NO_FOG,))
    # The camera moves one cell (4 units) in 4 seconds: the picture repeats exactly.
    assert np.abs(a - c).mean() < 0.5
    assert np.abs(a - b).mean() > 5
    # The camera sits on a cell border, so the spheres are mirror-symmetric left and right.
    mask = reds(unfogged)
    assert mask.mean() > 0.15
    assert (mask & mask[:, ::-1]).sum() > 0.95 * mask.sum()
    # Spheres are repeated across the picture: many separate columns of red in one row.
    row = mask[int(H * 0.45)]
    assert np.count_nonzero(np.diff(row.astype(int)) == 1) >= 4


def test_06_different_cells_break_the_symmetry():
    mask = reds(render("06", 0.5, (("// #define DIFFERENT_CELLS", "#define DIFFERENT_CELLS"),
                                   NO_FOG)))
    assert (mask & mask[:, ::-1]).sum() < 0.9 * mask.sum()


NO_SHADOW = ("diffuse *= getShadow(p + normal * SURFACE_DIST * 2.0, toLight, lightDist);", "")


def test_07_shadows_darken_the_ground():
    lit = render("07", 2.0, (NO_SHADOW,))
    soft = render("07", 2.0)
    hard = render("07", 2.0, (("#define SOFT_SHADOWS", ""),))
    for img in (soft, hard):
        assert (img - lit).max() <= 1  # a shadow never adds light
        darker = luminance(lit) - luminance(img) > 20
        assert darker.mean() > 0.05
        # Shadowed floor pixels are much darker than lit floor pixels.
        assert luminance(img)[darker].mean() < 0.75 * luminance(lit)[darker].mean()
    # Soft shadows have a penumbra: many more partly-lit pixels than hard ones.
    def partial(img):
        ratio = (luminance(img) + 1) / (luminance(lit) + 1)
        return ((ratio > 0.6) & (ratio < 0.95)).sum()
    assert partial(soft) > 1.5 * partial(hard)


def test_08_ambient_occlusion_darkens_creases():
    on = render("08", 2.0)
    off = render("08", 2.0, (("#define AMBIENT_OCCLUSION", ""),))
    darkening = luminance(off) - luminance(on)
    assert darkening.min() >= -1  # occlusion never brightens
    assert darkening.max() > 20
    assert (darkening > 5).mean() > 0.03
    # Open floor in the corridor straight ahead, far from any sphere, is hardly touched...
    assert darkening[-3, W // 2 - 2:W // 2 + 2].max() < 3
    # ... while the floor right under the near spheres (where they touch it) is darkened.
    mask = reds(on)
    cols = np.nonzero(mask[int(H * 0.55)])[0]
    assert len(cols) > 0
    strongest = np.unravel_index(np.argmax(darkening), darkening.shape)
    assert strongest[0] > H * 0.3  # in the lower part of the picture, at the spheres' feet


def objects_09(t, edits=()):
    img = render("09", t, (NO_GROUND,) + tuple(edits))  # missed rays fog into the sky colour
    sky = img[0, 0]
    return np.abs(img - sky).sum(axis=2) > 6


def test_09_three_blends_and_they_move():
    sharp = (("const float BLEND_K = 0.4;", "const float BLEND_K = 0.0001;"),)
    smooth, hard = objects_09(1.0), objects_09(1.0, sharp)
    third = W // 3
    left, centre, right = slice(0, third), slice(third, 2 * third), slice(2 * third, W)
    # Smooth union fills the crease between box and sphere: more than the sharp union.
    assert smooth[:, left].sum() > hard[:, left].sum() + 5
    # Smooth intersection rounds off the edges: less than the sharp intersection.
    assert smooth[:, right].sum() < hard[:, right].sum() - 5
    # Intersection keeps less than subtraction, which keeps less than union.
    assert smooth[:, right].sum() < smooth[:, centre].sum() < smooth[:, left].sum()
    # The sphere slides: the silhouettes change over time.
    assert (objects_09(0.0) ^ objects_09(1.0)).sum() > 50


def test_10_sponge_has_holes_and_turns():
    cube = (("const int MENGER_ITERATIONS = 4;", "const int MENGER_ITERATIONS = 0;"),)
    solid, sponge = objects_10(0.0, cube), objects_10(0.0)
    assert solid.sum() > 500
    # Inside the solid cube's outline, the sky shows through the biggest tunnels ...
    assert (solid & ~sponge).sum() > 10
    assert not (sponge & ~solid).any()  # ... and nothing pokes outside the cube.
    # The smaller holes are dark pits all over the faces: far more contrast than a plain cube.
    lum_sponge = luminance(render("10", 0.0, (NO_GROUND,)))[solid & sponge]
    lum_cube = luminance(render("10", 0.0, (NO_GROUND,) + cube))[solid]
    assert lum_sponge.std() > 3 * lum_cube.std() and lum_sponge.std() > 15
    # A quarter turn every 4 seconds: t = 4 looks like t = 0, t = 2 does not.
    assert np.abs(render("10", 0.0) - render("10", 4.0)).mean() < 0.5
    assert np.abs(render("10", 0.0) - render("10", 2.0)).mean() > 3


def objects_10(t, edits=()):
    img = render("10", t, (NO_GROUND,) + tuple(edits))
    sky = img[0, 0]
    return np.abs(img - sky).sum(axis=2) > 6


def test_11_marble_veins():
    img = render("11", 2.0)
    plain = render("11", 2.0, (("marble(q));", "vec3(0.9, 0.88, 0.82));"),))
    changed = np.abs(img - plain).sum(axis=2) > 6
    assert changed.mean() > 0.1  # the sponge's colour comes from the noise
    # Only the sponge changes: the floor at the bottom corners is untouched.
    assert not changed[-10:, :10].any() and not changed[-10:, -10:].any()
    # Dark green veins run through pale stone.
    r, g = img[..., 0], img[..., 1]
    veins = changed & (g > r + 8) & (luminance(img) < 170)
    assert 0.01 < veins.sum() / changed.sum() < 0.5
    # Turbulence bends the veins: straight stripes give a different picture.
    straight = render("11", 2.0, (("const float MARBLE_TURBULENCE = 5.0;",
                                   "const float MARBLE_TURBULENCE = 0.0;"),))
    assert np.abs(straight - img).mean() > 2


def test_12_fog_lies_low_and_has_shape():
    no_fog = (("const float FOG_DENSITY = 12.0;", "const float FOG_DENSITY = 0.0;"),)
    foggy, clear = render("12", 3.0), render("12", 3.0, no_fog)
    diff = np.abs(foggy - clear).sum(axis=2)
    top, bottom = diff[: H // 4].mean(), diff[-H // 3:].mean()
    assert bottom > 20 and bottom > 4 * top  # a ground fog, not a haze over everything
    # Show the fog's transmittance (1 = clear air) instead of the picture.
    show = (("col = col * fogBank.a + fogBank.rgb;", "col = vec3(fogBank.a);"),
            ("col = pow(col, vec3(1.0 / 2.2));", ""))
    transmittance = render("12", 3.0, show)[..., 0] / 255
    assert transmittance[:20].mean() > 0.85 and transmittance[-30:].mean() < 0.75
    # Billows, not a flat veil: along each row of the lower picture (left and right of the
    # sponge) the fog's thickness varies a lot; uniform density would vary smoothly.
    low = transmittance[-40:]
    sides = np.concatenate([low[:, :40], low[:, -40:]], axis=1)
    assert sides.std(axis=1).mean() > 0.05
    # It drifts.
    assert np.abs(render("12", 1.0) - foggy).mean() > 2
