"""The live viewer in a real browser: headless Chromium driven by Playwright.

The page must render the 3-D scene (not a blank canvas), show the paper's baseline
tension, follow a slider moved with the keyboard, and then show the tensions that
``serpentail solve --json`` prints for the same command (run as a separate process).
The latency from each key press to the updated panel (and to the next drawn frame) is
measured in the page and printed, never asserted: ``pytest tests/test_viewer.py -s``.

Needs viser, playwright (``pip install '.[test]'``) and a system Chromium (Debian:
``apt-get install chromium``; Playwright's own browser download is not used).
"""

from __future__ import annotations

import io
import json
import os
import shutil
import statistics
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
#: Screenshots go here (results/ is ignored by git).
ARTEFACTS = ROOT / "results" / "test_viewer"
#: Chromium's software WebGL: without these flags the headless page is blank.  The
#: variable SERPENTAIL_CHROMIUM_ARGS replaces them (e.g. to time a GPU-backed browser).
CHROMIUM_ARGS = os.environ.get(
    "SERPENTAIL_CHROMIUM_ARGS", "--use-angle=swiftshader --enable-unsafe-swiftshader"
).split()
#: Key presses on the beta_1 slider (step 0.5 deg): beta_1 = 5 deg at the end.
N_PRESSES = 10
STEP_DEG = 0.5
#: A rendered scene has this much pixel spread at least (grey levels, 0-255); a blank
#: canvas has 0.
MIN_PIXEL_STD = 5.0
TIMEOUT_MS = 120_000  # generous: a loaded machine renders software WebGL slowly


def _chromium() -> str:
    path = shutil.which("chromium") or shutil.which("chromium-browser")
    if path is None:
        pytest.skip(
            "no system Chromium: install one with `sudo apt-get install chromium` "
            "(Debian/Ubuntu) to run the browser test"
        )
    return path


@pytest.fixture(scope="module")
def browser():
    pytest.importorskip("viser", reason="pip install 'serpentail[viewer]'")
    sync_api = pytest.importorskip(
        "playwright.sync_api", reason="pip install playwright (plus a system Chromium)"
    )
    executable = _chromium()
    with sync_api.sync_playwright() as p:
        b = p.chromium.launch(executable_path=executable, headless=True, args=CHROMIUM_ARGS)
        yield b
        b.close()


@pytest.fixture(scope="module")
def viewer(tmp_path_factory):
    from serpentail.viewer import serve

    json_path = tmp_path_factory.mktemp("viewer") / "state.json"
    handle = serve(port=0, client="viser", designs_dir=ROOT / "designs", json_path=json_path)
    handle.json_path = json_path
    yield handle
    handle.stop()


#: The tension table of the panel, read from the page: {cable: (tension text, state)}.
READ_TABLE = """() => {
  const out = {};
  for (const row of document.querySelectorAll('tr')) {
    const cells = [...row.querySelectorAll('td')].map(c => c.textContent.trim());
    if (cells.length === 3 && /^\\d+-\\d+$/.test(cells[0])) out[cells[0]] = [cells[1], cells[2]];
  }
  return out;
}"""

#: Timestamps in the page: the key press, the first DOM change that shows the wanted
#: text, and the next animation frame after it (the scene drawn with the new nodes).
PROBE = """() => {
  window.__probe = {want: null, t0: null, t1: null, frame: null, arrived: null};
  document.addEventListener('keydown', () => { window.__probe.t0 = performance.now(); }, true);
  new MutationObserver(() => {
    const p = window.__probe;
    if (p.want !== null && p.t1 === null && document.body.textContent.includes(p.want)) {
      p.t1 = performance.now();
      p.arrived = window.__batches.filter(t => t >= p.t0 && t <= p.t1).pop() ?? null;
      requestAnimationFrame(() => { p.frame = performance.now(); });
    }
  }).observe(document.body, {subtree: true, childList: true, characterData: true});
}"""

#: Arm the probe for the next key press: the text it waits for, the times cleared.
RESET = "w => Object.assign(window.__probe, {want: w, t1: null, frame: null, arrived: null})"

#: Run before the page's own scripts: the time at which each batch of server messages
#: reaches the page's main thread (viser decodes the websocket in a web worker and posts
#: each batch to the page; this only listens to those posts).
BATCH_CLOCK = """(() => {
  window.__batches = [];
  const Worker = window.Worker;
  window.Worker = function (...args) {
    const worker = new Worker(...args);
    worker.addEventListener('message', () => { window.__batches.push(performance.now()); });
    return worker;
  };
  window.Worker.prototype = Worker.prototype;
})();"""


def _canvas_std(page) -> float:
    from PIL import Image

    png = page.locator("canvas").first.screenshot()
    pixels = np.asarray(Image.open(io.BytesIO(png)).convert("L"), dtype=float)
    return float(pixels.std())


def _cli_solve_json(bend_deg: list[float]) -> dict:
    """``serpentail solve --json --bend-deg ...`` in a fresh process."""
    args = [sys.executable, "-m", "serpentail.cli", "solve", "--json", "--bend-deg"]
    out = subprocess.run(
        args + [f"{v:g}" for v in bend_deg], capture_output=True, text=True, timeout=600
    )
    assert out.returncode == 0, out.stderr
    return json.loads(out.stdout)


def test_viewer_in_browser(browser, viewer):
    page = browser.new_page(viewport={"width": 1280, "height": 800})
    page.set_default_timeout(TIMEOUT_MS)
    page.add_init_script(BATCH_CLOCK)
    page.goto(viewer.url)
    page.wait_for_function(
        "() => document.body.textContent.includes('tension [N]')", timeout=TIMEOUT_MS
    )
    # the baseline of the paper's tail (README: T1-1 = 14.37 N; the paper prints 14.36 N)
    baseline = page.evaluate(READ_TABLE)
    assert baseline["1-1"] == ["14.37", "taut"], baseline

    # the 3-D canvas is drawn: software WebGL may take a few frames
    std = 0.0
    for _ in range(40):
        std = _canvas_std(page)
        if std >= MIN_PIXEL_STD:
            break
        page.wait_for_timeout(250)
    assert std >= MIN_PIXEL_STD, f"blank canvas (pixel std {std:.2f})"

    # move beta_1 with the keyboard, one step per press, timing each update in the page
    slider = page.get_by_role("slider").first
    assert slider.get_attribute("aria-valuenow") == "0"
    slider.focus()
    page.evaluate(PROBE)
    to_text_ms, to_frame_ms, to_server_ms, server_ms, to_sent_ms = [], [], [], [], []
    to_arrived_ms = []
    n = viewer.app.design.n_segments
    for k in range(1, N_PRESSES + 1):
        bend = [k * STEP_DEG] + [0.0] * (2 * n - 1)
        want = "--bend-deg " + " ".join(f"{v:g}" for v in bend)
        page.evaluate(RESET, want)
        page.keyboard.press("ArrowRight")
        page.wait_for_function("() => window.__probe.frame !== null", timeout=TIMEOUT_MS)
        probe = page.evaluate("() => ({...window.__probe, origin: performance.timeOrigin})")
        to_text_ms.append(probe["t1"] - probe["t0"])
        if probe["arrived"] is not None:  # the last batch before the text changed
            to_arrived_ms.append(probe["arrived"] - probe["t0"])
        to_frame_ms.append(probe["frame"] - probe["t0"])
        started, ended = viewer.app.timings[-1]  # the server's refresh [s since the epoch]
        to_server_ms.append(started * 1e3 - probe["origin"] - probe["t0"])
        server_ms.append((ended - started) * 1e3)
        to_sent_ms.append(ended * 1e3 - probe["origin"] - probe["t0"])
    assert slider.get_attribute("aria-valuenow") == f"{N_PRESSES * STEP_DEG:g}"

    # the panel shows what `serpentail solve --json` prints for the same command
    shown = page.evaluate(READ_TABLE)
    expected = _cli_solve_json(bend)
    for name, tension in expected["tensions_N"].items():
        text, state = shown[name]
        assert abs(float(text) - tension) <= 0.005 + 1e-9, (name, text, tension)
        assert state == ("taut" if name in expected["taut"] else "slack"), (name, state)

    # the artefact: a screenshot of the whole page (the notification about software
    # WebGL closed first)
    close = page.locator(".mantine-Notification-closeButton")
    if close.count():
        close.first.click()
        page.wait_for_timeout(300)
    ARTEFACTS.mkdir(parents=True, exist_ok=True)
    path = ARTEFACTS / "viewer.png"
    page.screenshot(path=str(path))

    # the JSON button writes what `serpentail solve --json` prints (the viewer warm-starts,
    # the CLI starts cold: the same equilibrium, to rounding)
    page.get_by_role("button", name="write JSON (as solve --json)").click()
    page.wait_for_function("() => document.body.textContent.includes('wrote ')")
    written = json.loads(viewer.json_path.read_text(encoding="utf-8"))
    assert written.keys() == expected.keys()
    assert written["taut"] == expected["taut"] and written["status"] == "ok"
    for name, tension in expected["tensions_N"].items():
        assert abs(written["tensions_N"][name] - tension) <= 1e-6, name
    np.testing.assert_allclose(written["beta_deg"], expected["beta_deg"], atol=1e-6)
    page.close()

    med = statistics.median
    print(f"\nviewer latency, paper's tail, {N_PRESSES} key presses on the beta_1 slider:")
    for label, values in (
        ("key press -> server has the new value", to_server_ms),
        ("server: solve, scene and panel sent", server_ms),
        ("key press -> new scene and panel sent", to_sent_ms),
        ("key press -> new scene and panel in the page", to_arrived_ms),
        ("key press -> panel text updated in the page", to_text_ms),
        ("key press -> next frame drawn", to_frame_ms),
    ):
        if values:
            print(f"  {label:<46} median {med(values):7.1f} ms   max {max(values):7.1f} ms")
    print(f"viewer screenshot: {path}")


def test_view_command_prints_its_url_and_stops_on_ctrl_c():
    """``serpentail view --client viser --port 0`` serves the page until SIGINT, exits 0."""
    pytest.importorskip("viser", reason="pip install 'serpentail[viewer]'")
    import signal
    import urllib.request

    with subprocess.Popen(
        [sys.executable, "-m", "serpentail.cli", "view", "--client", "viser", "--port", "0"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    ) as proc:
        try:
            line = proc.stdout.readline()
            assert line.startswith("serpentail view: http://127.0.0.1:"), line
            url = line.split()[2]
            with urllib.request.urlopen(url, timeout=60) as response:
                assert response.status == 200
                assert b"<html" in response.read().lower()
            proc.send_signal(signal.SIGINT)
            _, err = proc.communicate(timeout=60)
            assert proc.returncode == 0, err
            assert "stopped" in err
        finally:
            if proc.poll() is None:
                proc.kill()
                proc.communicate()


def test_controls_without_a_browser(tmp_path):
    """Every control's server side: cable mode, an infeasible command and its nearest
    feasible one, the design menu, a bad design file, the JSON button, straight."""
    pytest.importorskip("viser", reason="pip install 'serpentail[viewer]'")
    import serpentail as st
    from serpentail.viewer import serve

    handle = serve(
        port=0, client="viser", designs_dir=ROOT / "designs", json_path=tmp_path / "s.json"
    )
    app = handle.app
    try:
        app.beta[0].value = 6.0  # a callback solves at once (server side)
        bent = app.state.scene
        assert bent.success and bent.cli == "--bend-deg 6 0 0 0"
        # cable mode starts at the bend's own lengths (to the 0.1 mm slider step)
        app.direct.value = True
        assert all(s.visible for s in app.offsets) and not any(s.visible for s in app.beta)
        lengths = app.state.scene.command.lengths_m(app.design)
        np.testing.assert_allclose(lengths, bent.equilibrium.commanded_lengths_m, atol=0.5e-4)
        # two cables of segment 1 shortened together: infeasible, the nearest command helps
        app.offsets[0].value = -60.0
        app.offsets[1].value = -60.0
        bad = app.state.scene
        assert not bad.success and bad.status == "infeasible"
        assert app.nearest_button.visible and "NO EQUILIBRIUM" in app.panel.content
        app._apply_nearest()
        assert app.state.scene.success and not app.nearest_button.visible
        # the JSON button writes solve --json's object
        app._write_json(None)
        written = json.loads((tmp_path / "s.json").read_text(encoding="utf-8"))
        assert written == json.loads(json.dumps(app.state.scene.equilibrium.to_dict()))
        # a bad design file says why and keeps the design
        app._load_path(tmp_path / "missing.toml")
        assert "not loaded" in app.design_note.content
        # the design menu: designs/paper.toml, then back to straight
        app.design_choice.value = "paper.toml"
        assert app.design == st.TailDesign.from_toml(ROOT / "designs" / "paper.toml")
        assert not app.direct.value and app.state.scene.success
        app.beta[1].value = -4.0
        app._reset()
        assert app.state.scene.cli == "--bend-deg 0 0 0 0"
        assert f"| 1-1 | {app.state.scene.tensions_N[0]:.2f} | taut |" in app.panel.content
    finally:
        handle.stop()


def test_target_mode_in_browser(browser):
    """Target mode chosen in the page puts a gizmo at the tip; a target moved from Python
    (through the gizmo's handle, as a drag does) updates the panel in the page, and an
    unreachable one shows "unreachable" with the nearest point."""
    from serpentail.viewer import serve

    handle = serve(port=0, client="viser", designs_dir=None)
    app = handle.app
    page = browser.new_page(viewport={"width": 1280, "height": 800})
    page.set_default_timeout(TIMEOUT_MS)
    try:
        page.goto(handle.url)
        page.wait_for_function("() => document.body.textContent.includes('tension [N]')")
        page.locator("input.mantine-Select-input[value=command]").click()
        page.get_by_role("option", name="target").click()
        page.wait_for_function("() => document.body.textContent.includes('target tip')")
        assert app.wait_idle()
        # the gizmo sits at the tip of the equilibrium shown
        tip = app.target_state.description.scene.disk_center_m[-1]
        np.testing.assert_allclose(app.gizmo.position, tip, atol=1e-6)
        assert app.target_state.description.success
        # a held target (docs/inverse.md's example), then one 2 m away
        app.set_target((-0.10, 0.0, 0.44))
        page.wait_for_function(
            "() => document.body.textContent.includes('-100.0, 0.0, 440.0 mm: held')"
        )
        app.set_target((2.0, 0.0, 0.0))
        page.wait_for_function("() => document.body.textContent.includes('nearest point')")
        text = page.evaluate("() => document.body.textContent")
        desc = app.target_state.description
        assert "unreachable: target unreachable" in text and desc.nearest_m is not None
        assert f"{desc.error_m * 1e3:.1f} mm away" in text
        ARTEFACTS.mkdir(parents=True, exist_ok=True)
        page.screenshot(path=str(ARTEFACTS / "viewer_target.png"))
        # back to command mode: the gizmo goes, the sliders come back
        app.mode.value = "command"
        assert app.gizmo is None and app.command_folder.visible
    finally:
        page.close()
        handle.stop()


def test_target_mode_without_a_browser():
    """Target mode's server side: a burst of drag updates ends at the latest target, the
    tip/COM switch moves the gizmo to the COM, a design load returns to command mode."""
    pytest.importorskip("viser", reason="pip install 'serpentail[viewer]'")
    import serpentail as st
    from serpentail.viewer import serve

    handle = serve(port=0, client="viser", designs_dir=ROOT / "designs")
    app = handle.app
    try:
        app.mode.value = "target"
        assert app.wait_idle() and app.target_kind.visible and not app.command_folder.visible
        targets = [(-0.10 + 0.002 * k, 0.0, 0.44) for k in range(6)]
        for target in targets:  # as drag updates arrive: only the latest must be drawn
            app.submit_target(target)
        assert app.wait_idle()
        desc = app.target_state.description
        np.testing.assert_array_equal(desc.target_m, targets[-1])
        tip = st.forward_kinematics(app.design, desc.scene.equilibrium.q).disk_center_m[-1]
        assert desc.success and np.linalg.norm(tip - targets[-1]) <= desc.inverse.tolerance_m
        assert "held" in app.panel.content
        # the COM target starts where the COM is
        com = desc.scene.com_m
        app.target_kind.value = "COM"
        assert app.wait_idle()
        np.testing.assert_allclose(app.gizmo.position, com, atol=1e-6)
        assert app.target_state.description.success and "target COM" in app.panel.content
        # the JSON button writes the target's equilibrium
        assert app._shown() is app.target_state.description.scene
        # a design load leaves target mode
        app.design_choice.value = "paper.toml"
        assert app.mode.value == "command" and app.gizmo is None and app.state.scene.success
    finally:
        handle.stop()
