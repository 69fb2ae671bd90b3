"""``serve_web``: the lightweight web client's server (the standard library only).

A :class:`http.server.ThreadingHTTPServer` serves the page (``viewer/static``: HTML,
JavaScript and three.js, vendored) and a small JSON API.  Every change starts in the
page, which POSTs the whole command and draws the scene of the answer, rendering one
frame (no animation loop); the page keeps at most one request in flight and sends its
newest value when the answer arrives, so a burst of slider moves solves only the latest
command.  :class:`WebViewer` holds the state (the command mode's
:class:`~serpentail.viewer.state.ViewerState`, target mode's
:class:`~serpentail.viewer.target.TargetState`) and never raises for a bad request or a
failed solve: a bad request is answered with HTTP 400 and ``{"error": message}``.

API (JSON bodies; lengths in metres, angles in degrees, offsets in mm)::

    GET  /api/state          design, sliders, design menu, and the scene shown
    POST /api/command        {"mode", "beta_deg", "gamma_deg", "offsets_mm"} -> answer
    POST /api/target/start   {"kind": "tip"|"com"}: target mode at that point -> answer
    POST /api/target         {"kind", "target_m": [x, y, z]} -> answer
    POST /api/design         {"choice": menu entry} or {"path": file} -> state
    POST /api/json           {"path": file}: write the result as solve --json prints it
"""

from __future__ import annotations

import errno
import json
import math
import sys
import threading
import time
from dataclasses import dataclass
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from pathlib import Path

from ..design.tail import TailDesign
from ..errors import SerpentailError
from ..fileio import write_atomic
from .app import (
    ANGLE_RANGE_FACTOR,
    ANGLE_STEP_DEG,
    OFFSET_STEP_MM,
    PAPER_ENTRY,
    _design_files,
    _offset_span_mm,
)
from .state import Command, ViewerState, inverse_solver, json_file_name_ok, solve_json_text
from .target import TargetState, point_of
from .web_api import (
    RequestError,
    colorbar_json,
    command_from_json,
    design_json,
    panel_html,
    scene_json,
    target_from_json,
)

__all__ = ["STATIC_DIR", "WebViewer", "WebViewerHandle", "serve_web"]

#: The page's files (package data).
STATIC_DIR = Path(__file__).resolve().parent / "static"
CONTENT_TYPES = {
    ".html": "text/html; charset=utf-8",
    ".js": "text/javascript; charset=utf-8",
    ".css": "text/css; charset=utf-8",
    "": "text/plain; charset=utf-8",
}
#: Ports tried after a busy one (the next free one is used).
PORT_TRIES = 50
#: The largest request body accepted [bytes].
MAX_BODY = 1 << 20


class WebViewer:
    """The web client's state and its answers to the page's requests (no HTTP here).

    Parameters
    ----------
    design : TailDesign
        The tail shown first, at its straight command.
    designs_dir : path or None
        Folder whose ``*.toml`` files the design menu offers.
    json_path : path
        Default file of the "write JSON" button; the button writes only into its folder
        (:meth:`write_json`).
    """

    def __init__(self, design: TailDesign, designs_dir=None, json_path="serpentail_state.json"):
        self.lock = threading.RLock()
        self.files = _design_files(designs_dir)
        self.json_path = Path(json_path)
        self.solve_inverse = inverse_solver()
        self.load(design)

    def load(self, design: TailDesign) -> None:
        """Show ``design`` at its straight command (command mode)."""
        with self.lock:
            self.design = design
            self.state = ViewerState(design)
            self.target_state: TargetState | None = None
            self.state.update(Command.straight(design))

    # ------------------------------------------------------------------ answers
    def shown(self):
        """Return the scene description drawn now (target mode's or command mode's)."""
        if self.target_state is not None and self.target_state.description is not None:
            return self.target_state.description.scene
        return self.state.scene

    def answer(self) -> dict:
        """Return the scene shown, its panel HTML, colour bar and target (``"target"``)."""
        t = self.target_state.description if self.target_state is not None else None
        desc = t.scene if t is not None else self.state.scene
        out = {
            "mode": "target" if self.target_state is not None else "command",
            "scene": scene_json(desc, self.design),
            "panel": panel_html(t.panel_markdown() if t is not None else desc.panel_markdown()),
            "colorbar": colorbar_json(desc.tension_scale_N),
            "target": None,
        }
        if t is not None:
            out["target"] = {
                "kind": t.kind,
                "target_m": [float(v) for v in t.target_m],
                "nearest_m": None if t.nearest_m is None else [float(v) for v in t.nearest_m],
                "status": t.status,
                "success": bool(t.success),
            }
        return out

    def state_json(self) -> dict:
        """Answer ``GET /api/state``: design, sliders, menu entries and the scene shown."""
        with self.lock:
            d = self.design
            limit = math.degrees(d.joint_limit_rad)
            reach = ANGLE_STEP_DEG * math.ceil(ANGLE_RANGE_FACTOR * limit / ANGLE_STEP_DEG)
            return {
                "design": design_json(d),
                "sliders": {
                    "angle_reach_deg": reach,
                    "angle_step_deg": ANGLE_STEP_DEG,
                    "offset_span_mm": _offset_span_mm(d),
                    "offset_step_mm": OFFSET_STEP_MM,
                },
                "designs": [PAPER_ENTRY, *self.files],
                "target_mode": self.solve_inverse is not None,
                "json_path": self.json_path.name,
                "answer": self.answer(),
            }

    def command(self, payload) -> dict:
        """Answer ``POST /api/command``: solve the command (warm-started), leave target mode."""
        with self.lock:
            command = command_from_json(payload, self.design)
            self.target_state = None
            self.state.update(command)
            return self.answer()

    def start_target(self, payload) -> dict:
        """Answer ``POST /api/target/start``: target mode, the target at the point shown."""
        if not isinstance(payload, dict):
            raise RequestError(f"a target start must be a JSON object, got {payload!r}")
        kind = payload.get("kind", "tip")
        if kind not in ("tip", "com"):
            raise RequestError(f"kind = {kind!r}: must be 'tip' or 'com'")
        with self.lock:
            if self.solve_inverse is None:
                raise RequestError("target mode needs serpentail.solve_inverse (not installed)")
            old = self.target_state
            scene = self.shown()
            initial = old.last if old is not None else self.state.last
            self.target_state = TargetState(
                self.design, kind, initial=initial, solve=self.solve_inverse
            )
            self.target_state.update(point_of(scene, kind))
            return self.answer()

    def target(self, payload) -> dict:
        """Answer ``POST /api/target``: solve for the target (target mode must be on)."""
        kind, target_m = target_from_json(payload)
        with self.lock:
            if self.target_state is None or self.target_state.kind != kind:
                self.start_target({"kind": kind})
            self.target_state.update(target_m)
            return self.answer()

    def choose_design(self, payload) -> dict:
        """Answer ``POST /api/design``: a menu entry or a file.

        The answer is :meth:`state_json`'s, plus ``"loaded"`` (False: the design stays)
        and ``"note"`` (what happened, HTML).
        """
        if not isinstance(payload, dict) or not ({"choice", "path"} & payload.keys()):
            raise RequestError('a design request is {"choice": entry} or {"path": file}')
        with self.lock:
            if "choice" in payload:
                choice = payload["choice"]
                if choice == PAPER_ENTRY:
                    self.load(TailDesign.paper())
                    loaded, note = True, "loaded the paper's tail"
                elif isinstance(choice, str) and choice in self.files:
                    loaded, note = self._load_path(self.files[choice])
                else:
                    raise RequestError(f"choice = {choice!r}: not in the design menu")
            else:
                loaded, note = self._load_path(str(payload["path"]))
            out = self.state_json()
            out["loaded"], out["note"] = loaded, note
            return out

    def _load_path(self, path) -> tuple[bool, str]:
        if not str(path).strip():
            return False, "type the path of a design TOML file"
        try:
            design = TailDesign.from_toml(str(path).strip())
        except (SerpentailError, OSError) as exc:
            return False, "<b>not loaded:</b> " + _escape(" ".join(str(exc).splitlines()))
        self.load(design)
        return True, f"loaded <code>{_escape(str(path))}</code>"

    def write_json(self, payload) -> dict:
        """Answer ``POST /api/json``: write the result shown as ``solve --json`` prints it.

        The page names a file, not a path: it is written into the folder of the default
        ``json_path``, and only a name ending in ``.json`` without folders is accepted, so
        that a request can never write elsewhere on the machine.  Returns ``{"note",
        "text", "name"}`` (``text`` is empty when nothing was written).
        """
        path_text = payload.get("path", "") if isinstance(payload, dict) else ""
        name = str(path_text).strip() or self.json_path.name
        folder = self.json_path.parent
        if not json_file_name_ok(name):
            note = (
                f"<b>not written:</b> {_escape(name)!s}: give a file name ending in .json "
                f"(no folders); it is written in <code>{_escape(str(folder.resolve()))}</code>"
            )
            return {"note": note, "text": "", "name": ""}
        with self.lock:
            desc = self.shown()
            eq = desc.equilibrium if desc is not None else None
            if eq is None:
                msg = desc.message if desc is not None else ""
                return {"note": "no result to write: " + _escape(msg), "text": "", "name": ""}
            text = solve_json_text(eq) + "\n"
            path = folder / name
            try:
                write_atomic(path, text)
            except OSError as exc:
                return {"note": f"<b>not written:</b> {_escape(str(exc))}", "text": "", "name": ""}
            note = f"wrote <code>{_escape(str(path))}</code> (<code>serpentail solve --json "
            note += f"{_escape(desc.cli)}</code>)"
            return {"note": note, "text": text, "name": path.name}


def _escape(text: str) -> str:
    import html

    return html.escape(text, quote=False)


#: The names of this machine a local-only server answers to.
LOCAL_NAMES = frozenset({"127.0.0.1", "localhost", "::1", "[::1]"})

ROUTES = {
    "/api/command": WebViewer.command,
    "/api/target/start": WebViewer.start_target,
    "/api/target": WebViewer.target,
    "/api/design": WebViewer.choose_design,
    "/api/json": WebViewer.write_json,
}


class _Handler(BaseHTTPRequestHandler):
    """One request of the page (the viewer is ``self.server.viewer``)."""

    protocol_version = "HTTP/1.1"  # keep-alive: the page reuses one connection
    disable_nagle_algorithm = True  # headers and body leave together (no delayed-ACK wait)
    server_version = "serpentail-view"

    def log_message(self, format, *args):  # noqa: A002 -- the base class's name
        """Log nothing (the page polls nothing; errors are answered as JSON)."""

    def _send(self, status: int, body: bytes, kind: str) -> None:
        self.send_response(status)
        self.send_header("Content-Type", kind)
        self.send_header("Content-Length", str(len(body)))
        self.send_header("Cache-Control", "no-store")
        self.end_headers()
        self.wfile.write(body)

    def _json(self, status: int, obj) -> None:
        self._send(status, json.dumps(obj).encode(), "application/json")

    def do_GET(self):  # noqa: N802 -- the base class's name
        """Serve the page, its static files, or ``/api/state``."""
        path = self.path.split("?", 1)[0]
        if path == "/api/state":
            return self._json(200, self.server.viewer.state_json())
        if path == "/favicon.ico":
            return self._send(204, b"", "image/x-icon")
        if path in ("/", "/index.html"):
            path = "/static/index.html"
        file = _static_file(path)
        if file is None:
            return self._json(404, {"error": f"not found: {path}"})
        kind = CONTENT_TYPES.get(file.suffix, "application/octet-stream")
        self._send(200, file.read_bytes(), kind)

    def _foreign(self) -> str | None:
        """Say why a request does not come from this server's own page, or None.

        A page of another site in the user's browser can send requests to a local server
        (cross-site request forgery), and a name that resolves to it can carry another
        site's page to it (DNS rebinding).  So a request whose ``Origin`` is not the page
        of the ``Host`` it was sent to is refused, and, while the server listens on this
        machine only, so is one whose ``Host`` is not a local name.  Requests without an
        ``Origin`` (scripts, curl) pass that test.
        """
        host = self.headers.get("Host") or ""
        name = host.rsplit(":", 1)[0] if host.count(":") == 1 or "]:" in host else host
        if self.server.server_address[0] in LOCAL_NAMES and name not in LOCAL_NAMES:
            return f"Host: {host!r} is not this server (it listens on this machine only)"
        origin = self.headers.get("Origin")
        if origin is not None and origin != f"http://{host}":
            return f"Origin: {origin!r} is not this server's page (http://{host})"
        return None

    def do_POST(self):  # noqa: N802 -- the base class's name
        """Answer an API request; a bad one gets 400 and ``{"error": message}``.

        A request from another site's page is refused with 403 (:meth:`_foreign`).
        """
        path = self.path.split("?", 1)[0]
        route = ROUTES.get(path)
        try:
            size = int(self.headers.get("Content-Length") or 0)
        except ValueError:
            size = -1
        if not 0 <= size <= MAX_BODY:
            self.close_connection = True
            return self._json(400, {"error": f"Content-Length: must be 0..{MAX_BODY} bytes"})
        raw = self.rfile.read(size)
        foreign = self._foreign()
        if foreign is not None:
            return self._json(403, {"error": foreign})
        if route is None:
            return self._json(404, {"error": f"no such request: POST {path}"})
        started = time.perf_counter()
        try:
            payload = json.loads(raw or b"{}")
        except (ValueError, UnicodeDecodeError) as exc:
            return self._json(400, {"error": f"request body: not JSON ({exc})"})
        try:
            out = route(self.server.viewer, payload)
        except RequestError as exc:
            return self._json(400, {"error": str(exc)})
        except Exception as exc:  # noqa: BLE001 -- the server must keep serving
            return self._json(500, {"error": f"internal error: {type(exc).__name__}: {exc}"})
        out["server_ms"] = (time.perf_counter() - started) * 1e3
        self._json(200, out)


def _static_file(path: str) -> Path | None:
    """Find the file of ``/static/...`` inside :data:`STATIC_DIR` (None if not there)."""
    if not path.startswith("/static/"):
        return None
    file = (STATIC_DIR / path[len("/static/") :]).resolve()
    if STATIC_DIR not in file.parents or not file.is_file():
        return None
    return file


@dataclass
class WebViewerHandle:
    """A running web viewer.

    Attributes
    ----------
    url : str
        The page, e.g. ``http://127.0.0.1:8080``.
    port : int
    server : http.server.ThreadingHTTPServer
    app : WebViewer
        The viewer's state; ``app.shown()`` is the scene description drawn.
    """

    url: str
    port: int
    server: ThreadingHTTPServer
    app: WebViewer

    def stop(self) -> None:
        """Stop the server."""
        self.server.shutdown()
        self.server.server_close()

    def wait(self) -> None:
        """Serve until interrupted (Ctrl-C raises ``KeyboardInterrupt``)."""
        while True:
            time.sleep(3600)


class _Server(ThreadingHTTPServer):
    """The HTTP server: one thread per connection; a page that goes away is no error."""

    daemon_threads = True

    def handle_error(self, request, client_address):
        """Ignore a connection closed by the browser; report anything else (the base's)."""
        if isinstance(sys.exc_info()[1], ConnectionError):
            return
        super().handle_error(request, client_address)


def _bind(host: str, port: int) -> ThreadingHTTPServer:
    """Bind a server to ``port``, or to the next free one when it is busy (0: any)."""
    for k in range(1 if port == 0 else PORT_TRIES):
        try:
            server = _Server((host, port + k if port else 0), _Handler)
        except OSError as exc:
            if exc.errno != errno.EADDRINUSE or port + k >= 65535:
                raise
            continue
        return server
    raise OSError(errno.EADDRINUSE, f"ports {port}..{port + PORT_TRIES - 1} are all busy")


def serve_web(
    design: TailDesign | None = None,
    host: str = "127.0.0.1",
    port: int = 8080,
    *,
    designs_dir: str | Path | None = "designs",
    json_path: str | Path = "serpentail_state.json",
) -> WebViewerHandle:
    """Start the web viewer of a tail and return at once (the server runs in a thread).

    Parameters
    ----------
    design : TailDesign, optional
        The tail shown first (default: the paper's tail), at its straight command.
    host : str
        Interface to listen on (default: local only).
    port : int
        Port; 0 picks a free one, and a busy port is replaced by the next free one.
    designs_dir : path, optional
        Folder whose ``*.toml`` files the design menu offers.
    json_path : path
        Default file of the "write JSON" button.

    Returns
    -------
    WebViewerHandle
        ``handle.url`` is the page; ``handle.stop()`` stops the server.
    """
    viewer = WebViewer(design or TailDesign.paper(), designs_dir, json_path)
    server = _bind(host, port)
    server.viewer = viewer
    bound = server.server_address[1]
    name = f"serpentail-view:{bound}"
    threading.Thread(target=server.serve_forever, daemon=True, name=name).start()
    shown_host = "127.0.0.1" if host in ("0.0.0.0", "") else host
    return WebViewerHandle(
        url=f"http://{shown_host}:{bound}", port=bound, server=server, app=viewer
    )
