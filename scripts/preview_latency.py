"""How long `shadertoy preview` takes from a save to the new pixels on the page.

    .venv/bin/python scripts/preview_latency.py [N]

Serves a one-pass shader in a temporary folder, opens the page in the tests' headless Chromium,
then N times rewrites image.glsl with a new colour and polls the canvas (every 5 ms) until it
shows it. Prints each latency and the median and worst. The path measured: the file write,
watchfiles' debounce, reload + lint on the server, the websocket push, the page's fetch of the
payload, the WebGL2 compile and the first draw.
"""

from __future__ import annotations

import statistics
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))

from browser_fixtures import page_of, pixels, poll, serving  # noqa: E402
from shadertoy_cli.lint.browser import Chromium  # noqa: E402


def solid(v: int) -> str:
    return f"void mainImage(out vec4 c, in vec2 f)\n{{\n    c = vec4({v}.0 / 255.0, 0.0, 0.0, 1.0);\n}}\n"


def main(n: int) -> int:
    with tempfile.TemporaryDirectory() as tmp, Chromium() as chromium:
        image = Path(tmp) / "image.glsl"
        image.write_text(solid(0), encoding="utf-8")
        with serving(tmp) as server, page_of(chromium, server) as page:
            times = []
            for i in range(1, n + 1):
                time.sleep(0.3)
                t0 = time.monotonic()
                image.write_text(solid(i * 10), encoding="utf-8")
                poll(lambda: pixels(page)[0, 0, 0] == i * 10, timeout=10, every=0.005)
                times.append(time.monotonic() - t0)
                print(f"save {i}: {times[-1] * 1000:.0f} ms", flush=True)
    print(f"median {statistics.median(times) * 1000:.0f} ms, worst {max(times) * 1000:.0f} ms "
          f"over {n} saves")
    return 0


if __name__ == "__main__":
    sys.exit(main(int(sys.argv[1]) if len(sys.argv) > 1 else 10))
