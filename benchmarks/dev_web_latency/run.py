"""Latency of a minimal three.js page rendered on demand (developer prototype, issue 15).

A standard-library HTTP server (``http.server.ThreadingHTTPServer``) answers a POST of a
command with the new scene from ``ViewerState`` as JSON; the page (index.html and
the web client's scene.js and three.js, from ``src/serpentail/viewer/static``) updates the
geometry in place and renders one frame (no animation loop).  Headless Chromium
(Playwright, the system browser, SwiftShader) presses the right arrow on the beta_1
slider and the page records, per press: key press, ``input`` event, request sent,
response, JSON parsed, geometry and panel updated, ``renderer.render`` returned, and the
next ``requestAnimationFrame`` callback (the frame presented).  Nothing is asserted::

    python benchmarks/dev_web_latency/run.py                 # 1280 x 800, defaults
    python benchmarks/dev_web_latency/run.py --aa 0 --dpr 1 --layout side
"""

from __future__ import annotations

import argparse
import json
import shutil
import statistics
import subprocess
import sys
import threading
import time
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from pathlib import Path

HERE = Path(__file__).resolve().parent
STATIC = HERE.parents[1] / "src" / "serpentail" / "viewer" / "static"
TYPES = {".html": "text/html", ".js": "text/javascript", ".json": "application/json"}


def make_server():
    import serpentail as st
    from serpentail.viewer.state import Command, ViewerState
    from serpentail.viewer.web_api import command_from_json, design_json, panel_html, scene_json

    design = st.TailDesign.paper()
    state = ViewerState(design)
    lock = threading.Lock()

    def answer(command):
        t0 = time.perf_counter()
        with lock:
            desc = state.update(command)
            out = {"scene": scene_json(desc, design), "panel": panel_html(desc.panel_markdown())}
        out["server_ms"] = (time.perf_counter() - t0) * 1e3
        return out

    first = answer(Command.straight(design))

    class Handler(BaseHTTPRequestHandler):
        protocol_version = "HTTP/1.1"  # keep-alive: one connection for every request
        disable_nagle_algorithm = True  # headers and body leave at once (no 40 ms ACK wait)

        def log_message(self, *args):
            pass

        def _send(self, body: bytes, kind: str):
            self.send_response(200)
            self.send_header("Content-Type", kind)
            self.send_header("Content-Length", str(len(body)))
            self.end_headers()
            self.wfile.write(body)

        def do_GET(self):
            path = self.path.split("?")[0]
            if path == "/api/state":
                body = {"design": design_json(design), "answer": first}
                return self._send(json.dumps(body).encode(), TYPES[".json"])
            if path == "/":
                path = "/index.html"
            if path.startswith("/static/"):
                base, name = STATIC, path[len("/static/") :]
            else:
                base, name = HERE, path[1:]
            file = (base / name).resolve()
            if base not in file.parents or not file.is_file():
                self.send_error(404)
                return
            self._send(file.read_bytes(), TYPES.get(file.suffix, "application/octet-stream"))

        def do_POST(self):
            size = int(self.headers.get("Content-Length", 0))
            payload = json.loads(self.rfile.read(size))
            out = answer(command_from_json(payload, design))
            self._send(json.dumps(out).encode(), TYPES[".json"])

    return ThreadingHTTPServer(("127.0.0.1", 0), Handler)


KEY_CLOCK = """(() => { window.__keys = [];
  document.addEventListener('keydown', () => window.__keys.push(performance.now()), true); })();"""


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--width", type=int, default=1280)
    parser.add_argument("--height", type=int, default=800)
    parser.add_argument("--aa", default="1", help="antialias 1/0")
    parser.add_argument("--dpr", default=None, help="renderer pixel ratio")
    parser.add_argument("--layout", default="overlay", choices=["overlay", "side"])
    parser.add_argument("--presses", type=int, default=10)
    parser.add_argument("--pause-ms", type=int, default=300)
    parser.add_argument("--serve", action="store_true", help="only serve (prints the port)")
    args = parser.parse_args()
    if args.serve:
        server = make_server()
        print(server.server_address[1], flush=True)
        server.serve_forever()
        return
    from playwright.sync_api import sync_playwright

    # the server runs in its own process, as `serpentail view` does for a user
    proc = subprocess.Popen(
        [sys.executable, __file__, "--serve"], stdout=subprocess.PIPE, text=True
    )
    port = int(proc.stdout.readline())
    query = f"?aa={args.aa}&layout={args.layout}" + (f"&dpr={args.dpr}" if args.dpr else "")
    url = f"http://127.0.0.1:{port}/{query}"
    chromium = shutil.which("chromium") or "chromium"
    flags = ["--use-angle=swiftshader", "--enable-unsafe-swiftshader"]
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=chromium, headless=True, args=flags)
        page = browser.new_page(viewport={"width": args.width, "height": args.height})
        page.add_init_script(KEY_CLOCK)
        page.goto(url)
        page.wait_for_function("() => window.__ready === true", polling=100, timeout=120_000)
        page.wait_for_timeout(1000)
        page.locator("#beta1").focus()
        for k in range(args.presses + 1):  # the first press warms up, not counted
            page.keyboard.press("ArrowRight")
            page.wait_for_function(
                f"() => window.__lat.length >= {k + 2}", polling=50, timeout=60_000
            )
            page.wait_for_timeout(args.pause_ms)
        recs = page.evaluate("() => window.__lat.slice(2)")
        keys = page.evaluate("() => window.__keys.slice(1)")
        browser.close()
    proc.terminate()
    proc.wait()
    rows = {
        "key press -> input event": [],
        "input -> request sent": [],
        "request sent -> response (server + network)": [],
        "  of it, server (solve, scene JSON, panel)": [],
        "  of it, network and HTTP": [],
        "response -> JSON parsed": [],
        "apply (geometry and panel updated)": [],
        "render (renderer.render)": [],
        "render -> next animation frame": [],
        "key press -> next animation frame (total)": [],
    }
    for rec, key in zip(recs, keys, strict=True):
        vals = [
            rec["t_input"] - key,
            rec["t_sent"] - rec["t_input"],
            rec["t_response"] - rec["t_sent"],
            rec["server_ms"],
            rec["t_response"] - rec["t_sent"] - rec["server_ms"],
            rec["t_json"] - rec["t_response"],
            rec["t_applied"] - rec["t_json"],
            rec["t_rendered"] - rec["t_applied"],
            rec["t_frame"] - rec["t_rendered"],
            rec["t_frame"] - key,
        ]
        for row, v in zip(rows.values(), vals, strict=True):
            row.append(v)
    print(
        f"web prototype latency, paper's tail, {args.width} x {args.height}, antialias "
        f"{args.aa}, pixel ratio {args.dpr or 'device'}, panel {args.layout}, "
        f"{len(recs)} key presses on beta_1:"
    )
    for label, values in rows.items():
        print(
            f"  {label:<46} median {statistics.median(values):7.1f} ms   max {max(values):7.1f} ms"
        )


if __name__ == "__main__":
    main()
