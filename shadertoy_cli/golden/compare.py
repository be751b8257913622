"""Comparing two frames: shapes first, then metrics on 0-255 and NVIDIA FLIP, and the pictures
of a difference (a heatmap and an expected | actual | difference triptych).

Pure numpy (plus FLIP and Pillow for the pictures): no GL, no files except where a function
says it writes one. Frames are (h, w, c) uint8 arrays with row 0 at the top; only RGB is
compared (the site's canvas ignores the Image pass's alpha).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields, replace
from typing import Any

import numpy as np

# --- tolerances --------------------------------------------------------------------------------


@dataclass(frozen=True)
class Tolerance:
    """How far a render may stray from its reference and still pass. ``None`` turns a check off.

    The defaults were chosen by measurement on the chapters at 320x180 (docs/golden.md):
    llvmpipe renders them identically at any thread count; stand-ins for another build's
    rounding (1/255 noise, a 1/1000 pixel shift) stay at least 1.7x inside every limit; and
    each small real change (light turned 5 degrees, sphere 5% larger, red channel -10%, one
    frame later) goes at least 1.7x past one of them.
    """

    #: largest difference of one channel of one pixel, 0-255 (off by default: one flipped edge
    #: pixel says little)
    max_abs: float | None = None
    #: root mean square difference over all RGB values, 0-255
    rmse: float | None = 1.5
    #: a pixel "differs" when one of its channels differs by more than this, 0-255
    threshold: float = 2.0
    #: the fraction of pixels allowed to differ (by more than ``threshold``)
    max_fraction: float | None = 0.005
    #: mean NVIDIA FLIP error (0 = identical, 1 = as different as can be); loose, because
    #: FLIP scores invisible 1/255 noise at 0.01 or more
    flip_mean: float | None = 0.03

    @classmethod
    def exact(cls) -> "Tolerance":
        return cls(max_abs=0, rmse=0, threshold=0, max_fraction=0, flip_mean=0)

    def updated(self, values: dict[str, Any]) -> "Tolerance":
        """A copy with ``values`` (keys as in :data:`TOLERANCE_KEYS`) replacing these."""
        kw = {TOLERANCE_KEYS[k]: v for k, v in values.items()}
        return replace(self, **kw)

    def as_keys(self) -> dict[str, float | None]:
        """This tolerance as manifest keys (see :data:`TOLERANCE_KEYS`)."""
        back = {v: k for k, v in TOLERANCE_KEYS.items()}
        return {back[f.name]: getattr(self, f.name) for f in fields(self)}


#: manifest key -> Tolerance field. The keys are what a manifest or chapter.toml writes.
TOLERANCE_KEYS = {
    "max_abs": "max_abs",
    "rmse": "rmse",
    "pixel_threshold": "threshold",
    "max_differing": "max_fraction",
    "flip_mean": "flip_mean",
}

#: manifest keys whose value may be ``false`` (check off); pixel_threshold always applies.
OPTIONAL_KEYS = {"max_abs", "rmse", "max_differing", "flip_mean"}


# --- metrics -----------------------------------------------------------------------------------


@dataclass(frozen=True)
class Metrics:
    max_abs: int
    rmse: float
    differing: int  # pixels with a channel differing by more than ``threshold``
    pixels: int
    threshold: float
    flip_mean: float

    @property
    def fraction(self) -> float:
        return self.differing / self.pixels if self.pixels else 0.0


@dataclass(frozen=True)
class Failure:
    """One metric over its tolerance."""

    metric: str  # the manifest key: "rmse", "max_differing", ...
    value: float
    tolerance: float
    threshold: float = 0.0

    def describe(self) -> str:
        return f"{describe_metric(self.metric, self.value, self.threshold)} > " \
               f"{format_value(self.metric, self.tolerance)}"


def format_value(metric: str, value: float) -> str:
    if metric == "max_differing":
        pct = value * 100
        return f"{pct:.3g}%" if pct >= 0.001 or pct == 0 else f"{pct:.2e}%"
    if metric == "max_abs":
        return f"{value:g}"
    if metric == "flip_mean":
        return f"{value:.4f}"
    return f"{value:.3f}"


def describe_metric(metric: str, value: float, threshold: float = 0.0) -> str:
    if metric == "max_differing":
        return f"differing pixels (> {threshold:g}/255) {format_value(metric, value)}"
    return f"{metric} {format_value(metric, value)}"


@dataclass(frozen=True)
class Comparison:
    """The outcome of comparing one render with its reference."""

    metrics: Metrics | None
    failures: tuple[Failure, ...] = ()
    shape_error: str | None = None
    flip_map: np.ndarray | None = field(default=None, repr=False, compare=False)

    @property
    def passed(self) -> bool:
        return self.shape_error is None and not self.failures

    def summary(self) -> str:
        """What failed, in one line ("" when it passed)."""
        if self.shape_error:
            return self.shape_error
        return "; ".join(f.describe() for f in self.failures)


def rgb(arr: np.ndarray) -> np.ndarray:
    """The RGB channels of an (h, w[, c]) image as uint8 (grey is repeated, alpha dropped)."""
    a = np.asarray(arr)
    if a.dtype != np.uint8:
        a = np.floor(np.clip(a.astype(np.float64), 0.0, 1.0) * 255.0 + 0.5).astype(np.uint8)
    if a.ndim == 2:
        a = a[..., None]
    if a.shape[2] < 3:
        a = np.repeat(a[..., :1], 3, axis=2)
    return np.ascontiguousarray(a[..., :3])


def size_of(arr: np.ndarray) -> str:
    return f"{arr.shape[1]}x{arr.shape[0]}"


def flip_error(expected: np.ndarray, actual: np.ndarray) -> tuple[np.ndarray, float]:
    """NVIDIA FLIP (LDR, 67 pixels per degree): the (h, w) error map in 0..1 and its mean."""
    import flip_evaluator

    ref = rgb(expected).astype(np.float32) / 255.0
    test = rgb(actual).astype(np.float32) / 255.0
    emap, mean, _ = flip_evaluator.evaluate(ref, test, "LDR", applyMagma=False)
    return np.asarray(emap, dtype=np.float32).reshape(ref.shape[:2]), float(mean)


def measure(expected: np.ndarray, actual: np.ndarray, threshold: float = 2.0,
            with_flip: bool = True) -> tuple[Metrics, np.ndarray | None]:
    """The metrics of two same-sized frames, and FLIP's error map (None when identical)."""
    e, a = rgb(expected), rgb(actual)
    pixels = e.shape[0] * e.shape[1]
    if np.array_equal(e, a):
        return Metrics(0, 0.0, 0, pixels, threshold, 0.0), None
    d = np.abs(e.astype(np.int16) - a.astype(np.int16))
    per_pixel = d.max(axis=2)
    rmse = math.sqrt(float(np.mean(d.astype(np.float64) ** 2)))
    differing = int(np.count_nonzero(per_pixel > threshold))
    fmap, fmean = flip_error(e, a) if with_flip else (None, 0.0)
    return Metrics(int(per_pixel.max()), rmse, differing, pixels, threshold, fmean), fmap


def compare(expected: np.ndarray, actual: np.ndarray, tol: Tolerance = Tolerance()) -> Comparison:
    """Compare ``actual`` with ``expected``: a size mismatch first, then each metric's limit."""
    if expected.shape[:2] != actual.shape[:2]:
        return Comparison(None, (), f"size mismatch: the reference is {size_of(expected)}, "
                                    f"the render is {size_of(actual)}")
    metrics, fmap = measure(expected, actual, tol.threshold, with_flip=tol.flip_mean is not None)
    checks = [("max_abs", metrics.max_abs, tol.max_abs), ("rmse", metrics.rmse, tol.rmse),
              ("max_differing", metrics.fraction, tol.max_fraction),
              ("flip_mean", metrics.flip_mean, tol.flip_mean)]
    failures = tuple(Failure(name, value, limit, tol.threshold)
                     for name, value, limit in checks if limit is not None and value > limit)
    return Comparison(metrics, failures, None, fmap)


# --- pictures of a difference ------------------------------------------------------------------

#: colour of pixels that differ, but by no more than the threshold
_SMALL = np.array([40, 110, 230], np.float32)
# a heat ramp for pixels beyond the threshold: red -> orange -> yellow -> white
_RAMP = np.array([[200, 20, 20], [255, 120, 0], [255, 230, 40], [255, 255, 255]], np.float32)


def _ramp(v: np.ndarray) -> np.ndarray:
    """Colours along :data:`_RAMP` for ``v`` in 0..1."""
    x = np.clip(v, 0.0, 1.0) * (len(_RAMP) - 1)
    i = np.minimum(x.astype(int), len(_RAMP) - 2)
    t = (x - i)[..., None]
    return _RAMP[i] * (1 - t) + _RAMP[i + 1] * t


def heatmap(expected: np.ndarray, actual: np.ndarray, threshold: float = 2.0) -> np.ndarray:
    """An RGB picture of where two frames differ, over a dim grey copy of the reference.

    Pixels that differ by at most ``threshold`` are blue; beyond it they run red -> yellow ->
    white with the size of the difference (on a square-root scale, so small ones show).
    """
    e, a = rgb(expected), rgb(actual)
    grey = e.astype(np.float32) @ np.array([0.299, 0.587, 0.114], np.float32)
    out = np.repeat((grey * 0.25)[..., None], 3, axis=2)
    if e.shape == a.shape:
        d = np.abs(e.astype(np.int16) - a.astype(np.int16)).max(axis=2).astype(np.float32)
        small = (d > 0) & (d <= threshold)
        big = d > threshold
        out[small] = _SMALL
        if big.any():
            span = max(255.0 - threshold, 1.0)
            out[big] = _ramp(np.sqrt((d[big] - threshold) / span))
    return np.clip(out + 0.5, 0, 255).astype(np.uint8)


def _scale_for(w: int, h: int) -> int:
    """An integer magnification that makes a small frame big enough to see single pixels."""
    return max(1, min(4, 480 // max(w, 1), 270 // max(h, 1)))


def _font(size: int) -> Any:
    from PIL import ImageFont

    try:
        return ImageFont.load_default(size=size)
    except TypeError:  # Pillow without FreeType
        return ImageFont.load_default()


def triptych(expected: np.ndarray, actual: np.ndarray, title: str, captions: tuple[str, str, str],
             threshold: float = 2.0) -> np.ndarray:
    """Expected | actual | difference side by side, magnified, with a title and a caption each.

    Frames of different sizes are shown at their own sizes (the difference panel then only
    says so)."""
    from PIL import Image, ImageDraw

    e, a = rgb(expected), rgb(actual)
    scale = _scale_for(max(e.shape[1], a.shape[1]), max(e.shape[0], a.shape[0]))
    panels = [e, a, heatmap(e, a, threshold) if e.shape == a.shape else
              np.full_like(e, 24)]
    imgs = [Image.fromarray(p).resize((p.shape[1] * scale, p.shape[0] * scale),
                                      Image.Resampling.NEAREST) for p in panels]
    pad, title_h, cap_h = 8, 26, 40
    pw = max(i.width for i in imgs)
    ph = max(i.height for i in imgs)
    W = pad + 3 * (pw + pad)
    H = title_h + ph + cap_h + pad
    canvas = Image.new("RGB", (W, H), (32, 32, 36))
    draw = ImageDraw.Draw(canvas)
    draw.text((pad, 5), title, fill=(240, 240, 240), font=_font(15))
    small = _font(13)
    for k, (img, cap) in enumerate(zip(imgs, captions)):
        x = pad + k * (pw + pad)
        canvas.paste(img, (x, title_h))
        draw.text((x, title_h + ph + 4), cap, fill=(210, 210, 210), font=small)
    x = pad + 2 * (pw + pad)
    legend_y = title_h + ph + 22
    draw.rectangle((x, legend_y + 3, x + 10, legend_y + 12), fill=tuple(int(v) for v in _SMALL))
    draw.text((x + 14, legend_y), f"<= {threshold:g}/255", fill=(170, 170, 170), font=small)
    bar_x = x + 14 + int(draw.textlength(f"<= {threshold:g}/255", font=small)) + 12
    for i in range(60):
        col = tuple(int(v) for v in _ramp(np.array([i / 59]))[0])
        draw.line((bar_x + i, legend_y + 3, bar_x + i, legend_y + 12), fill=col)
    draw.text((bar_x + 64, legend_y), "more", fill=(170, 170, 170), font=small)
    if e.shape != a.shape:
        draw.text((x + 10, title_h + 10), "sizes differ:\nno difference image",
                  fill=(240, 120, 90), font=small)
    return np.asarray(canvas)
