"""The README's screenshot of `shadertoy preview`, taken by the tests' headless Chromium.

    .venv/bin/python scripts/preview_screenshot.py docs/preview.jpg     (make screenshot)

Serves a copy of chapter 04 (lighting), shows iTime 2 with "what CI sees" open, then saves a
typo into the copy and waits for the overlay: lint's and the browser's errors at their line,
over the last good frame. Writes a JPEG (small enough to commit).
"""

from __future__ import annotations

import shutil
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))

from browser_fixtures import page_of, poll, serving  # noqa: E402
from shadertoy_cli.lint.browser import Chromium  # noqa: E402


def main(out: str) -> int:
    from PIL import Image

    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp) / "04-lighting"
        shutil.copytree(ROOT / "chapters" / "04-lighting", folder,
                        ignore=shutil.ignore_patterns("golden", "*.png"))
        image = folder / "image.glsl"
        good = image.read_text(encoding="utf-8")
        with Chromium() as chromium, serving(folder) as server, \
                page_of(chromium, server, "paused=1&size=640x360") as page:
            page.set_viewport_size({"width": 1040, "height": 470})
            page.evaluate("stPreview.jumpTo(2.0, 120, 60); stPreview.toggleCI()")
            poll(lambda: (page.evaluate("stPreview.state().ci") or {}).get("frame") == 120,
                 timeout=120)
            broken = good.replace("return length(p - centre) - radius;",
                                  "return length(p - center) - radius;")
            assert broken != good
            image.write_text(broken, encoding="utf-8")
            poll(lambda: page.evaluate("stPreview.state().failed"), timeout=30)
            poll(lambda: page.evaluate("Object.keys(stPreview.state().browser).length > 0"),
                 timeout=30)
            time.sleep(0.3)
            png = Path(tmp) / "shot.png"
            page.screenshot(path=str(png))
        Image.open(png).convert("RGB").save(out, quality=85, optimize=True)
    print(out)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1] if len(sys.argv) > 1 else "docs/preview.jpg"))
