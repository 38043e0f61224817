"""Benchmark of the replay page: frames per second with 50 boats in headless chromium (SwiftShader WebGL).

The page is the 50-boat synthetic race of tests/viz/test_replay_browser.py (tests/helpers/synthetic_race.py:
50 boats on arcs, 1800 s at 1 Hz), written by ``layline.viz.replay.write_html`` and driven through
Playwright in Debian's ``chromium`` (never a browser of Playwright's own), playing at 16x from t = 900 s
in the overview at 1280 x 720 CSS pixels. Prints one JSON object as its last line with the keys
``fps_50_boats`` (full resolution: one pixel per CSS pixel, the adaptation off), ``fps_50_boats_adaptive``
(as shipped: the resolution adapts to keep frames under ~40 ms), ``adaptive_pixel_ratio`` (where the
adaptation settled), ``draw_calls`` (of one frame), ``viewport`` and ``chromium`` (its version). Frames per
second are counted over ``requestAnimationFrame`` callbacks for 2.5 s (``--quick``: 1 s), the page rendering
in the same callbacks, after a warm-up of 30 frames (and 180, quick 90, frames for the adaptation to
settle). The replay tests assert what cannot flake (draw calls bounded, the adaptation engaging); this
is the figure, on whatever machine it runs. Without chromium or playwright it prints ``{"error": ...}`` and exits 1.
"""

from __future__ import annotations

import argparse
import json
import shutil
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
ARGS = ["--no-sandbox", "--disable-background-networking", "--disable-component-update",
        "--enable-unsafe-swiftshader", "--use-angle=swiftshader", "--disable-gpu-sandbox"]
VIEWPORT = {"width": 1280, "height": 720}
FPS_JS = """ms => new Promise(done => { let n = 0; const t0 = performance.now();
    function f() { n++; if (performance.now() - t0 < ms) requestAnimationFrame(f);
                   else done(n * 1000 / (performance.now() - t0)); }
    requestAnimationFrame(f); })"""


def _page(tmp: Path) -> Path:
    sys.path.insert(0, str(ROOT / "tests"))  # the test suite's synthetic race: the same page the test opens
    from helpers.synthetic_race import synthetic_race
    from layline.viz.replay import write_html

    return write_html(synthetic_race(n_boats=50, duration_s=1800.0, rate_hz=1.0, seed=5), tmp / "race50.html")


def frames(page, n: int) -> None:
    """Wait until the page has drawn n more frames (however long that takes)."""
    f = page.evaluate("replay.stats.frames")
    page.wait_for_function("f => replay.stats.frames >= f", arg=f + n, timeout=600_000)


def measure(quick: bool) -> dict:
    chromium = shutil.which("chromium")
    if chromium is None:
        raise RuntimeError("Debian's chromium is not installed: apt-get install -y chromium")
    from playwright.sync_api import sync_playwright

    window_ms = 1000 if quick else 2500
    with tempfile.TemporaryDirectory() as tmp, sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path=chromium, args=ARGS)
        try:
            ctx = browser.new_context(viewport=VIEWPORT, offline=True)
            page = ctx.new_page()
            page.goto(_page(Path(tmp)).resolve().as_uri() + "?test=1")
            page.wait_for_function("() => window.replay && window.replay.ready === true", timeout=60_000)
            page.evaluate("replay.setView('overview'); replay.setTime(900); replay.setSpeed(16); replay.play()")
            page.evaluate("replay.setQuality({adaptive: false, pixelRatio: 1})")
            frames(page, 30)  # warm up: shaders compiled, buffers uploaded
            fps = page.evaluate(FPS_JS, window_ms)
            calls = page.evaluate("replay.stats.drawCalls()")
            page.evaluate("replay.setQuality({adaptive: true})")
            frames(page, 90 if quick else 180)  # two (four) of the adaptation's 45-frame windows
            fps_adaptive = page.evaluate(FPS_JS, window_ms)
            ratio = page.evaluate("replay.stats.pixelRatio")
            version = browser.version
        finally:
            browser.close()
    return {"fps_50_boats": round(fps, 2), "fps_50_boats_adaptive": round(fps_adaptive, 2),
            "adaptive_pixel_ratio": round(ratio, 4), "draw_calls": calls,
            "viewport": f"{VIEWPORT['width']}x{VIEWPORT['height']}", "chromium": version}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="count frames over 1 s instead of 2.5 s")
    ns = ap.parse_args()
    try:
        out = measure(ns.quick)
    except (RuntimeError, ImportError) as exc:
        print(json.dumps({"error": str(exc)}))
        return 1
    for k, v in out.items():
        print(f"{k}: {v}")
    print(json.dumps(out))
    return 0


if __name__ == "__main__":
    sys.exit(main())
