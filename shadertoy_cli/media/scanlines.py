"""Stills written a band of rows at a time, for images too big to hold whole (tiled renders).

OpenImageIO's scanline output streams each band to the file (PNG, JPEG and EXR alike), so
memory holds one band, not the image. The file is a temporary one beside the destination until
:meth:`BandWriter.close` renames it into place; leaving the ``with`` block on an error removes it.
"""

from __future__ import annotations

import contextlib
import os
from pathlib import Path
from typing import Any

import numpy as np

from shadertoy_cli.errors import OutputError
from shadertoy_cli.media.output import CHUNK_BYTES, AtomicFile, still_data, still_spec


class BandWriter:
    """A ``width`` x ``height`` still at ``path``, written top to bottom in bands of rows."""

    def __init__(self, path: str | os.PathLike[str], width: int, height: int):
        import OpenImageIO as oiio

        self.path = str(path)
        self.ext = Path(self.path).suffix.lower()
        self.width, self.height = width, height
        self.next_row = 0
        jpeg = self.ext in (".jpg", ".jpeg")
        self._file = AtomicFile(self.path)
        tmp = self._file.tmp
        spec = still_spec(width, height, 3 if jpeg else 4, self.ext == ".exr",
                          "jpeg" if jpeg else None)
        self._out: Any = oiio.ImageOutput.create(tmp)
        if self._out is None or not self._out.open(tmp, spec):
            error = oiio.geterror() if self._out is None else self._out.geterror()
            self._out = None
            self._discard()
            raise OutputError(f"cannot write: {error}", path=self.path)

    def write(self, rows: np.ndarray) -> None:
        """The next ``rows.shape[0]`` rows, full width (float or uint8, as for write_still)."""
        h, w = rows.shape[:2]
        if w != self.width or self.next_row + h > self.height:
            raise ValueError(f"band {w}x{h} at row {self.next_row} does not fit "
                             f"{self.width}x{self.height}")
        # a few MiB per call: OpenImageIO copies what one call is given several times over
        step = max(1, CHUNK_BYTES // max(1, rows[0].nbytes))
        for y in range(0, h, step):
            data = np.ascontiguousarray(still_data(rows[y:y + step], self.ext))
            if not self._out.write_scanlines(self.next_row, self.next_row + len(data), 0, data):
                error = self._out.geterror()
                raise OutputError(f"cannot write: {error}", path=self.path)
            self.next_row += len(data)

    def close(self) -> None:
        """Finish the file and rename it into place (every row must have been written)."""
        if self.next_row != self.height:
            raise ValueError(f"{self.next_row} of {self.height} rows written")
        ok = self._out.close()
        error = "" if ok else self._out.geterror()
        self._out = None
        if not ok:
            self._discard()
            raise OutputError(f"cannot write: {error}", path=self.path)
        self._file.commit()

    def _discard(self) -> None:
        if self._out is not None:
            with contextlib.suppress(Exception):
                self._out.close()
            self._out = None
        self._file.discard()

    def __enter__(self) -> "BandWriter":
        return self

    def __exit__(self, exc_type: Any, exc: Any, tb: Any) -> None:
        if exc_type is None:
            self.close()
        else:
            self._discard()
