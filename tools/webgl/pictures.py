"""Pictures of a comparison: ours, WebGL2's and their difference side by side."""

from __future__ import annotations

from pathlib import Path

import numpy as np


def save_side_by_side(path: Path, ours: np.ndarray, webgl: np.ndarray) -> None:
    from PIL import Image

    d = np.abs(ours.astype(np.int16) - webgl.astype(np.int16))
    diff = np.clip(d * 16, 0, 255).astype(np.uint8)
    diff[..., 3] = 255
    gap = np.full((ours.shape[0], 4, 4), 255, np.uint8)
    img = np.concatenate([ours, gap, webgl, gap, diff], axis=1)
    path.parent.mkdir(parents=True, exist_ok=True)
    Image.fromarray(img[..., :3]).save(path)
