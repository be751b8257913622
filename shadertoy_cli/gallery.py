"""The contact sheet: every chapter's still in a labelled grid, one PNG."""

from __future__ import annotations

import math

import numpy as np

from shadertoy_cli.media import output
from shadertoy_cli.chapters import require_chapters
from shadertoy_cli.frame import single_frame
from shadertoy_cli.render.api import render_frame
from shadertoy_cli.shader import load_folder

LABEL_H = 22
GAP = 6
BG = (24, 24, 28)


def contact_sheet(path: str, *, size: tuple[int, int] = (320, 180), columns: int = 4) -> str:
    """Render each chapter's still at ``size`` and write them as a labelled grid to ``path``."""
    from PIL import Image, ImageDraw, ImageFont

    chapters = require_chapters()
    w, h = size
    rows = math.ceil(len(chapters) / columns)
    sheet = Image.new("RGB", (columns * (w + GAP) + GAP, rows * (h + LABEL_H + GAP) + GAP), BG)
    draw = ImageDraw.Draw(sheet)
    try:
        font = ImageFont.load_default(size=14)
    except TypeError:  # Pillow < 10.1
        font = ImageFont.load_default()
    for i, ch in enumerate(chapters):
        arr = render_frame(load_folder(ch.path), size, single_frame(time=ch.still_time))
        x = GAP + (i % columns) * (w + GAP)
        y = GAP + (i // columns) * (h + LABEL_H + GAP)
        sheet.paste(Image.fromarray(np.ascontiguousarray(arr[..., :3])), (x, y + LABEL_H))
        draw.text((x + 2, y + 3), f"{ch.number}  {ch.title}", fill=(230, 230, 230), font=font)
    output.write_still(path, np.asarray(sheet.convert("RGBA")))
    return path
