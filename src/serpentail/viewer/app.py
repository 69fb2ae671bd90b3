"""``serve``: the live viewer's page, its controls and the loop from a control to the scene.

Every control change reads the whole command from the GUI, solves it warm-started from
the last verified equilibrium (:class:`~serpentail.viewer.state.ViewerState`), and sends
the new scene and the new panel text in one batch, so that the page never shows a scene
and a table of two different commands.  viser is imported inside the functions here
(an optional extra: ``pip install 'serpentail[viewer]'``).
"""

from __future__ import annotations

import contextlib
import importlib
import io
import math
import threading
import time
from collections import deque
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..design.tail import TailDesign
from ..errors import SerpentailError
from ..fileio import write_atomic
from ..model.cables import cable_lengths, straight_cable_lengths
from ..model.kinematic_model import uniform_bend
from .scene import TailScene, colorbar_html
from .state import Command, ViewerState, inverse_solver, json_file_name_ok, solve_json_text
from .target import TargetState, point_of

__all__ = ["INSTALL_HINT", "ViewerHandle", "ViewerNotInstalledError", "require_viser", "serve"]

INSTALL_HINT = "pip install 'serpentail[viewer]'"
#: The dropdown entry of the built-in paper design.
PAPER_ENTRY = "paper (built-in)"
#: Slider steps: angles [deg] and cable offsets [mm].
ANGLE_STEP_DEG, OFFSET_STEP_MM = 0.5, 0.1
#: The angle sliders reach this far past the joint limit, so that an infeasible bend can
#: be commanded (and its message seen).
ANGLE_RANGE_FACTOR = 1.2


class ViewerNotInstalledError(SerpentailError, ImportError):
    """The viewer needs viser, which is not installed (``serpentail view`` exits 2)."""

    kind = "usage"


def require_viser():
    """Return the ``viser`` module; raise :class:`ViewerNotInstalledError` if it is missing."""
    try:
        return importlib.import_module("viser")
    except ImportError as exc:
        raise ViewerNotInstalledError(
            f"the viewer needs viser, which is not installed ({exc}); install it with: "
            f"{INSTALL_HINT}"
        ) from None


@dataclass
class ViewerHandle:
    """A running viewer.

    Attributes
    ----------
    url : str
        The page, e.g. ``http://127.0.0.1:8080``.
    port : int
    server : viser.ViserServer
    app : object
        The viewer itself; ``app.state.scene`` is the last
        :class:`~serpentail.viewer.state.SceneDescription` drawn.
    """

    url: str
    port: int
    server: object
    app: object

    def stop(self) -> None:
        """Stop the server."""
        with contextlib.redirect_stdout(io.StringIO()):  # viser prints "Server stopped"
            self.server.stop()

    def wait(self) -> None:
        """Serve until interrupted (Ctrl-C raises ``KeyboardInterrupt``)."""
        while True:
            time.sleep(3600)


def serve(
    design: TailDesign | None = None,
    host: str = "127.0.0.1",
    port: int = 8080,
    *,
    designs_dir: str | Path | None = "designs",
    json_path: str | Path = "serpentail_state.json",
    verbose: bool = False,
) -> ViewerHandle:
    """Start the live viewer of a tail and return at once (the server runs in threads).

    Parameters
    ----------
    design : TailDesign, optional
        The tail shown first (default: the paper's tail), at its straight command.
    host : str
        Interface to listen on (default: local only).
    port : int
        Port; 0 picks a free one, and a busy port is replaced by the next free one.
    designs_dir : path, optional
        Folder whose ``*.toml`` files the design dropdown offers (default: ``designs``
        of the working directory, when it exists).
    json_path : path
        File that the "write JSON" button writes (``serpentail solve --json``'s object).
    verbose : bool
        Let viser print its own banner and log.

    Returns
    -------
    ViewerHandle
        ``handle.url`` is the page; ``handle.stop()`` stops the server.

    Raises
    ------
    ViewerNotInstalledError
        viser is not installed.
    """
    viser = require_viser()
    with contextlib.nullcontext() if verbose else contextlib.redirect_stdout(io.StringIO()):
        server = viser.ViserServer(host=host, port=port, verbose=verbose)  # prints a banner
    # Plain lighting: no environment map (image-based lighting) and no shadow pass, so a
    # frame stays cheap, also in a software-rendered (SwiftShader) browser.
    server.scene.configure_environment_map(hdri=None)
    server.scene.configure_default_lights(enabled=True, cast_shadow=False)
    app = _Viewer(server, design or TailDesign.paper(), designs_dir, Path(json_path))
    bound = server.get_port()
    shown_host = "127.0.0.1" if host in ("0.0.0.0", "") else host
    return ViewerHandle(url=f"http://{shown_host}:{bound}", port=bound, server=server, app=app)


def _design_files(designs_dir) -> dict[str, Path]:
    if designs_dir is None or not Path(designs_dir).is_dir():
        return {}
    return {p.name: p for p in sorted(Path(designs_dir).glob("*.toml"))}


class _Viewer:
    """The GUI and the update loop of one server (internal; see :func:`serve`)."""

    def __init__(self, server, design: TailDesign, designs_dir, json_path: Path) -> None:
        self.server = server
        self.lock = threading.RLock()
        self.quiet = False  # True while the GUI is set from here (no solve per slider)
        self.files = _design_files(designs_dir)
        self.command_folder = None
        self.tail_scene: TailScene | None = None
        self.solve_inverse = inverse_solver()
        self.target_state: TargetState | None = None
        self.gizmo = None
        self._pending = None  # the latest target not yet solved [m]
        self._busy = False
        self._cond = threading.Condition()
        self._worker: threading.Thread | None = None
        #: (start, end) wall-clock times [s since the epoch] of the last refreshes.
        self.timings: deque[tuple[float, float]] = deque(maxlen=1000)
        self._build_design_gui(json_path)
        self._build_result_gui()
        self.load(design)

    # ------------------------------------------------------------------ GUI
    def _build_design_gui(self, json_path: Path) -> None:
        gui = self.server.gui
        self.title = gui.add_markdown("**serpentail** live statics", order=0)
        with gui.add_folder("Design", order=5):
            self.design_choice = gui.add_dropdown(
                "design", [PAPER_ENTRY, *self.files], initial_value=PAPER_ENTRY
            )
            self.design_path = gui.add_text("file", "")
            load_button = gui.add_button("load file")
            self.design_note = gui.add_markdown("")
        self.design_choice.on_update(lambda _: self._load_choice())
        load_button.on_click(lambda _: self._load_path(self.design_path.value))
        with gui.add_folder("Mode", order=3):
            self.mode = gui.add_dropdown(
                "mode",
                ["command", "target"] if self.solve_inverse else ["command"],
                initial_value="command",
                visible=self.solve_inverse is not None,
                hint="target mode: drag a gizmo, the tail follows through solve_inverse",
            )
            self.direct = gui.add_checkbox(
                "cable offsets [mm]", False, hint="command each cable's length offset from straight"
            )
            self.target_kind = gui.add_dropdown(
                "target", ["tip", "COM"], initial_value="tip", visible=False
            )
            self.reset_button = reset = gui.add_button("straight")
        self.mode.on_update(lambda _: self._mode_changed())
        self.target_kind.on_update(lambda _: self._kind_changed())
        self.direct.on_update(lambda _: self._direct_changed())
        reset.on_click(lambda _: self._reset())
        with gui.add_folder("Export", order=6):
            self.json_folder = json_path.parent  # the button writes only here
            self.json_path = gui.add_text("JSON file", json_path.name)
            write = gui.add_button("write JSON (as solve --json)")
            self.json_note = gui.add_markdown("")
        write.on_click(self._write_json)

    def _build_result_gui(self) -> None:
        gui = self.server.gui
        with gui.add_folder("Equilibrium", order=1):
            self.nearest_button = gui.add_button("apply nearest feasible command", visible=False)
            self.panel = gui.add_markdown("solving ...")
            self.legend = gui.add_html(colorbar_html(1.0))
        self.nearest_button.on_click(lambda _: self._apply_nearest())

    def _build_command_gui(self) -> None:
        """Per-segment beta/gamma sliders and per-cable offset sliders of the design."""
        gui, d = self.server.gui, self.design
        if self.command_folder is not None:
            self.command_folder.remove()
        limit = math.degrees(d.joint_limit_rad)
        reach = ANGLE_STEP_DEG * math.ceil(ANGLE_RANGE_FACTOR * limit / ANGLE_STEP_DEG)
        marks = ((-limit, f"{-limit:g}"), (0.0, "0"), (limit, f"{limit:g}"))
        span = _offset_span_mm(d)
        self.command_folder = gui.add_folder("Command", order=2)
        with self.command_folder:
            self.beta, self.gamma = [], []
            for j in range(d.n_segments):
                for name, sliders in (("β", self.beta), ("γ", self.gamma)):
                    s = gui.add_slider(
                        f"{name}{j + 1} [deg]", -reach, reach, ANGLE_STEP_DEG, 0.0, marks=marks
                    )
                    s.on_update(lambda _: self.refresh())
                    sliders.append(s)
            self.offsets = []
            for name in d.cable_names:
                s = gui.add_slider(
                    f"cable {name} [mm]", -span, span, OFFSET_STEP_MM, 0.0, visible=False
                )
                s.on_update(lambda _: self.refresh())
                self.offsets.append(s)

    # ------------------------------------------------------------------ design
    def load(self, design: TailDesign) -> None:
        """Show ``design`` at its straight command (a new scene and new sliders)."""
        with self.lock:
            if self.target_state is not None:  # the scene reset removes the gizmo
                self._leave_target(redraw=False)
                self.mode.value = "command"
            self.design = design
            self.state = ViewerState(design)
            self.server.scene.reset()
            self.tail_scene = TailScene(self.server, design)
            length = self.tail_scene.length_m
            cam = self.server.initial_camera
            cam.position = (0.15 * length, -1.05 * length, 0.42 * length)
            cam.look_at = (-0.1 * length, 0.0, 0.42 * length)
            cam.up = (1.0, 0.0, 0.0)
            self.quiet = True
            try:
                self._build_command_gui()
                self.direct.value = False
            finally:
                self.quiet = False
            self.title.content = f"**serpentail** · {design.name or 'tail'}"
            self.last_command = None
            self.refresh()

    def _load_choice(self) -> None:
        choice = self.design_choice.value
        if choice == PAPER_ENTRY:
            self.load(TailDesign.paper())
        else:
            self._load_path(self.files[choice])

    def _load_path(self, path) -> None:
        if not str(path).strip():
            self.design_note.content = "type the path of a design TOML file"
            return
        try:
            design = TailDesign.from_toml(str(path).strip())
        except (SerpentailError, OSError) as exc:
            self.design_note.content = "**not loaded:** " + " ".join(str(exc).splitlines())
            return
        self.design_note.content = f"loaded `{path}`"
        self.load(design)

    # ------------------------------------------------------------------ commands
    def command(self) -> Command:
        """Read the command the GUI shows now."""
        return Command(
            beta_deg=tuple(float(s.value) for s in self.beta),
            gamma_deg=tuple(float(s.value) for s in self.gamma),
            offsets_mm=tuple(float(s.value) for s in self.offsets),
            mode="lengths" if self.direct.value else "bend",
        )

    def refresh(self) -> None:
        """Solve the GUI's command (unless it is the one shown) and redraw scene and panel."""
        if self.quiet:
            return
        with self.lock:
            command = self.command()
            if command == self.last_command:
                return
            started = time.time()
            self.last_command = command
            desc = self.state.update(command)
            with self.server.atomic():
                self.tail_scene.draw(desc)
                self.panel.content = desc.panel_markdown()
                self.legend.content = colorbar_html(desc.tension_scale_N)
                self.nearest_button.visible = desc.nearest_offsets_mm is not None
            self.server.flush()
            self.timings.append((started, time.time()))

    def _set_quietly(self, pairs) -> None:
        """Set GUI values without a solve per value, then solve once."""
        self.quiet = True
        try:
            for handle, value in pairs:
                handle.value = value
        finally:
            self.quiet = False
        self.refresh()

    def _show_direct(self, direct: bool) -> None:
        for s in self.beta + self.gamma:
            s.visible = not direct
        for s in self.offsets:
            s.visible = direct

    def _direct_changed(self) -> None:
        """Switch between bend sliders and offset sliders, keeping the current command."""
        if self.quiet:
            return
        with self.lock:
            direct = bool(self.direct.value)
            pairs = []
            if direct:  # start from the bend's own lengths
                d = self.design
                q = uniform_bend(d, [s.value for s in self.beta], [s.value for s in self.gamma])
                off = (cable_lengths(d, q) - straight_cable_lengths(d)) * 1e3
                pairs = [(s, _snap(v, s)) for s, v in zip(self.offsets, off, strict=True)]
            self._show_direct(direct)
            self._set_quietly(pairs)

    def _reset(self) -> None:
        with self.lock:
            self._set_quietly([(s, 0.0) for s in self.beta + self.gamma + self.offsets])

    def _apply_nearest(self) -> None:
        """Command the nearest feasible command (cable offsets) of an infeasible one."""
        with self.lock:
            desc = self.state.scene
            if desc is None or desc.nearest_offsets_mm is None:
                return
            pairs = [(self.direct, True)]
            pairs += [
                (s, _snap(v, s, up=True))
                for s, v in zip(self.offsets, desc.nearest_offsets_mm, strict=True)
            ]
            self._show_direct(True)
            self._set_quietly(pairs)

    # ------------------------------------------------------------------ target mode
    def _mode_changed(self) -> None:
        """Enter or leave target mode (docs/viewer.md, "Target mode")."""
        with self.lock:
            target = self.mode.value == "target"
            if target and self.target_state is None:
                self._enter_target()
            elif not target and self.target_state is not None:
                self._leave_target()

    def _kind(self) -> str:
        return "com" if self.target_kind.value == "COM" else "tip"

    def _enter_target(self) -> None:
        """Put the gizmo at the tip (or COM) shown, and solve for it."""
        scene = self.state.scene
        self.command_folder.visible = False
        self.direct.visible = self.reset_button.visible = self.nearest_button.visible = False
        self.target_kind.visible = True
        kind = self._kind()
        self.target_state = TargetState(
            self.design, kind, initial=self.state.last, solve=self.solve_inverse
        )
        start = point_of(scene, kind)
        self.gizmo = self.server.scene.add_transform_controls(
            "/target_gizmo",
            scale=0.25 * self.tail_scene.length_m,
            disable_rotations=True,
            position=tuple(start),
        )
        self.gizmo.on_update(lambda event: self.submit_target(event.target.position))
        self.tail_scene.draw_target(start, None)
        self.panel.content = "**target mode**: solving ..."
        self.submit_target(start)

    def _leave_target(self, redraw: bool = True) -> None:
        with self._cond:
            self._pending = None
        self.target_state = None
        if self.gizmo is not None and redraw:
            self.gizmo.remove()
        self.gizmo = None
        self.target_kind.visible = False
        self.direct.visible = self.reset_button.visible = True
        if redraw:
            self.tail_scene.draw_target(None, None)
            self.command_folder.visible = True
            self.last_command = None
            self.refresh()

    def _kind_changed(self) -> None:
        """Tip <-> COM: the gizmo moves to that point of the tail shown."""
        with self.lock:
            if self.target_state is None:
                return
            old = self.target_state
            kind = self._kind()
            scene = old.description.scene if old.description is not None else self.state.scene
            self.target_state = TargetState(
                self.design, kind, initial=old.last, solve=self.solve_inverse
            )
            self.set_target(point_of(scene, kind))

    def set_target(self, position_m) -> None:
        """Move the gizmo to ``position_m`` ``(3,)`` [m] and solve for it (as a drag does)."""
        if self.gizmo is not None:
            self.gizmo.position = tuple(float(v) for v in position_m)
        self.submit_target(position_m)

    def submit_target(self, position_m) -> None:
        """Queue ``position_m`` for the solver thread, replacing any target not yet solved."""
        with self._cond:
            self._pending = np.array(position_m, dtype=float)
            self._cond.notify_all()
            if self._worker is None:
                self._worker = threading.Thread(target=self._solve_targets, daemon=True)
                self._worker.start()

    def wait_idle(self, timeout_s: float = 600.0) -> bool:
        """Wait until every submitted target is solved and drawn; False on timeout."""
        with self._cond:
            return self._cond.wait_for(
                lambda: self._pending is None and not self._busy, timeout=timeout_s
            )

    def _solve_targets(self) -> None:
        """Run the solver thread: solve the latest target only, draw it, repeat."""
        while True:
            with self._cond:
                self._busy = False
                self._cond.notify_all()
                self._cond.wait_for(lambda: self._pending is not None)
                target, self._pending = self._pending, None
                self._busy = True
            with self.lock:
                state = self.target_state
                if state is None:
                    continue
                started = time.time()
                try:
                    desc = state.update(target)
                    with self.server.atomic():
                        self.tail_scene.draw(desc.scene)
                        self.tail_scene.draw_target(desc.target_m, desc.nearest_m)
                        self.panel.content = desc.panel_markdown()
                        self.legend.content = colorbar_html(desc.scene.tension_scale_N)
                    self.server.flush()
                except Exception as exc:  # noqa: BLE001 -- the server must keep serving
                    self.panel.content = f"**target mode failed**: {type(exc).__name__}: {exc}"
                self.timings.append((started, time.time()))

    def _shown(self):
        """Return the scene description drawn now (target mode's or command mode's)."""
        if self.target_state is not None and self.target_state.description is not None:
            return self.target_state.description.scene
        return self.state.scene

    def _write_json(self, event) -> None:
        with self.lock:
            desc = self._shown()
            eq = desc.equilibrium if desc is not None else None
            if eq is None:
                self.json_note.content = "no result to write: " + (desc.message if desc else "")
                return
            text = solve_json_text(eq) + "\n"
            name = self.json_path.value.strip() or "serpentail_state.json"
            if not json_file_name_ok(name):
                self.json_note.content = (
                    f"**not written:** {name}: give a file name ending in .json (no "
                    f"folders); it is written in `{self.json_folder.resolve()}`"
                )
                return
            path = self.json_folder / name
            try:
                write_atomic(path, text)
            except OSError as exc:
                self.json_note.content = f"**not written:** {exc}"
                return
            self.json_note.content = f"wrote `{path}` (`serpentail solve --json {desc.cli}`)"
        client = getattr(event, "client", None)
        if client is not None:
            client.send_file_download(path.name, text.encode())


def _snap(value: float, slider, up: bool = False) -> float:
    """``value`` on the slider's grid and range (rounded up when ``up``)."""
    step = float(slider.step)
    k = math.ceil(value / step - 1e-9) if up else round(value / step)
    return float(np.clip(k * step, slider.min, slider.max))


def _offset_span_mm(design: TailDesign) -> float:
    """Range of the offset sliders [mm]: the largest length change of a bend at the limit."""
    limit = design.joint_limit_rad
    n = design.n_segments
    worst = 0.0
    straight = straight_cable_lengths(design)
    for j in range(n):
        for beta, gamma in ((limit, 0.0), (0.0, limit), (-limit, 0.0), (0.0, -limit)):
            b, g = np.zeros(n), np.zeros(n)
            b[j], g[j] = beta, gamma
            q = uniform_bend(design, np.degrees(b), np.degrees(g))
            worst = max(worst, float(np.max(np.abs(cable_lengths(design, q) - straight))))
    return OFFSET_STEP_MM * math.ceil(1.25 * worst * 1e3 / OFFSET_STEP_MM)
