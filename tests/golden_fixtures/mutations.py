"""Small real changes to a shader's source, for checking that golden tolerances catch them.

Each function takes GLSL source and returns the changed source, or None when the shader has
nothing the change applies to (no light, no sphere). Used by tests/test_golden_mutations.py and
by measure.py (the numbers in docs/golden.md).
"""

from __future__ import annotations

import math
import re

FIVE_DEGREES = math.radians(5.0)


def light_5deg(code: str) -> str | None:
    """Turn the light direction by 5 degrees about the vertical axis."""
    c, s = f"{math.cos(FIVE_DEGREES):.7f}", f"{math.sin(FIVE_DEGREES):.7f}"
    rot = (f" toLight = vec3({c} * toLight.x - {s} * toLight.z, toLight.y, "
           f"{s} * toLight.x + {c} * toLight.z);")
    out, n = re.subn(r"(\bvec3 toLight = [^;]*;)", lambda m: m.group(1) + rot, code)
    return out if n else None


def radius_5pct(code: str) -> str | None:
    """Make every sphere 5% larger (in the sphere's distance function)."""
    if len(re.findall(r"\bsphereSDF\s*\(", code)) < 2:  # defined but never called
        return None
    out, n = re.subn(r"(return length\([^;]*\)\s*-\s*radius)\s*;", r"\1 * 1.05;", code)
    return out if n else None


def red_10pct(code: str) -> str | None:
    """Scale the red channel of the output by 0.9."""
    return _wrap(code, "    goldenBaseImage(fragColor, fragCoord);\n    fragColor.r *= 0.9;")




def _wrap(code: str, body: str) -> str | None:
    out, n = re.subn(r"\bvoid\s+mainImage\s*\(", "void goldenBaseImage(", code)
    if not n:
        return None
    return out + ("\nvoid mainImage(out vec4 fragColor, in vec2 fragCoord) {\n"
                  f"{body}\n}}\n")


def lsb_noise(code: str) -> str | None:
    """Not a real change: up to +-0.25/255 of per-pixel noise before quantisation, as a
    renderer with other rounding in its maths would give (some pixels move by 1/255)."""
    return _wrap(code, "    goldenBaseImage(fragColor, fragCoord);\n"
                       "    float n = fract(sin(dot(fragCoord, vec2(12.9898, 78.233))) * 43758.5453);\n"
                       "    fragColor.rgb += (n - 0.5) * 0.5 / 255.0;")


def subpixel_shift(code: str, shift: float = 0.001) -> str | None:
    """Not a real change: every pixel sampled ``shift`` pixels to the right, as maths with
    other rounding would place a ray (a few pixels right on an edge flip)."""
    return _wrap(code, f"    goldenBaseImage(fragColor, fragCoord + vec2({shift!r}, 0.0));")


def rounding_noise(code: str) -> str | None:
    """Both of the above: 1/1000 pixel shift and up to 1/255 per-pixel noise."""
    shifted = subpixel_shift(code)
    return lsb_noise(shifted.replace("goldenBaseImage", "goldenShiftedImage")) if shifted else None


#: changes a golden check must catch
SOURCE_MUTATIONS = {"light +5deg": light_5deg, "radius +5%": radius_5pct,
                    "red x0.9": red_10pct}
#: differences a golden check should let pass (stand-ins for another llvmpipe's rounding)
SOURCE_NOISE = {"1-LSB noise": lsb_noise, "1/1000 px shift": subpixel_shift,
                "1/100 px shift": lambda code: subpixel_shift(code, 0.01),
                "shift + noise": rounding_noise}
