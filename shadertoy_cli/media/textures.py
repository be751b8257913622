"""Channel inputs as pixel data: image files, cubemaps, volumes.

Pure numpy (files read with OpenImageIO); the renderer turns these arrays into GL textures.
"""

from __future__ import annotations

import struct
from pathlib import Path

import numpy as np

from shadertoy_cli.errors import InputError
from shadertoy_cli.media.output import read_image

IMAGE_SUFFIXES = {".png", ".jpg", ".jpeg", ".exr", ".hdr", ".tif", ".tiff", ".bmp", ".tga",
                  ".webp", ".gif"}
MAX_TEXTURE = 8192


def read_rgba(path: str | Path) -> np.ndarray:
    """An image file as (h, w, 4) RGBA, row 0 = top of the file; uint8 for 8-bit files, float32
    otherwise. Grey becomes (g, g, g, 1), RGB gets alpha 1, as a browser decodes images."""
    a = read_image(path, max_side=MAX_TEXTURE)
    one = 255 if a.dtype == np.uint8 else 1.0
    c = a.shape[2]
    if c == 1:
        a = np.concatenate([a, a, a, np.full_like(a, one)], axis=2)
    elif c == 2:
        a = np.concatenate([a[..., :1]] * 3 + [a[..., 1:2]], axis=2)
    elif c == 3:
        a = np.concatenate([a, np.full_like(a[..., :1], one)], axis=2)
    elif c > 4:
        a = a[..., :4]
    return np.ascontiguousarray(a)


def cubemap_faces(source: str | Path) -> list[np.ndarray]:
    """Six faces in GL's (and the site's) order +X, -X, +Y, -Y, +Z, -Z, rows top-first.

    ``source`` is a folder of six images (sorted by name: the site's ``<hash>.jpg``,
    ``<hash>_1.jpg`` ... ``<hash>_5.jpg`` sort into that order) or one horizontal-cross image
    (4x3 faces: +Y on top, then -X +Z +X -Z, -Y below)."""
    p = Path(source)
    if p.is_dir():
        files = sorted((f for f in p.iterdir() if f.suffix.lower() in IMAGE_SUFFIXES),
                       key=lambda f: (len(f.stem), f.name))
        if len(files) != 6:
            raise InputError(f"a cubemap folder needs exactly six images, found {len(files)}",
                             path=p)
        faces = [read_rgba(f) for f in files]
    elif p.is_file():
        cross = read_rgba(p)
        h, w = cross.shape[:2]
        if w * 3 != h * 4:
            raise InputError(f"a cubemap cross must be 4:3 (got {w}x{h})", path=p)
        n = w // 4
        cell = {  # (row, column) of each face in a horizontal cross
            "+X": (1, 2), "-X": (1, 0), "+Y": (0, 1), "-Y": (2, 1), "+Z": (1, 1), "-Z": (1, 3)}
        faces = [cross[r * n:(r + 1) * n, c * n:(c + 1) * n] for r, c in cell.values()]
    else:
        raise InputError("no such cubemap (a folder of six images or a cross image)", path=p)
    shape = faces[0].shape
    if shape[0] != shape[1] or any(f.shape != shape for f in faces):
        raise InputError("cubemap faces must be square and all the same size", path=p)
    return [np.ascontiguousarray(f) for f in faces]


def read_volume(path: str | Path) -> np.ndarray:
    """A volume in the site's binary format: 'BIN\\0', uint32 x, y, z, uint8 channels,
    uint8 layout, uint16 format (0 = uint8, 10 = float32), then the voxels. Returns
    (z, y, x, channels)."""
    p = Path(path)
    try:
        data = p.read_bytes()
    except OSError as e:
        raise InputError(f"cannot read: {e.strerror or e}", path=p) from None
    if len(data) < 20 or data[:4] != b"BIN\0":
        raise InputError("not a volume in the site's binary format", path=p)
    x, y, z, ch, _layout, fmt = struct.unpack_from("<IIIBBH", data, 4)
    dtype = {0: np.uint8, 10: np.float32}.get(fmt)
    if dtype is None or not 1 <= ch <= 4 or max(x, y, z) > 1024:
        raise InputError(f"unsupported volume ({x}x{y}x{z}, {ch} channels, format {fmt})",
                         path=p)
    count = x * y * z * ch
    body = np.frombuffer(data, dtype=dtype, count=count, offset=20) if \
        len(data) >= 20 + count * np.dtype(dtype).itemsize else None
    if body is None:
        raise InputError("volume file is truncated", path=p)
    return body.reshape(z, y, x, ch)


def write_volume(path: str | Path, voxels: np.ndarray) -> None:
    """Write (z, y, x, channels) uint8 or float32 voxels in the site's binary format."""
    z, y, x, ch = voxels.shape
    fmt = 0 if voxels.dtype == np.uint8 else 10
    header = b"BIN\0" + struct.pack("<IIIBBH", x, y, z, ch, 0, fmt)
    Path(path).write_bytes(header + np.ascontiguousarray(voxels).tobytes())

