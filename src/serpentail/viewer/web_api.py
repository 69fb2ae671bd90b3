"""The web client's JSON: scene descriptions, panel HTML and requests, as plain data.

Nothing here serves or imports a browser library: :mod:`serpentail.viewer.web_server`
answers the page's requests with the dictionaries built here.  A scene is sent as lists
of numbers (metres, the base frame of docs/model.md), the panel as HTML written from the
same :class:`~serpentail.viewer.state.SceneDescription` as the viser client's markdown
(the tensions with two decimals, the taut cables, margin, status, solve time).
"""

from __future__ import annotations

import html
import math

import numpy as np

from ..design.tail import TailDesign
from ..model.cables import straight_cable_lengths
from .scene import TENSION_COLORS, tension_colors
from .state import Command, SceneDescription

__all__ = ["RequestError", "command_from_json", "design_json", "panel_html", "scene_json"]


class RequestError(ValueError):
    """A request of the page that cannot be served (answered with HTTP 400 and its message)."""


def _list(array) -> list:
    return np.round(np.asarray(array, dtype=float), 9).tolist()


def scene_json(desc: SceneDescription, design: TailDesign) -> dict:
    """Return what the page draws for ``desc`` (lists of floats, metres, base frame).

    Keys: ``disk_center_m`` (N + 1, 3), ``disk2base`` (N + 1, 3, 3), ``joint_center_m``
    (N, 3), ``link_polyline_m`` (2N + 1, 3), ``cables`` (one ``{"points_m", "taut",
    "tension_N", "rgb"}`` per cable), ``stop_joints`` (subsegment indices), ``com_m``,
    ``force_arrow_m``, ``moment_arrow_m``, ``force_text``, ``moment_text``,
    ``ghost_polyline_m`` (or None), ``tension_scale_N``, ``success``, ``stable``,
    ``planar``, ``nearest_offsets_mm`` (or None), ``command_offsets_mm`` (the command's
    own cable offsets [mm], None if it has no lengths) and ``cli``.
    """
    cables = []
    for c, points in enumerate(desc.cable_polylines_m):
        taut = bool(desc.taut[c])
        rgb = tension_colors(desc.tensions_N[c], desc.tension_scale_N) if taut else None
        cables.append(
            {
                "points_m": _list(points),
                "taut": taut,
                "tension_N": float(desc.tensions_N[c]),
                "rgb": None if rgb is None else [round(float(v)) for v in rgb],
            }
        )
    try:
        offsets = (desc.command.lengths_m(design) - straight_cable_lengths(design)) * 1e3
        command_offsets = [float(v) for v in offsets]
    except (ValueError, FloatingPointError, ArithmeticError):
        command_offsets = None
    ghost = desc.ghost_polyline_m
    return {
        "disk_center_m": _list(desc.disk_center_m),
        "disk2base": _list(desc.disk2base),
        "joint_center_m": _list(desc.joint_center_m),
        "link_polyline_m": _list(desc.link_polyline_m),
        "cables": cables,
        "stop_joints": sorted({int(i) for i, _axis, _r in desc.stop_joints}),
        "com_m": _list(desc.com_m),
        "force_arrow_m": _list(desc.force_arrow_m),
        "moment_arrow_m": _list(desc.moment_arrow_m),
        "force_text": f"F {np.linalg.norm(desc.base_force_N):.3g} N",
        "moment_text": f"M {np.linalg.norm(desc.base_moment_Nm):.3g} N m",
        "ghost_polyline_m": None if ghost is None else _list(ghost),
        "tension_scale_N": float(desc.tension_scale_N),
        "success": bool(desc.success),
        "stable": bool(desc.stable),
        "planar": bool(desc.planar),
        "nearest_offsets_mm": (
            None if desc.nearest_offsets_mm is None else [float(v) for v in desc.nearest_offsets_mm]
        ),
        "command_offsets_mm": command_offsets,
        "cli": desc.cli,
    }


def design_json(design: TailDesign) -> dict:
    """Return the sizes the page needs to build a design's scene and sliders.

    Keys: ``name``, ``n_segments``, ``cable_names``, ``length_m`` (straight length),
    ``disk_radius_m``, ``disk_thickness_m``, ``sphere_radius_m``, ``line_m`` (cable
    radius), ``dash_m``, ``gap_m`` (slack cables) and ``joint_limit_deg``.
    """
    size = max(design.hole_radius_m, design.spring_radius_m)
    return {
        "name": design.name or "tail",
        "n_segments": int(design.n_segments),
        "cable_names": list(design.cable_names),
        "length_m": float((design.disk_to_joint_m + design.joint_to_disk_m) * design.n_subsegments),
        "disk_radius_m": 1.35 * size,
        "disk_thickness_m": 0.12 * size,
        "sphere_radius_m": 0.22 * size,
        "line_m": 0.06 * size,
        "dash_m": 0.7 * size,
        "gap_m": 0.5 * size,
        "joint_limit_deg": math.degrees(design.joint_limit_rad),
    }


def colorbar_json(scale_N: float) -> dict:
    """Return the colour bar: the map's RGB stops (0-255) and its three tick values [N]."""
    return {
        "stops": [[int(v) for v in rgb] for rgb in TENSION_COLORS],
        "ticks": [scale_N * f for f in (0.0, 0.5, 1.0)],
    }


def _md_bold(text: str) -> str:
    """Escape ``text`` for HTML and turn the panel's ``**bold**`` and ```code``` into tags."""
    out = html.escape(text, quote=False)
    parts = out.split("**")
    out = "".join(f"<b>{p}</b>" if k % 2 else p for k, p in enumerate(parts))
    parts = out.split("`")
    return "".join(f"<code>{p}</code>" if k % 2 else p for k, p in enumerate(parts))


def panel_html(markdown: str) -> str:
    """Turn the viser client's panel markdown into HTML (paragraphs and the tensions table).

    The markdown is :meth:`SceneDescription.panel_markdown`'s (or the target mode's),
    so that both clients print the same text.
    """
    blocks, table = [], []
    for line in markdown.splitlines():
        if line.startswith("|"):
            cells = [c.strip() for c in line.strip().strip("|").split("|")]
            if set("".join(cells)) <= set("-"):
                continue
            table.append(cells)
            continue
        if table:
            blocks.append(_table(table))
            table = []
        if line.strip():
            blocks.append(f"<p>{_md_bold(line.strip())}</p>")
    if table:
        blocks.append(_table(table))
    return "\n".join(blocks)


def _table(rows) -> str:
    head = "".join(f"<th>{html.escape(c)}</th>" for c in rows[0])
    body = "".join(
        "<tr>" + "".join(f"<td>{html.escape(c)}</td>" for c in row) + "</tr>" for row in rows[1:]
    )
    return f'<table class="tensions"><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>'


def _numbers(payload: dict, key: str, count: int) -> tuple[float, ...]:
    value = payload.get(key, [0.0] * count)
    if not isinstance(value, list) or len(value) != count:
        raise RequestError(f"{key}: must be a list of {count} numbers, got {value!r}")
    out = []
    for v in value:
        if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v):
            raise RequestError(f"{key}: must be a list of {count} finite numbers, got {value!r}")
        out.append(float(v))
    return tuple(out)


def command_from_json(payload, design: TailDesign) -> Command:
    """Read a command request ``{"mode", "beta_deg", "gamma_deg", "offsets_mm"}``.

    Angles in degrees (one per segment), offsets in mm (one per cable); a missing list
    is zeros.

    Raises
    ------
    RequestError
        Not an object, an unknown mode, a list of the wrong length or a non-number.
    """
    if not isinstance(payload, dict):
        raise RequestError(f"a command must be a JSON object, got {payload!r}")
    mode = payload.get("mode", "bend")
    if mode not in ("bend", "lengths"):
        raise RequestError(f"mode = {mode!r}: must be 'bend' or 'lengths'")
    n, c = design.n_segments, design.n_cables
    return Command(
        beta_deg=_numbers(payload, "beta_deg", n),
        gamma_deg=_numbers(payload, "gamma_deg", n),
        offsets_mm=_numbers(payload, "offsets_mm", c),
        mode=mode,
    )


def target_from_json(payload) -> tuple[str, np.ndarray]:
    """Read a target request ``{"kind": "tip" | "com", "target_m": [x, y, z]}`` [m].

    Raises
    ------
    RequestError
        Not an object, an unknown kind, or not three finite numbers.
    """
    if not isinstance(payload, dict):
        raise RequestError(f"a target must be a JSON object, got {payload!r}")
    kind = payload.get("kind", "tip")
    if kind not in ("tip", "com"):
        raise RequestError(f"kind = {kind!r}: must be 'tip' or 'com'")
    if "target_m" not in payload:
        raise RequestError("target_m: missing (a list of 3 numbers, metres, base frame)")
    return kind, np.array(_numbers(payload, "target_m", 3))
