"""When the frame with the new scene is done, in the web client (developer tool, issue 15).

Serves the web viewer (``serpentail.viewer.serve``) and, for each variant (Chromium
flags, the page's URL options of docs/viewer.md, extra CSS), launches the system
Chromium headless (Playwright), presses the right arrow on the beta_1 slider N times
(a pause after each answer drawn, as tests/test_viewer_web.py does) and reads, per
press, the page's own timestamps (``window.serpentail.timings``) and the browser's
Event Timing entry of the key press (its ``startTime + duration`` is when the frame after
the ``keydown`` handler was presented, what a browser calls an interaction's latency).
Variants run interleaved, R rounds, so that the machine's drift hits them alike.
Nothing is asserted; medians over every press of every round are printed, from the key
press [ms]: ``render`` (``renderer.render`` alone), ``frame`` (the next animation
frame), ``frame2`` (the animation frame after it), ``paint`` and ``present`` (the Element
Timing ``paintTime`` and ``presentationTime`` of the panel's new text, which is drawn in
the same frame as the new scene), ``keydown`` (the Event Timing duration of the key
press; entries of 16 ms or more only, as the API reports)::

    python benchmarks/dev_web_frame.py                       # every variant, 3 rounds
    python benchmarks/dev_web_frame.py --rounds 5 --only base,dpr05
"""

from __future__ import annotations

import argparse
import shutil
import statistics
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SWIFTSHADER = ["--use-angle=swiftshader", "--enable-unsafe-swiftshader"]

#: name -> (extra Chromium flags, URL query, extra CSS)
VARIANTS = {
    "base": ([], "", ""),
    "aa1": ([], "antialias=1", ""),
    "desync": ([], "desynchronized=1", ""),
    "alpha1": ([], "alpha=1", ""),
    "lowpower": ([], "powerPreference=low-power", ""),
    "dpr075": ([], "pixelRatio=0.75", ""),
    "dpr05": ([], "pixelRatio=0.5", ""),
    "dpr05aa0": ([], "pixelRatio=0.5&antialias=0", ""),
    "nopanel": ([], "", "#panel > :not(#command-section), #labels { display: none !important; }"),
    "panellayer": ([], "", "#panel, #labels { will-change: transform; contain: strict; }"),
    "contain": ([], "", "#panel { will-change: transform; contain: layout paint; }"),
    "side": ([], "", "#view { width: calc(100% - 346px) !important; }"),
    "noshadow": ([], "", "#panel { box-shadow: none !important; border-radius: 0 !important; }"),
    "novsync": (["--disable-gpu-vsync", "--disable-frame-rate-limit"], "", ""),
    "gpuraster": (["--enable-gpu-rasterization"], "", ""),
    "swcomp": (["--disable-gpu-compositing"], "", ""),
    "angle": (["--use-gl=angle"], "", ""),
    "swcompside": (
        ["--disable-gpu-compositing"],
        "",
        "#view { width: calc(100% - 346px) !important; }",
    ),
    "swcompcontain": (
        ["--disable-gpu-compositing"],
        "",
        "#panel { will-change: transform; contain: layout paint; }",
    ),
    "swcompnoshadow": (
        ["--disable-gpu-compositing"],
        "",
        "#panel { box-shadow: none !important; border-radius: 0 !important; }",
    ),
    "swcompraster1": (["--disable-gpu-compositing", "--num-raster-threads=1"], "", ""),
    "swcompaa1": (["--disable-gpu-compositing"], "antialias=1", ""),
    "swcomp075": (["--disable-gpu-compositing"], "pixelRatio=0.75", ""),
    "swcomp05aa0": (["--disable-gpu-compositing"], "pixelRatio=0.5&antialias=0", ""),
    "swcomp05": (["--disable-gpu-compositing"], "pixelRatio=0.5", ""),
    "swcompnov": (
        ["--disable-gpu-compositing", "--disable-gpu-vsync", "--disable-frame-rate-limit"],
        "",
        "",
    ),
}

EVENT_CLOCK = """(() => {
  window.__keys = []; window.__events = [];
  document.addEventListener('keydown', () => window.__keys.push(performance.now()), true);
  new PerformanceObserver((list) => {
    for (const e of list.getEntries()) {
      if (e.name !== 'keydown') continue;
      window.__events.push({ start: e.startTime, end: e.startTime + e.duration,
        processingEnd: e.processingEnd, presentation: e.presentationTime ?? null,
        paint: e.paintTime ?? null });
    }
  }).observe({ type: 'event', durationThreshold: 16, buffered: true });
})();"""


def run_variant(p, executable, url, name, presses, pause_ms):
    flags, query, css = VARIANTS[name]
    browser = p.chromium.launch(executable_path=executable, headless=True, args=SWIFTSHADER + flags)
    try:
        page = browser.new_page(viewport={"width": 1280, "height": 800})
        page.set_default_timeout(120_000)
        page.add_init_script(EVENT_CLOCK)
        page.goto(url + "/" + (f"?{query}" if query else ""))
        page.wait_for_function("() => document.body.dataset.ready === 'true'", polling=100)
        if css:
            page.add_style_tag(content=css)
        slider = page.get_by_label("β1 [deg]", exact=True)
        slider.focus()
        page.wait_for_timeout(500)
        for k in range(1, presses + 1):
            page.keyboard.press("ArrowRight" if k % 2 else "ArrowLeft")
            page.wait_for_function(f"() => window.serpentail.timings.length >= {k + 1}", polling=50)
            page.evaluate("() => window.serpentail.whenIdle()")
            page.wait_for_timeout(pause_ms)
        timings = page.evaluate("() => window.serpentail.timings.slice(1)")
        keys = page.evaluate("() => window.__keys")
        events = page.evaluate("() => window.__events")
    finally:
        browser.close()
    rows = {"frame": [], "frame2": [], "render": [], "event": [], "present": [], "paint": []}
    for rec, key in zip(timings, keys, strict=False):
        rows["frame"].append(rec["t_frame"] - key)
        rows["frame2"].append(rec["t_frame2"] - key)
        rows["render"].append(rec["t_rendered"] - rec["t_applied"])
        if rec.get("t_present") is not None:
            rows["present"].append(rec["t_present"] - key)
        if rec.get("t_paint") is not None:
            rows["paint"].append(rec["t_paint"] - key)
    for e in events:
        rows["event"].append(e["end"] - e["start"])
    return rows


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--presses", type=int, default=10)
    parser.add_argument("--pause-ms", type=int, default=300)
    parser.add_argument("--only", default="", help="comma-separated variant names")
    args = parser.parse_args(argv)
    names = [n for n in args.only.split(",") if n] or list(VARIANTS)
    from playwright.sync_api import sync_playwright

    from serpentail.viewer import serve

    executable = shutil.which("chromium") or shutil.which("chromium-browser")
    if executable is None:
        print("no system chromium (apt install chromium)", file=sys.stderr)
        return 1
    handle = serve(port=0, designs_dir=ROOT / "designs")
    results = {n: {} for n in names}
    try:
        with sync_playwright() as p:
            for r in range(args.rounds):
                for name in names:
                    rows = run_variant(p, executable, handle.url, name, args.presses, args.pause_ms)
                    for key, values in rows.items():
                        results[name].setdefault(key, []).extend(values)
                    print(
                        f"round {r + 1} {name}: frame2 median "
                        f"{statistics.median(rows['frame2']):.1f} ms",
                        file=sys.stderr,
                    )
    finally:
        handle.stop()

    def med(values):
        return f"{statistics.median(values):7.1f}" if values else "      -"

    print(
        f"\nkey press -> ... [ms], medians of {args.rounds} x {args.presses} presses, "
        f"1280 x 800, a {args.pause_ms} ms pause after each answer"
    )
    print(
        f"{'variant':<11} {'render':>7} {'frame':>7} {'frame2':>7} {'paint':>7} {'present':>7} "
        f"{'keydown':>7}  flags / URL / CSS"
    )
    for name in names:
        flags, query, css = VARIANTS[name]
        res = results[name]
        what = " ".join(flags + ([f"?{query}"] if query else []) + ([css] if css else []))
        print(
            f"{name:<11} {med(res['render'])} {med(res['frame'])} {med(res['frame2'])} "
            f"{med(res['paint'])} {med(res['present'])} {med(res['event'])}  "
            f"{what or '(the defaults)'}"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
