"""Channel inputs as pixel data: image files, cubemaps, volumes.

Pure numpy (files read with OpenImageIO); the renderer turns these arrays into GL textures.
"""

from __future__ import annotations

import os
import struct
from pathlib import Path

import numpy as np

from shadertoy_cli.errors import InputError
from shadertoy_cli.media import reading
from shadertoy_cli.media.output import read_image

IMAGE_SUFFIXES = {".png", ".jpg", ".jpeg", ".exr", ".hdr", ".tif", ".tiff", ".bmp", ".tga",
                  ".webp", ".gif"}
MAX_TEXTURE = 8192

#: The stock textures the site's player uploads with one channel (R8), by their media file
#: name on the site (``/media/a/<name>.png``, the name ``shadertoy import`` keeps) and asset id.
#: effect.js NewTexture: ``if (url.mID === "Xdf3zn" || url.mID === "4sf3Rn" || url.mID ===
#: "4dXGzn" || url.mID === "4sf3Rr") channels = renderer.TEXFMT.C1I8;`` and piLibs maps C1I8 to
#: ``R8, RED, UNSIGNED_BYTE``: the image's red channel alone, so ``.g`` and ``.b`` read 0.
SINGLE_CHANNEL_STOCK = {
    "85a6d68622b36995ccb98a89bbb119edf167c914660e4450d313de049320005c": ("Xdf3zn", "Bayer"),
    "0a40562379b63dfb89227e6d172f39fdce9022cba76623f1054a2c83d6c0ba5d":
        ("4sf3Rn", "Gray Noise Small"),
    "0c7bf5fe9462d5bffbd11126e82908e39be3ce56220d900f633d58fb432e56f5":
        ("4dXGzn", "Gray Noise Medium"),
    "ad56fba948dfba9ae698198c109e71f118a54d209c0ea50d77ea546abad89c57": ("4sf3Rr", "Pebbles"),
}


def single_channel_stock(path: str | Path) -> bool:
    """Whether ``path`` is one of the stock textures the site uploads as R8 (by its site media
    name; a renamed copy is an ordinary image)."""
    return Path(path).stem.lower() in SINGLE_CHANNEL_STOCK


def read_rgba(path: str | Path) -> np.ndarray:
    """An image file as (h, w, 4) RGBA, row 0 = top of the file; uint8 for 8-bit files, float32
    otherwise. Grey becomes (g, g, g, 1), RGB gets alpha 1, as a browser decodes images; the
    colour is the file's own, never multiplied by its alpha (the site uploads with
    UNPACK_PREMULTIPLY_ALPHA_WEBGL false and no colour-space conversion)."""
    a = read_image(path, max_side=MAX_TEXTURE, unassociated=True)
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
        for f in files:  # the folder is inside its shader's folder (manifest); so are its faces
            if not reading.within(f, p):
                raise InputError(f"leads (through a symlink) to {os.path.realpath(f)}, outside "
                                 "its cubemap folder; copy the file in", path=f)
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


#: the site's volume header: 'BIN\0', uint32 x, y, z, uint8 channels, layout, uint16 format
_VOLUME_HEADER = struct.Struct("<4sIIIBBH")
MAX_VOLUME_SIDE = 1024


def read_volume(path: str | Path) -> np.ndarray:
    """A volume in the site's binary format: 'BIN\\0', uint32 x, y, z, uint8 channels,
    uint8 layout, uint16 format (0 = uint8, 10 = float32), then the voxels. Returns
    (z, y, x, channels).

    The file must be a regular file of exactly the size its header announces, and the voxels
    within :func:`~shadertoy_cli.media.reading.max_input_bytes`; nothing past the header is
    read before that is known."""
    p = Path(path)
    with reading.open_regular(p, "volume") as (f, size):
        if size < _VOLUME_HEADER.size:
            raise InputError("not a volume in the site's binary format (too short for its "
                             "header)", path=p)
        magic, x, y, z, ch, _layout, fmt = _VOLUME_HEADER.unpack(
            reading.read_exact(f, _VOLUME_HEADER.size, "volume", p))
        if magic != b"BIN\0":
            raise InputError("not a volume in the site's binary format", path=p)
        dtype = {0: np.uint8, 10: np.float32}.get(fmt)
        if dtype is None or not 1 <= ch <= 4 or min(x, y, z) < 1 or \
                max(x, y, z) > MAX_VOLUME_SIDE:
            raise InputError(f"unsupported volume ({x}x{y}x{z}, {ch} channels, format {fmt}; "
                             f"sides 1..{MAX_VOLUME_SIDE}, 1-4 channels, format 0 or 10)",
                             path=p)
        count = x * y * z * ch
        nbytes = count * np.dtype(dtype).itemsize
        reading.check_decoded_size(nbytes, f"a {x}x{y}x{z} volume of {ch} channels", p)
        body = size - _VOLUME_HEADER.size
        if body != nbytes:
            what = "truncated" if body < nbytes else "longer than its header says"
            raise InputError(f"volume file is {what}: its {x}x{y}x{z} header announces "
                             f"{nbytes} bytes of voxels, the file holds {body}", path=p)
        data = reading.read_exact(f, nbytes, "volume", p)
    return np.frombuffer(data, dtype=dtype, count=count).reshape(z, y, x, ch)


def write_volume(path: str | Path, voxels: np.ndarray) -> None:
    """Write (z, y, x, channels) uint8 or float32 voxels in the site's binary format."""
    z, y, x, ch = voxels.shape
    fmt = 0 if voxels.dtype == np.uint8 else 10
    header = b"BIN\0" + struct.pack("<IIIBBH", x, y, z, ch, 0, fmt)
    Path(path).write_bytes(header + np.ascontiguousarray(voxels).tobytes())

