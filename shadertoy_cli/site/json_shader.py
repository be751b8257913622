"""The site's JSON as shaders, directly: ``shadertoy render x.json`` and ``shadertoy lint x.json``.

The JSON is imported as ``shadertoy import`` would (:mod:`shadertoy_cli.site.json_io`: the same
validation, the same folder), into a temporary folder that lives as long as the ``with`` block
and is removed afterwards. Messages name the JSON file, never the temporary folder: each pass's
path is ``x.json[Image]`` (``x.json[2][Image]`` for the third shader of a list), and the line
and column are those of the pass's code, as the site's editor shows it.
"""

from __future__ import annotations

import contextlib
import dataclasses
import os
import tempfile
from pathlib import Path
from typing import Any, Iterator

from shadertoy_cli.errors import InputError
from shadertoy_cli.shader import Shader, load_folder
from shadertoy_cli.site.json_io import (parse_shader, read_json, resolve_media, select_shader,
                                        write_folder)


def every_shader(data: Any, origin: str) -> list[tuple[str, dict]]:
    """(label, shader object) for each shader in ``data``: the file itself for one shader, and
    ``file[i]`` for each shader of a list or an API query answer."""
    items = data
    if isinstance(data, dict) and "Results" in data and "renderpass" not in data:
        items = data["Results"]
    if (isinstance(items, list) and len(items) > 1
            and not all(isinstance(x, dict) and "code" in x for x in items)):
        return [(f"{origin}[{i}]", select_shader(x, f"{origin}[{i}]")) for i, x in enumerate(items)]
    return [(origin, select_shader(data, origin))]


def _labelled(shader: Shader, label: str) -> Shader:
    passes = {name: dataclasses.replace(p, path=f"{label}[{name}]")
              for name, p in shader.passes.items()}
    return dataclasses.replace(shader, passes=passes, path=label)


@contextlib.contextmanager
def open_site_json(json_path: str | os.PathLike[str], *, media_dir: str | os.PathLike[str] | None = None,
                   shader_id: str | None = None, every: bool = False,
                   media: bool = True) -> Iterator[list[Shader]]:
    """The shaders of the site's JSON at ``json_path``, loaded from a temporary shader folder
    that is removed when the block ends.

    One shader (``shader_id`` picks it from a list), or with ``every`` each shader of a list.
    ``media`` asks for the media files to be found in ``media_dir`` (a render needs them); without
    it they are left out (lint compiles the code and never reads a texture)."""
    origin = str(json_path)
    data = read_json(json_path)
    chosen = (every_shader(data, origin) if every
              else [(origin, select_shader(data, origin, shader_id))])
    mdir = Path(media_dir) if media_dir is not None else None
    if mdir is not None and not mdir.is_dir():
        raise InputError("--media must be a directory", path=str(mdir))
    sites = [(label, parse_shader(obj, label)) for label, obj in chosen]
    copies = [resolve_media(site, mdir, label) if media else [] for label, site in sites]
    with tempfile.TemporaryDirectory(prefix="shadertoy-json-") as tmp:
        shaders = []
        for i, ((label, site), files) in enumerate(zip(sites, copies)):
            folder = write_folder(site, Path(tmp) / f"shader{i}", files)
            shaders.append(_labelled(load_folder(folder), label))
        yield shaders
