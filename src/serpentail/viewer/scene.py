"""Draw a :class:`~serpentail.viewer.state.SceneDescription` with viser.

Metres in the scene, the base frame of docs/model.md (z along the straight tail, x up).
Cables are coloured by tension on the map of :data:`TENSION_COLORS` (legend:
:func:`colorbar_html`); slack cables are grey and dashed, drawn as short segments since
viser has no dashed lines.  viser is never imported here: the server is passed in.
"""

from __future__ import annotations

import math

import numpy as np

from ..design.tail import TailDesign
from .state import SceneDescription

__all__ = ["TENSION_COLORS", "TailScene", "colorbar_html", "dashes", "tension_colors"]

#: The tension colour map (viridis, sampled at 0, 1/8, ..., 1), RGB 0-255.
TENSION_COLORS = np.array(
    [
        (68, 1, 84),
        (71, 44, 122),
        (59, 81, 139),
        (44, 113, 142),
        (33, 144, 141),
        (39, 173, 129),
        (92, 200, 99),
        (170, 220, 50),
        (253, 231, 37),
    ],
    dtype=float,
)
SLACK_COLOR = (150, 150, 150)
GHOST_COLOR = (185, 200, 225)
LINK_COLOR = (60, 60, 60)
DISK_COLOR = (200, 205, 215)
JOINT_COLOR = (120, 120, 120)
STOP_COLOR = (230, 30, 30)
COM_COLOR = (255, 140, 0)
FORCE_COLOR = (220, 40, 40)
MOMENT_COLOR = (40, 90, 220)
TARGET_COLOR = (20, 170, 80)
NEAREST_COLOR = (200, 30, 200)
#: Dash and gap of a slack cable, as fractions of the hole radius.
DASH_FRACTION, GAP_FRACTION = 0.35, 0.25


def tension_colors(tensions_N: np.ndarray, scale_N: float) -> np.ndarray:
    """RGB (0-255) of every tension on the map, 0 .. ``scale_N`` [N] -> ``(..., 3)``."""
    x = np.clip(np.asarray(tensions_N, dtype=float) / scale_N, 0.0, 1.0)
    pos = x * (len(TENSION_COLORS) - 1)
    lo = np.minimum(np.floor(pos).astype(int), len(TENSION_COLORS) - 2)
    w = (pos - lo)[..., None]
    return (1 - w) * TENSION_COLORS[lo] + w * TENSION_COLORS[lo + 1]


def colorbar_html(scale_N: float) -> str:
    """Build the colour bar legend of the tensions (HTML for the GUI panel)."""
    stops = ", ".join(
        f"rgb({r:.0f},{g:.0f},{b:.0f}) {100 * k / (len(TENSION_COLORS) - 1):.1f}%"
        for k, (r, g, b) in enumerate(TENSION_COLORS)
    )
    ticks = "".join(
        f'<span style="position:absolute;left:{100 * f:.0f}%;'
        f'transform:translateX(-{100 * f:.0f}%)">{scale_N * f:g}</span>'
        for f in (0.0, 0.5, 1.0)
    )
    return (
        '<div style="font-size:0.8em;padding:0 0.5em">'
        "<div>cable tension [N]</div>"
        f'<div style="height:12px;border-radius:3px;background:linear-gradient(to right, {stops})">'
        "</div>"
        f'<div style="position:relative;height:1.3em">{ticks}</div>'
        '<div style="color:#777">slack cables: grey, dashed &nbsp;·&nbsp; ghost: kinematic '
        "uniform bend &nbsp;·&nbsp; red joints: on a stop</div></div>"
    )


def dashes(points_m: np.ndarray, dash_m: float, gap_m: float) -> np.ndarray:
    """Cut a polyline ``(K, 3)`` into dashes ``(S, 2, 3)``, each piece on its own."""
    out = []
    for p, q in zip(points_m[:-1], points_m[1:], strict=True):
        length = float(np.linalg.norm(q - p))
        if length <= 0.0:
            continue
        u = (q - p) / length
        starts = np.arange(0.0, length, dash_m + gap_m)
        ends = np.minimum(starts + dash_m, length)
        out.append(np.stack([p + starts[:, None] * u, p + ends[:, None] * u], axis=1))
    return np.concatenate(out) if out else np.zeros((0, 2, 3))


def polyline_segments(points_m: np.ndarray) -> np.ndarray:
    """Split a polyline ``(K, 3)`` into consecutive segments ``(K - 1, 2, 3)``."""
    return np.stack([points_m[:-1], points_m[1:]], axis=1)


def disk_mesh(radius_m: float, thickness_m: float, n: int = 32):
    """Vertices and faces of a closed disk (cylinder) along local z, centred at 0."""
    t = np.linspace(0.0, 2 * math.pi, n, endpoint=False)
    ring = np.stack([radius_m * np.cos(t), radius_m * np.sin(t), np.zeros(n)], axis=1)
    half = np.array([0.0, 0.0, thickness_m / 2])
    verts = np.vstack([ring - half, ring + half, [-half, half]])
    k = np.arange(n)
    k1 = (k + 1) % n
    bottom, top = 2 * n, 2 * n + 1
    faces = np.concatenate(
        [
            np.stack([k, k1, n + k1], 1),
            np.stack([k, n + k1, n + k], 1),
            np.stack([np.full(n, bottom), k1, k], 1),
            np.stack([np.full(n, top), n + k, n + k1], 1),
        ]
    )
    return verts.astype(np.float32), faces.astype(np.uint32)


def wxyz_from_matrix(rot: np.ndarray) -> np.ndarray:
    """Convert rotation matrices ``(..., 3, 3)`` to unit quaternions ``(..., 4)`` (w, x, y, z)."""
    import viser.transforms as tf

    return np.asarray(tf.SO3.from_matrix(rot).wxyz, dtype=float)


class TailScene:
    """The 3-D scene of one design in a viser server; :meth:`draw` updates it.

    Parameters
    ----------
    server : viser.ViserServer
    design : TailDesign
    """

    def __init__(self, server, design: TailDesign) -> None:
        self.server = server
        self.design = design
        size = max(design.hole_radius_m, design.spring_radius_m)
        self.disk_radius_m = 1.35 * size
        self.line_m = 0.06 * size  # cable thickness
        self.length_m = (design.disk_to_joint_m + design.joint_to_disk_m) * design.n_subsegments
        self.dash_m = DASH_FRACTION * size * 2
        self.gap_m = GAP_FRACTION * size * 2
        self._disk = disk_mesh(self.disk_radius_m, 0.12 * size)
        self._sphere = _icosphere(0.22 * size)
        self.nodes: dict[str, object] = {}
        self._static()

    def _static(self) -> None:
        scene = self.server.scene
        scene.set_up_direction("+x")
        length = self.length_m
        scene.add_grid(
            "/ground",
            width=1.6 * length,
            height=1.6 * length,
            plane="yz",
            cell_size=length / 10,
            section_size=length / 2,
            position=(-0.9 * length, 0.0, 0.5 * length),
            shadow_opacity=0.0,
        )
        r = 1.3 * self.disk_radius_m
        scene.add_box(
            "/mount",
            dimensions=(2 * r, 2 * r, 0.3 * r),
            color=(150, 150, 165),
            opacity=0.6,
            cast_shadow=False,
            receive_shadow=False,
            position=(0.0, 0.0, -0.2 * r),
        )

    def draw(self, desc: SceneDescription) -> None:
        """Update every node to ``desc`` (one batch of messages).

        The nodes are created on the first call; later calls only send the properties
        that change (points, poses, colours), which the browser applies without building
        new objects.
        """
        with self.server.atomic():
            self._draw_body(desc)
            self._draw_cables(desc)
            self._draw_loads(desc)
            ghost = desc.ghost_polyline_m
            points = polyline_segments(ghost) if ghost is not None else np.zeros((1, 2, 3))
            self._lines("/ghost", points, GHOST_COLOR, 2.0 * self.line_m, ghost is not None)
        self.server.flush()

    def draw_target(self, target_m=None, nearest_m=None) -> None:
        """Show the target point and, for an unreachable one, the nearest point found.

        Parameters
        ----------
        target_m, nearest_m : array_like, shape (3,), or None
            [m]; None hides the marker (the nearest point's line and label with it).
        """
        scene = self.server.scene
        sv, sf = self._sphere
        with self.server.atomic():
            for name, point, color, text in (
                ("target", target_m, TARGET_COLOR, "target"),
                ("nearest", nearest_m, NEAREST_COLOR, "nearest"),
            ):
                visible = point is not None
                pos = tuple(float(v) for v in (point if visible else np.zeros(3)))
                node = f"/markers/{name}"
                self._node(
                    node,
                    lambda node=node, pos=pos, color=color, visible=visible: scene.add_mesh_simple(
                        node,
                        sv * 1.4,
                        sf,
                        color=color,
                        position=pos,
                        visible=visible,
                        cast_shadow=False,
                    ),
                    position=pos,
                    visible=visible,
                )
                label = f"{node}/label"
                self._node(
                    label,
                    lambda label=label, text=text, visible=visible: scene.add_label(
                        label, text, font_screen_scale=0.7, visible=visible
                    ),
                    visible=visible,
                )
            both = target_m is not None and nearest_m is not None
            gap = np.array([[target_m, nearest_m]]) if both else np.zeros((1, 2, 3))
            self._lines("/markers/gap", gap, NEAREST_COLOR, self.line_m, both)
        self.server.flush()

    def _node(self, name: str, create, **props):
        """Create node ``name`` with ``create()`` the first time, else assign ``props``."""
        handle = self.nodes.get(name)
        if handle is None:
            self.nodes[name] = create()
        else:
            for key, value in props.items():
                setattr(handle, key, value)

    def _lines(self, name: str, segments, color, thickness: float, visible: bool = True):
        segments = np.asarray(segments, dtype=np.float32)
        colors = np.broadcast_to(np.asarray(color, dtype=np.uint8), segments.shape).copy()
        self._node(
            name,
            lambda: self.server.scene.add_line_segments(
                name, segments, colors, thickness=thickness, visible=visible
            ),
            points=segments,
            colors=colors,
            visible=visible,
        )

    def _batch(self, name: str, mesh, positions, wxyzs, colors, opacity=None) -> None:
        verts, faces = mesh
        positions = np.asarray(positions, dtype=np.float32)
        wxyzs = np.asarray(wxyzs, dtype=np.float32)
        colors = np.asarray(colors, dtype=np.uint8)
        self._node(
            name,
            lambda: self.server.scene.add_batched_meshes_simple(
                name,
                verts,
                faces,
                batched_wxyzs=wxyzs,
                batched_positions=positions,
                batched_colors=colors,
                opacity=opacity,
                lod="off",
                cast_shadow=False,
                receive_shadow=False,
            ),
            batched_positions=positions,
            batched_wxyzs=wxyzs,
            batched_colors=colors,
        )

    def _draw_body(self, desc: SceneDescription) -> None:
        colors = np.tile(np.array(DISK_COLOR, dtype=np.uint8), (len(desc.disk_center_m), 1))
        colors[0] = (110, 110, 120)
        self._batch(
            "/tail/disks",
            self._disk,
            desc.disk_center_m,
            wxyz_from_matrix(desc.disk2base),
            colors,
        )
        links = polyline_segments(desc.link_polyline_m)
        self._lines("/tail/links", links, LINK_COLOR, 2.5 * self.line_m)
        n = len(desc.joint_center_m)
        joint_colors = np.tile(np.array(JOINT_COLOR, dtype=np.uint8), (n, 1))
        for i, _axis, _reaction in desc.stop_joints:
            joint_colors[i] = STOP_COLOR
        identity = np.tile([1.0, 0.0, 0.0, 0.0], (n, 1))
        self._batch("/tail/joints", self._sphere, desc.joint_center_m, identity, joint_colors)

    def _draw_cables(self, desc: SceneDescription) -> None:
        """Draw every cable in one line node (one draw call for all of them).

        Taut cables are solid in their tension's colour, slack ones grey dashes; both
        have the same thickness, so a single node holds them.
        """
        segments, colors = [], []
        for c, points in enumerate(desc.cable_polylines_m):
            if desc.taut[c]:
                seg = polyline_segments(points)
                color = tension_colors(desc.tensions_N[c], desc.tension_scale_N)
            else:
                seg = dashes(points, self.dash_m, self.gap_m)
                color = np.asarray(SLACK_COLOR, dtype=float)
            segments.append(seg)
            colors.append(np.broadcast_to(color, seg.shape))
        points = np.concatenate(segments) if segments else np.zeros((0, 2, 3))
        visible = len(points) > 0
        if visible:
            color = np.concatenate(colors)
        else:  # viser needs one segment: drawn hidden
            points, color = np.zeros((1, 2, 3)), SLACK_COLOR
        self._lines("/tail/cables", points, color, self.line_m, visible)

    def _draw_loads(self, desc: SceneDescription) -> None:
        scene = self.server.scene
        sv, sf = self._sphere
        com = tuple(float(v) for v in desc.com_m)
        self._node(
            "/tail/com",
            lambda: scene.add_mesh_simple(
                "/tail/com", sv * 1.6, sf, color=COM_COLOR, position=com, cast_shadow=False
            ),
            position=com,
        )
        self._node(
            "/tail/com/label",
            lambda: scene.add_label("/tail/com/label", "COM", font_screen_scale=0.7),
        )
        shaft = 0.3 * self.disk_radius_m
        force = f"F {np.linalg.norm(desc.base_force_N):.3g} N"
        moment = f"M {np.linalg.norm(desc.base_moment_Nm):.3g} N m"
        for name, vec, color, text in (
            ("force", desc.force_arrow_m, FORCE_COLOR, force),
            ("moment", desc.moment_arrow_m, MOMENT_COLOR, moment),
        ):
            tip = np.asarray(vec, dtype=float)
            length = float(np.linalg.norm(tip))
            visible = length > 1e-9
            points = np.array([[np.zeros(3), tip if visible else np.array([0.0, 0.0, 1e-6])]])
            points = points.astype(np.float32)
            head = min(3 * shaft, 0.4 * length) if visible else shaft
            colors = np.array([color], dtype=np.uint8)
            self._node(
                f"/loads/{name}",
                lambda points=points, colors=colors, head=head, visible=visible, name=name: (
                    scene.add_arrows(
                        f"/loads/{name}",
                        points,
                        colors,
                        shaft_radius=shaft / 2,
                        head_radius=shaft * 1.2,
                        head_length=head,
                        visible=visible,
                    )
                ),
                points=points,
                head_length=head,
                visible=visible,
            )
            position = tuple(float(v) for v in tip)
            self._node(
                f"/loads/{name}_label",
                lambda text=text, position=position, visible=visible, name=name: scene.add_label(
                    f"/loads/{name}_label",
                    text,
                    position=position,
                    font_screen_scale=0.7,
                    visible=visible,
                ),
                text=text,
                position=position,
                visible=visible,
            )


def _icosphere(radius_m: float):
    """Vertices and faces of an icosahedron (a small sphere for joints and the COM)."""
    p = (1 + math.sqrt(5)) / 2
    v = np.array(
        [
            (-1, p, 0), (1, p, 0), (-1, -p, 0), (1, -p, 0),
            (0, -1, p), (0, 1, p), (0, -1, -p), (0, 1, -p),
            (p, 0, -1), (p, 0, 1), (-p, 0, -1), (-p, 0, 1),
        ],
        dtype=float,
    )  # fmt: skip
    v *= radius_m / np.linalg.norm(v[0])
    f = np.array(
        [
            (0, 11, 5), (0, 5, 1), (0, 1, 7), (0, 7, 10), (0, 10, 11),
            (1, 5, 9), (5, 11, 4), (11, 10, 2), (10, 7, 6), (7, 1, 8),
            (3, 9, 4), (3, 4, 2), (3, 2, 6), (3, 6, 8), (3, 8, 9),
            (4, 9, 5), (2, 4, 11), (6, 2, 10), (8, 6, 7), (9, 8, 1),
        ]
    )  # fmt: skip
    return v.astype(np.float32), f.astype(np.uint32)
