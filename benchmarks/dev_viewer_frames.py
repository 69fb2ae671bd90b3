"""Where a frame of the live viewer goes in headless Chromium (developer instrument).

Starts ``serpentail.viewer.serve`` for the paper's tail, opens it in the system Chromium
through Playwright (software WebGL: ``--use-angle=swiftshader --enable-unsafe-swiftshader``,
as tests/test_viewer.py does), and measures:

- **frames**: the page redrawn continuously for a few seconds (viser's own
  ``requestRender`` on every animation frame), as served and with parts of the page
  hidden in the page (the GUI panel, every element but the canvas; the 3-D scene's
  nodes, labels included, since viser draws them in WebGL; viser's
  full-screen background pass), each as wall ms per frame and CPU ms per frame of
  Chromium's GPU process (which runs SwiftShader) and renderer process;
- **updates**: key presses on the beta_1 slider, each followed by a pause, as the CPU
  ms that each process spends per update (from the key press to the end of the pause).

CPU times come from ``/proc`` (Linux), which makes them far less sensitive to other
jobs on the machine than wall times.  The page is loaded with viser's ``?fixedDpr=1`` so
that viser's adaptive resolution does not change the canvas between the measurements.
Nothing here is asserted; run it on a quiet machine, e.g.::

    python benchmarks/dev_viewer_frames.py            # 1280 x 800, 3 repeats
    python benchmarks/dev_viewer_frames.py --width 640 --height 400
"""

from __future__ import annotations

import argparse
import os
import re
import shutil
import statistics
import sys

CHROMIUM_ARGS = ["--use-angle=swiftshader", "--enable-unsafe-swiftshader"]

#: Redraw continuously for ``ms``; return the number of frames drawn.
FRAMES = """async (ms) => {
  const m = window.__viserMutable;
  const t0 = performance.now(); let n = 0;
  await new Promise(done => {
    function frame() {
      n++;
      if (performance.now() - t0 < ms) { m.requestRender(); requestAnimationFrame(frame); }
      else done();
    }
    m.requestRender(); requestAnimationFrame(frame);
  });
  return n;
}"""

#: Show or hide a part of the page: "gui" (every element outside the 3-D canvas),
#: "scene" (the server's nodes), "background" (viser's full-screen background pass).
SHOW = """([part, visible]) => {
  const m = window.__viserMutable;
  if (part === 'gui') {
    const canvas = [...document.querySelectorAll('canvas')].find(c => c.width > 0);
    for (const el of document.body.querySelectorAll('*')) {
      if (el.contains(canvas) || canvas.contains(el)) continue;
      el.style.visibility = visible ? '' : 'hidden';
    }
  } else if (part === 'scene') {
    m.nodeRefFromName[''].visible = visible;
  } else {
    m.scene.traverse(o => { if (o.material === m.backgroundMaterial) o.visible = visible; });
  }
}"""

CONFIGS = (
    ("page as served", ()),
    ("GUI panel hidden", ("gui",)),
    ("scene nodes hidden", ("scene",)),
    ("scene nodes and background hidden", ("scene", "background")),
)


def process_cpu_s(root: int) -> dict[str, float]:
    """CPU seconds (user + system) of the Chromium processes below ``root``, by type."""
    tick = os.sysconf("SC_CLK_TCK")
    table = {}
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            with open(f"/proc/{entry}/stat") as f:
                stat = f.read()
            with open(f"/proc/{entry}/cmdline", "rb") as f:
                cmd = f.read().replace(b"\0", b" ")
        except OSError:
            continue
        fields = stat[stat.rfind(")") + 2 :].split()
        table[int(entry)] = (int(fields[1]), (int(fields[11]) + int(fields[12])) / tick, cmd)
    out: dict[str, float] = {}
    for ppid, cpu, cmd in table.values():
        parent = ppid
        while parent > 1 and parent != root:
            parent = table.get(parent, (1,))[0]
        if parent != root or b"chrom" not in cmd:
            continue
        kind = re.search(rb"--type=(\S+)", cmd)
        name = kind.group(1).decode() if kind else "browser"
        out[name] = out.get(name, 0.0) + cpu
    return out


def _delta(before, after, key, count):
    return 1e3 * (after.get(key, 0.0) - before.get(key, 0.0)) / max(count, 1)


def measure_frames(page, seconds: float) -> list[tuple[str, float, float, float]]:
    """``(config, wall ms, GPU-process CPU ms, renderer CPU ms)`` per frame."""
    rows = []
    for name, hidden in CONFIGS:
        for part in hidden:
            page.evaluate(SHOW, [part, False])
        before = process_cpu_s(os.getpid())
        wall = page.evaluate("() => performance.now()")
        frames = page.evaluate(FRAMES, 1e3 * seconds)
        wall = page.evaluate("() => performance.now()") - wall
        after = process_cpu_s(os.getpid())
        for part in hidden:
            page.evaluate(SHOW, [part, True])
        rows.append(
            (
                name,
                wall / frames,
                _delta(before, after, "gpu-process", frames),
                _delta(before, after, "renderer", frames),
            )
        )
    return rows


def measure_updates(page, presses: int, pause_ms: int) -> tuple[float, float]:
    """GPU-process and renderer CPU ms per key press on the focused slider."""
    before = process_cpu_s(os.getpid())
    for _ in range(presses):
        page.keyboard.press("ArrowRight")
        page.wait_for_timeout(pause_ms)
    after = process_cpu_s(os.getpid())
    return (
        _delta(before, after, "gpu-process", presses),
        _delta(before, after, "renderer", presses),
    )


def main(argv=None) -> int:
    """Run the measurements and print one table per kind."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--width", type=int, default=1280)
    parser.add_argument("--height", type=int, default=800)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--seconds", type=float, default=2.5, help="per frames measurement")
    parser.add_argument("--presses", type=int, default=10)
    parser.add_argument("--pause-ms", type=int, default=600, help="after each key press")
    args = parser.parse_args(argv)
    if not sys.platform.startswith("linux"):
        print("dev_viewer_frames: needs Linux (/proc)")
        return 2
    chromium = shutil.which("chromium") or shutil.which("chromium-browser")
    if chromium is None:
        print("dev_viewer_frames: no system Chromium (apt-get install chromium)")
        return 2
    from playwright.sync_api import sync_playwright

    from serpentail.viewer import serve

    handle = serve(port=0, designs_dir=None)
    frames, updates = {}, []
    try:
        with sync_playwright() as p:
            browser = p.chromium.launch(executable_path=chromium, args=CHROMIUM_ARGS)
            page = browser.new_page(viewport={"width": args.width, "height": args.height})
            page.goto(handle.url + "/?fixedDpr=1")
            page.wait_for_function(
                "() => document.body.textContent.includes('tension [N]')", timeout=120_000
            )
            page.wait_for_timeout(2000)
            page.get_by_role("slider").first.focus()
            page.evaluate(FRAMES, 1e3 * args.seconds)  # untimed: the first frames warm up
            for _ in range(args.repeats):
                for name, *values in measure_frames(page, args.seconds):
                    frames.setdefault(name, []).append(values)
                updates.append(measure_updates(page, args.presses, args.pause_ms))
            browser.close()
    finally:
        handle.stop()
    med = statistics.median
    print(
        f"viewer frames, paper's tail, {args.width} x {args.height}, median of "
        f"{args.repeats} runs of {args.seconds:g} s:"
    )
    print(f"  {'':<36} {'wall ms':>8} {'GPU CPU ms':>11} {'renderer CPU ms':>16}  (per frame)")
    for name, rows in frames.items():
        wall, gpu, renderer = (med(col) for col in zip(*rows, strict=True))
        print(f"  {name:<36} {wall:8.1f} {gpu:11.1f} {renderer:16.1f}")
    gpu, renderer = (med(col) for col in zip(*updates, strict=True))
    print(
        f"per key press on beta_1 ({args.presses} presses, {args.pause_ms} ms apart, median of "
        f"{args.repeats} runs): GPU process {gpu:.0f} ms CPU, renderer {renderer:.0f} ms CPU"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
