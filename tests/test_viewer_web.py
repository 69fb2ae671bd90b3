"""The web client of the live viewer: its JSON API, and the page in a real browser.

The API tests talk to the server with urllib (no browser): the baseline, a command, bad
requests (a clear JSON error, the server keeps serving), an infeasible command and its
nearest feasible one, the design menu, the JSON button, target mode, the static files.
The browser tests drive the system Chromium headless with Playwright, as
tests/test_viewer.py does for the viser client: the canvas is drawn, the baseline
T1-1 = 14.37 N is shown, a slider moved with the keyboard gives the tensions that
``serpentail solve --json`` prints in a separate process, target mode, and the
latency, measured in the page and printed, never asserted
(``pytest tests/test_viewer_web.py -s``).  Screenshots go to ``results/test_viewer``.
"""

from __future__ import annotations

import io
import json
import os
import signal
import statistics
import subprocess
import sys
import urllib.error
import urllib.request
from pathlib import Path

import numpy as np
import pytest

import serpentail as st
from serpentail.model.cables import cable_lengths, straight_cable_lengths
from serpentail.model.kinematic_model import uniform_bend

ROOT = Path(__file__).resolve().parents[1]
ARTEFACTS = ROOT / "results" / "test_viewer"
N_PRESSES = 10
STEP_DEG = 0.5
#: Pause after each answer is drawn, before the next key press [ms]: each press is then
#: timed from an idle page (a software renderer takes tens of ms per frame, and presses
#: faster than that queue behind the frames still being drawn).  The variable
#: SERPENTAIL_VIEWER_PAUSE_MS replaces it (0: the next press as soon as a frame is drawn,
#: as tests/test_viewer.py presses the viser client's slider).
PAUSE_MS = int(os.environ.get("SERPENTAIL_VIEWER_PAUSE_MS", "300"))
MIN_PIXEL_STD = 5.0
TIMEOUT_MS = 120_000
#: Added to tests/test_viewer.py's CHROMIUM_ARGS (SwiftShader WebGL) for the web client:
#: the compositor draws in software (Skia) instead of through SwiftShader's GL, which
#: presents the frame with the new scene in about a third of the time (docs/performance.md,
#: "When the frame with the new scene is done"); WebGL still runs on SwiftShader.  A
#: user's headless run can use the same flag.  SERPENTAIL_CHROMIUM_ARGS, when set,
#: replaces both (nothing added).
WEB_CHROMIUM_FLAGS = (
    [] if "SERPENTAIL_CHROMIUM_ARGS" in os.environ else ["--disable-gpu-compositing"]
)


@pytest.fixture(scope="module")
def web(tmp_path_factory):
    from serpentail.viewer import serve

    json_path = tmp_path_factory.mktemp("web") / "state.json"
    handle = serve(port=0, designs_dir=ROOT / "designs", json_path=json_path)
    handle.json_path = json_path
    yield handle
    handle.stop()


def _request(url: str, path: str, body=None, raw: bytes | None = None):
    """GET (no body) or POST ``path``; returns (HTTP status, decoded JSON)."""
    data = raw if raw is not None else (None if body is None else json.dumps(body).encode())
    req = urllib.request.Request(url + path, data=data, method="GET" if data is None else "POST")
    req.add_header("Content-Type", "application/json")
    try:
        with urllib.request.urlopen(req, timeout=600) as response:
            return response.status, json.loads(response.read())
    except urllib.error.HTTPError as exc:
        return exc.code, json.loads(exc.read())


def _table(panel_html: str) -> dict:
    """{cable: [tension text, state]} of the panel's tensions table."""
    import re

    rows = re.findall(r"<tr><td>(\d+-\d+)</td><td>([^<]*)</td><td>([^<]*)</td></tr>", panel_html)
    return {name: [t, state] for name, t, state in rows}


# ---------------------------------------------------------------- the JSON API


def test_state_shows_the_paper_baseline(web):
    status, state = _request(web.url, "/api/state")
    assert status == 200
    # README: T1-1 = 14.37 N (the paper prints 14.36 N)
    assert _table(state["answer"]["panel"])["1-1"] == ["14.37", "taut"]
    assert state["design"]["n_segments"] == 2 and state["design"]["cable_names"][0] == "1-1"
    assert "paper.toml" in state["designs"] and state["answer"]["mode"] == "command"
    scene = state["answer"]["scene"]
    centers = np.asarray(scene["disk_center_m"])
    assert np.all(centers[:, 1] == 0.0) and np.all(centers[:, 0] <= 0.0)  # planar, sagging
    assert len(scene["cables"]) == 6


def test_command_is_solved_and_drawn(web):
    design = st.TailDesign.paper()
    bend = [6.0, -3.0, 0.0, 2.0]
    body = {"mode": "bend", "beta_deg": bend[:2], "gamma_deg": bend[2:]}
    status, answer = _request(web.url, "/api/command", body)
    assert status == 200 and answer["scene"]["success"]
    assert answer["scene"]["cli"] == "--bend-deg 6 -3 0 2"
    # the same command solved cold from Python: the same tensions, to the digits shown
    q = uniform_bend(design, bend[:2], bend[2:])
    eq = st.solve_statics(design, cable_lengths(design, q))
    table = _table(answer["panel"])
    for name, t, taut in zip(design.cable_names, eq.tensions_N, eq.taut, strict=True):
        assert abs(float(table[name][0]) - t) <= 0.005 + 1e-9, name
        assert table[name][1] == ("taut" if taut else "slack")
    # the scene's tip is the equilibrium's last disk (forward kinematics of its q)
    tip = st.forward_kinematics(design, eq.q).disk_center_m[-1]
    np.testing.assert_allclose(answer["scene"]["disk_center_m"][-1], tip, atol=1e-6)
    # the command's own cable offsets (what the page's cable-offset switch starts from)
    offsets = (cable_lengths(design, q) - straight_cable_lengths(design)) * 1e3
    np.testing.assert_allclose(answer["scene"]["command_offsets_mm"], offsets, atol=1e-9)


@pytest.mark.parametrize(
    ("raw", "path", "status", "words"),
    [
        (b"{not json", "/api/command", 400, "not JSON"),
        (b'{"mode": "twist"}', "/api/command", 400, "mode = 'twist'"),
        (b'{"beta_deg": [1, 2, 3]}', "/api/command", 400, "beta_deg: must be a list of 2"),
        (b'{"offsets_mm": [1, 2, "x", 4, 5, 6]}', "/api/command", 400, "offsets_mm"),
        (b'{"beta_deg": [NaN, 0]}', "/api/command", 400, "finite numbers"),
        (b"[1, 2]", "/api/command", 400, "must be a JSON object"),
        (b'{"kind": "elbow", "target_m": [0, 0, 0.4]}', "/api/target", 400, "kind = 'elbow'"),
        (b'{"kind": "tip"}', "/api/target", 400, "target_m: missing"),
        (b'{"choice": "nope.toml"}', "/api/design", 400, "not in the design menu"),
        (b"{}", "/api/nothing", 404, "no such request"),
    ],
)
def test_bad_requests_get_a_clear_json_error(web, raw, path, status, words):
    got, answer = _request(web.url, path, raw=raw)
    assert got == status and words in answer["error"], answer
    assert _request(web.url, "/api/state")[0] == 200  # the server keeps serving


def test_a_page_that_goes_away_is_no_error(web, capfd):
    """Connections closed mid-request or before the answer leave the server serving."""
    import socket

    host, port = web.url.removeprefix("http://").split(":")
    for data in (b"POST /api/command HTTP/1.1\r\nContent-Length: 500\r\n\r\n{", b"GET /"):
        with socket.create_connection((host, int(port)), timeout=60) as sock:
            sock.sendall(data)
    assert _request(web.url, "/api/state")[0] == 200
    assert "Traceback" not in capfd.readouterr().err


def test_infeasible_command_shows_message_and_nearest_feasible(web):
    bad = {"mode": "lengths", "offsets_mm": [-60.0, -60.0, 0.0, 0.0, 0.0, 0.0]}
    status, answer = _request(web.url, "/api/command", bad)
    assert status == 200 and not answer["scene"]["success"]
    assert "NO EQUILIBRIUM" in answer["panel"] and "nearest feasible command" in answer["panel"]
    nearest = answer["scene"]["nearest_offsets_mm"]
    assert len(nearest) == 6
    # the page applies it rounded up to the 0.1 mm step of its sliders
    rounded = [float(np.ceil(v / 0.1 - 1e-9) * 0.1) for v in nearest]
    status, fixed = _request(web.url, "/api/command", {"mode": "lengths", "offsets_mm": rounded})
    assert status == 200 and fixed["scene"]["success"], fixed["panel"]


def test_design_menu_and_file(web, tmp_path):
    status, out = _request(web.url, "/api/design", {"path": str(tmp_path / "missing.toml")})
    assert status == 200 and not out["loaded"] and "not loaded" in out["note"]
    status, out = _request(web.url, "/api/design", {"choice": "paper.toml"})
    assert status == 200 and out["loaded"]
    assert web.app.design == st.TailDesign.from_toml(ROOT / "designs" / "paper.toml")
    assert _table(out["answer"]["panel"])["1-1"] == ["14.37", "taut"]
    status, out = _request(web.url, "/api/design", {"choice": "paper (built-in)"})
    assert status == 200 and out["loaded"] and web.app.design == st.TailDesign.paper()


def test_json_button_writes_solve_json(web, tmp_path):
    _request(web.url, "/api/command", {"beta_deg": [4.0, 0.0]})
    status, out = _request(web.url, "/api/json", {"path": "out.json"})
    assert status == 200 and "wrote" in out["note"] and out["name"] == "out.json"
    path = web.json_path.parent / "out.json"  # only into the default file's folder
    written = json.loads(path.read_text(encoding="utf-8"))
    assert written == json.loads(out["text"])
    assert written == json.loads(json.dumps(web.app.shown().equilibrium.to_dict()))
    # a path, a folder or another suffix is never written, wherever it points
    for name in (str(tmp_path / "elsewhere.json"), "../up.json", "sub/dir.json", "state.txt"):
        status, out = _request(web.url, "/api/json", {"path": name})
        assert status == 200 and "not written" in out["note"] and out["text"] == "", name
    assert not (tmp_path / "elsewhere.json").exists()
    assert not (web.json_path.parent.parent / "up.json").exists()


def test_requests_from_another_site_are_refused(web):
    # cross-site request forgery and DNS rebinding: another page in the user's browser
    # must not drive the server (it writes files)
    port = web.port
    cases = [
        ({"Origin": "http://evil.example"}, 403),
        ({"Host": f"evil.example:{port}", "Origin": f"http://evil.example:{port}"}, 403),
        ({"Origin": f"http://127.0.0.1:{port}"}, 200),
        ({"Host": f"localhost:{port}", "Origin": f"http://localhost:{port}"}, 200),
        ({}, 200),
    ]
    for headers, expected in cases:
        req = urllib.request.Request(
            web.url + "/api/command", data=json.dumps({"beta_deg": [1.0, 0.0]}).encode()
        )
        for key, value in headers.items():
            req.add_header(key, value)
        try:
            with urllib.request.urlopen(req, timeout=600) as response:
                status, body = response.status, json.loads(response.read())
        except urllib.error.HTTPError as exc:
            status, body = exc.code, json.loads(exc.read())
        assert status == expected, (headers, body)
        if expected == 403:
            assert "is not this server" in body["error"]


def test_target_mode_api(web):
    if not web.app.solve_inverse:
        pytest.skip("this serpentail has no solve_inverse")
    _request(web.url, "/api/command", {"beta_deg": [0.0, 0.0]})
    tip = np.asarray(web.app.state.scene.disk_center_m[-1])
    status, out = _request(web.url, "/api/target/start", {"kind": "tip"})
    assert status == 200 and out["mode"] == "target" and out["target"]["success"]
    np.testing.assert_allclose(out["target"]["target_m"], tip, atol=1e-12)
    status, out = _request(web.url, "/api/target", {"kind": "tip", "target_m": [-0.1, 0.0, 0.44]})
    assert out["target"]["success"] and "-100.0, 0.0, 440.0 mm: held" in out["panel"]
    status, out = _request(web.url, "/api/target", {"kind": "tip", "target_m": [2.0, 0.0, 0.0]})
    assert out["target"]["status"] == "unreachable" and out["target"]["nearest_m"] is not None
    assert "unreachable" in out["panel"] and "nearest point" in out["panel"]
    # the COM target starts at the COM of the tail shown
    com = web.app.shown().com_m
    status, out = _request(web.url, "/api/target/start", {"kind": "com"})
    np.testing.assert_allclose(out["target"]["target_m"], com, atol=1e-12)
    assert "target COM" in out["panel"]
    # a command leaves target mode
    status, out = _request(web.url, "/api/command", {"beta_deg": [0.0, 0.0]})
    assert out["mode"] == "command" and out["target"] is None


def test_static_files(web):
    with urllib.request.urlopen(web.url + "/", timeout=60) as response:
        assert response.headers["Content-Type"].startswith("text/html")
        assert b'type="importmap"' in response.read()
    with urllib.request.urlopen(web.url + "/static/three/three.module.min.js") as response:
        assert response.headers["Content-Type"].startswith("text/javascript")
    with urllib.request.urlopen(web.url + "/static/three/LICENSE") as response:
        assert b"MIT" in response.read()
    for bad in ("/static/../web_server.py", "/static/%2e%2e/web_server.py", "/etc/passwd"):
        assert _request(web.url, bad)[0] == 404, bad


def test_view_command_serves_the_web_client_and_stops_on_ctrl_c():
    with subprocess.Popen(
        [sys.executable, "-m", "serpentail.cli", "view", "--port", "0"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    ) as proc:
        try:
            line = proc.stdout.readline()
            assert line.startswith("serpentail view: http://127.0.0.1:"), line
            url = line.split()[2]
            status, state = _request(url, "/api/state")
            assert status == 200 and _table(state["answer"]["panel"])["1-1"][0] == "14.37"
            proc.send_signal(signal.SIGINT)
            _, err = proc.communicate(timeout=60)
            assert proc.returncode == 0, err
            assert "stopped" in err
        finally:
            if proc.poll() is None:
                proc.kill()
                proc.communicate()


def test_view_rejects_a_host_it_cannot_serve(capsys):
    from serpentail.cli.app import main

    assert main(["view", "--host", "256.0.0.1", "--port", "0"]) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and "--host 256.0.0.1" in err


# ---------------------------------------------------------------- in a browser


def _web_flags() -> list[str]:
    """The web client's Chromium flags: tests/test_viewer.py's, plus WEB_CHROMIUM_FLAGS."""
    from test_viewer import CHROMIUM_ARGS

    return CHROMIUM_ARGS + WEB_CHROMIUM_FLAGS


@pytest.fixture(scope="module")
def browser():
    from test_viewer import _chromium

    sync_api = pytest.importorskip(
        "playwright.sync_api", reason="pip install playwright (plus a system Chromium)"
    )
    executable = _chromium()
    with sync_api.sync_playwright() as p:
        b = p.chromium.launch(executable_path=executable, headless=True, args=_web_flags())
        yield b
        b.close()


#: The time of every key press, in the page's clock, and the browser's Event Timing entry
#: of each (its startTime + duration: when the frame after the keydown handler was
#: presented, the latency a browser reports for an interaction, INP).
KEY_CLOCK = """(() => { window.__keys = []; window.__events = [];
  document.addEventListener('keydown', () => window.__keys.push(performance.now()), true);
  if ((PerformanceObserver.supportedEntryTypes || []).includes('event')) {
    new PerformanceObserver((list) => {
      for (const e of list.getEntries()) {
        if (e.name === 'keydown') window.__events.push([e.startTime, e.duration]);
      }
    }).observe({ type: 'event', durationThreshold: 16, buffered: true });
  } })();"""

READ_TABLE = """() => {
  const out = {};
  for (const row of document.querySelectorAll('#result tr')) {
    const cells = [...row.querySelectorAll('td')].map(c => c.textContent.trim());
    if (cells.length === 3) out[cells[0]] = [cells[1], cells[2]];
  }
  return out;
}"""


def _canvas_std(page) -> float:
    from PIL import Image

    png = page.locator("canvas").first.screenshot()
    pixels = np.asarray(Image.open(io.BytesIO(png)).convert("L"), dtype=float)
    return float(pixels.std())


def _open(browser, url):
    page = browser.new_page(viewport={"width": 1280, "height": 800})
    page.set_default_timeout(TIMEOUT_MS)
    page.add_init_script(KEY_CLOCK)
    page.goto(url)
    page.wait_for_function("() => document.body.dataset.ready === 'true'", polling=100)
    return page


def _idle(page) -> None:
    page.evaluate("() => window.serpentail.whenIdle()")


def test_web_viewer_in_browser(browser, web):
    _request(web.url, "/api/design", {"choice": "paper (built-in)"})  # the start state
    page = _open(browser, web.url)
    assert page.evaluate(READ_TABLE)["1-1"] == ["14.37", "taut"]
    std = _canvas_std(page)
    assert std >= MIN_PIXEL_STD, f"blank canvas (pixel std {std:.2f})"

    # beta_1 moved with the keyboard, one step per press, each answer timed in the page
    slider = page.get_by_label("β1 [deg]", exact=True)
    assert slider.input_value() == "0"
    slider.focus()
    for k in range(1, N_PRESSES + 1):
        page.keyboard.press("ArrowRight")
        page.wait_for_function(f"() => window.serpentail.timings.length >= {k + 1}", polling=250)
        _idle(page)
        page.wait_for_timeout(PAUSE_MS)
    assert slider.input_value() == f"{N_PRESSES * STEP_DEG:g}"
    timings = page.evaluate("() => window.serpentail.timings.slice(1)")
    keys = page.evaluate("() => window.__keys")
    events = page.evaluate("() => window.__events")
    options = page.evaluate("() => window.serpentail.options()")

    # the panel shows what `serpentail solve --json` prints for the same command
    bend = [N_PRESSES * STEP_DEG, 0.0, 0.0, 0.0]
    shown = page.evaluate(READ_TABLE)
    expected = _cli_solve_json(bend)
    for name, tension in expected["tensions_N"].items():
        text, state = shown[name]
        assert abs(float(text) - tension) <= 0.005 + 1e-9, (name, text, tension)
        assert state == ("taut" if name in expected["taut"] else "slack"), (name, state)
    assert "--bend-deg 5 0 0 0" in page.inner_text("#result")

    # a burst of presses faster than the answers: the page ends at the newest value
    for _ in range(6):
        page.keyboard.press("ArrowLeft")
    _idle(page)
    page.wait_for_function(
        "() => document.querySelector('#result').textContent.includes('--bend-deg 2 0 0 0')"
    )

    ARTEFACTS.mkdir(parents=True, exist_ok=True)
    page.keyboard.press("End")  # beyond the joint limit: infeasible, its message shown
    _idle(page)
    assert "NO EQUILIBRIUM" in page.inner_text("#result")
    assert page.locator("#nearest").is_visible()
    page.locator("#nearest").click()
    _idle(page)
    assert page.locator("#direct").is_checked() and "equilibrium (ok)" in page.inner_text("#result")
    page.locator("#straight").click()
    _idle(page)
    page.locator("#direct").uncheck()
    _idle(page)
    page.get_by_label("β1 [deg] value").fill("5")  # typed into the number box
    page.get_by_label("β1 [deg] value").press("Enter")
    _idle(page)
    assert "--bend-deg 5 0 0 0" in page.inner_text("#result")
    # orbit the camera with the mouse (the tip moves on screen), then reset the view
    tip = list(web.app.shown().disk_center_m[-1])
    home = np.array(page.evaluate("p => window.serpentail.screenOf(p)", tip))
    page.mouse.move(300, 700)
    page.mouse.down()
    page.mouse.move(380, 660, steps=5)
    page.mouse.up()
    moved = np.array(page.evaluate("p => window.serpentail.screenOf(p)", tip))
    assert np.hypot(*(moved - home)) > 5.0, (home, moved)
    page.locator("#reset-view").click()
    back = np.array(page.evaluate("p => window.serpentail.screenOf(p)", tip))
    np.testing.assert_allclose(back, home, atol=0.5)
    page.locator("#json-path").fill("serpentail_state.json")  # no machine path in the picture
    page.evaluate(
        "() => { document.activeElement.blur(); document.getElementById('panel').scrollTop = 0; }"
    )
    page.screenshot(path=str(ARTEFACTS / "viewer_web.png"))

    # the JSON button writes what `serpentail solve --json` prints, and offers a download
    page.locator("#json-path").fill(web.json_path.name)
    with page.expect_download() as download:
        page.locator("#write-json").click()
    assert download.value.suggested_filename == web.json_path.name
    written = json.loads(web.json_path.read_text(encoding="utf-8"))
    assert written["taut"] == expected["taut"] and written["status"] == "ok"
    for name, tension in expected["tensions_N"].items():
        assert abs(written["tensions_N"][name] - tension) <= 1e-6, name
    page.close()
    _print_latency("web", timings, keys, events, options)


def _print_latency(client: str, timings: list, keys: list, events: list, options: dict) -> None:
    """Print the medians and maxima of each stage of the page's timings (never asserted).

    ``timings``: the page's records (``window.serpentail.timings``); ``keys``: the key
    press times; ``events``: the Event Timing entries of the ``keydown`` events
    ([startTime, duration]; the frame after the handler was presented at their sum), all
    in the page's clock [ms]; ``options``: the page's
    renderer options (``window.serpentail.options()``).
    """
    rows = {
        "key press -> input event": [],
        "input -> request sent": [],
        "server (solve, scene JSON, panel)": [],
        "network and HTTP (both ways)": [],
        "JSON parsed": [],
        "geometry and panel updated": [],
        "renderer.render": [],
        "render -> next animation frame": [],
        "key press -> next animation frame": [],
        "key press -> the animation frame after it": [],
        "key press -> new scene's frame painted": [],
        "key press -> new scene's frame presented": [],
        "key press -> keydown's frame presented (INP)": [],
    }
    for rec, key in zip(timings, keys, strict=False):
        values = [
            rec["t_input"] - key,
            rec["t_sent"] - rec["t_input"],
            rec["server_ms"],
            rec["t_response"] - rec["t_sent"] - rec["server_ms"],
            rec["t_json"] - rec["t_response"],
            rec["t_applied"] - rec["t_json"],
            rec["t_rendered"] - rec["t_applied"],
            rec["t_frame"] - rec["t_rendered"],
            rec["t_frame"] - key,
            rec["t_frame2"] - key,
            # Element Timing of the panel's new text, drawn in the same frame as the scene
            # (none when the browser has no Element Timing)
            None if rec.get("t_paint") is None else rec["t_paint"] - key,
            None if rec.get("t_present") is None else rec["t_present"] - key,
            None,
        ]
        for row, v in zip(rows.values(), values, strict=True):
            if v is not None:
                row.append(v)
    for key in keys[: len(timings)]:  # each press's own entry: the one that starts nearest
        start, duration = min(events, key=lambda e: abs(e[0] - key), default=(None, None))
        if start is not None and abs(start - key) < 8.0:
            rows["key press -> keydown's frame presented (INP)"].append(start + duration - key)
    n = len(rows["renderer.render"])
    print(
        f"\nviewer latency ({client} client), paper's tail, {n} key presses on the beta_1 "
        f"slider, a {PAUSE_MS} ms pause after each answer drawn:"
    )
    aa = "off" if options.get("antialias") is False else "on"
    flags = " ".join(_web_flags())
    print(f"  ({options.get('renderer')}; antialias {aa}; Chromium flags: {flags})")
    for label, values in rows.items():
        if not values:
            print(f"  {label:<46} (not measured by this browser)")
            continue
        med = statistics.median(values)
        print(f"  {label:<46} median {med:7.1f} ms   max {max(values):7.1f} ms")


def _cli_solve_json(bend_deg: list[float]) -> dict:
    """``serpentail solve --json --bend-deg ...`` in a fresh process."""
    args = [sys.executable, "-m", "serpentail.cli", "solve", "--json", "--bend-deg"]
    out = subprocess.run(
        args + [f"{v:g}" for v in bend_deg], capture_output=True, text=True, timeout=600
    )
    assert out.returncode == 0, out.stderr
    return json.loads(out.stdout)


def _drag_up(page, point_m) -> None:
    """Drag the gizmo at ``point_m`` by its x arrow, 40 px upwards along it on screen."""
    x0, y0 = page.evaluate("p => window.serpentail.screenOf(p)", list(point_m))
    up = [point_m[0] + 0.02, point_m[1], point_m[2]]
    x1, y1 = page.evaluate("p => window.serpentail.screenOf(p)", up)
    d = np.array([x1 - x0, y1 - y0]) / np.hypot(x1 - x0, y1 - y0)
    start = np.array([x0, y0]) + 40.0 * d  # on the arrow's shaft
    page.mouse.move(*start)
    page.mouse.down()
    for k in range(1, 11):
        page.mouse.move(*(start + 4.0 * k * d))
        page.wait_for_timeout(20)
    page.mouse.up()


def test_web_target_mode_in_browser(browser, web):
    if not web.app.solve_inverse:
        pytest.skip("this serpentail has no solve_inverse")
    _request(web.url, "/api/design", {"choice": "paper (built-in)"})
    page = _open(browser, web.url)
    try:
        page.locator("#mode").select_option("target")
        page.wait_for_function("() => document.body.textContent.includes('target tip')")
        _idle(page)
        assert not page.locator("#command-section").is_visible()
        # drag the gizmo's x (up) arrow with the mouse: the target moves along x only
        before = np.array(web.app.target_state.description.target_m)
        _drag_up(page, before)
        _idle(page)
        after = np.array(web.app.target_state.description.target_m)
        assert after[0] > before[0] + 0.005, (before, after)
        np.testing.assert_allclose(after[1:], before[1:], atol=1e-9)
        assert "held" in page.inner_text("#result")
        page.evaluate("() => window.serpentail.setTarget([-0.10, 0.0, 0.44])")
        page.wait_for_function(
            "() => document.body.textContent.includes('-100.0, 0.0, 440.0 mm: held')"
        )
        page.evaluate("() => window.serpentail.setTarget([2.0, 0.0, 0.0])")
        page.wait_for_function("() => document.body.textContent.includes('nearest point')")
        desc = web.app.target_state.description
        text = page.inner_text("#result")
        assert "unreachable: target unreachable" in text and desc.nearest_m is not None
        assert f"{desc.error_m * 1e3:.1f} mm away" in text
        ARTEFACTS.mkdir(parents=True, exist_ok=True)
        page.screenshot(path=str(ARTEFACTS / "viewer_web_target.png"))
        page.locator("#kind").select_option("com")
        page.wait_for_function("() => document.body.textContent.includes('target COM')")
        page.locator("#mode").select_option("command")
        page.wait_for_function("() => document.body.textContent.includes('--bend-deg')")
        assert page.locator("#command-section").is_visible() and web.app.target_state is None
        # the design menu: a file of designs/, its sliders and baseline
        page.locator("#design").select_option("paper.toml")
        page.wait_for_function("() => document.body.textContent.includes('loaded ')")
        assert page.locator("#design-note").inner_text().startswith("loaded ")
        assert page.evaluate(READ_TABLE)["1-1"] == ["14.37", "taut"]
        assert page.get_by_label("β1 [deg]", exact=True).input_value() == "0"
    finally:
        page.close()
