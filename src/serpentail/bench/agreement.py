"""How far two methods' equilibria are apart, case by case, mirror images recognised.

:func:`agreement` compares the joint angles and tensions of two methods wherever both
succeeded; where the tail is mirror-symmetric (:func:`mirror_cables`) and the other
method found the mirror image of serpentail's equilibrium (an equally correct answer,
docs/model.md, "The statics, as solved": several stable equilibria exist), that case is
listed and its differences after mirroring are reported next to the raw ones.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from ..design.tail import TailDesign
from .cases import Case

__all__ = ["MIRROR_ANGLE_TOL_RAD", "mirror_cables", "agreement", "agreement_row"]

#: Hole angles equal within this modulo a turn are the same hole [rad].
MIRROR_ANGLE_TOL_RAD = 1e-9


def mirror_cables(design: TailDesign) -> np.ndarray | None:
    """Find the cable permutation of the tail's mirror symmetry ``y -> -y``, if any.

    Reflecting the tail in its x-z plane (gravity along -x stays) keeps every beta,
    negates every gamma and moves the cable at hole angle ``theta`` to the one at
    ``-theta`` of the same segment.  When every segment's holes are symmetric, the mirror
    image of an equilibrium is an equilibrium with the same energy, and either is a
    correct answer (docs/model.md, "The statics, as solved": several stable equilibria).

    Parameters
    ----------
    design : TailDesign
        The tail.

    Returns
    -------
    ndarray (C,) of int or None
        ``perm`` with ``T_mirror = T[perm]``; None when the holes are not symmetric.
    """
    perm = []
    start = 0
    two_pi = 2 * math.pi
    for seg in design.segments:
        angles = np.mod(np.asarray(seg.cable_angles_rad), two_pi)
        for a in angles:
            d = np.abs(np.mod(-a, two_pi) - angles)
            d = np.minimum(d, two_pi - d)
            k = int(np.argmin(d))
            if d[k] > MIRROR_ANGLE_TOL_RAD:
                return None
            perm.append(start + k)
        start += len(angles)
    return np.array(perm, dtype=int)


def _differences(a, b) -> tuple[float, float]:
    if a.q is None or b.q is None or np.shape(a.q) != np.shape(b.q):
        return math.nan, math.nan
    angle = float(np.degrees(np.max(np.abs(np.asarray(a.q) - np.asarray(b.q)))))
    tension = float(np.max(np.abs(np.asarray(a.tensions_N) - np.asarray(b.tensions_N))))
    return angle, tension


def _mirror_differences(a, b, perm: np.ndarray) -> tuple[float, float]:
    qm = np.array(b.q, dtype=float)
    qm[1::2] *= -1.0
    angle = float(np.degrees(np.max(np.abs(np.asarray(a.q) - qm))))
    tension = float(np.max(np.abs(np.asarray(a.tensions_N) - np.asarray(b.tensions_N)[perm])))
    return angle, tension


def _excluded(name: str, a, b, labels: tuple[str, str], angle: float, tension: float) -> dict:
    failed = [lab for lab, r in zip(labels, (a, b), strict=True) if not r.success]
    return {
        "case": name,
        "failed": failed,
        "angle_deg": angle if math.isfinite(angle) else None,
        "tension_N": tension if math.isfinite(tension) else None,
    }


def _summary(kept: list, dq: list, dt: list, dq_m: list, dt_m: list) -> dict:
    if not kept:
        return dict.fromkeys(
            (
                "max_angle_deg",
                "max_tension_N",
                "worst_angle_case",
                "worst_tension_case",
                "max_angle_deg_up_to_mirror",
                "max_tension_N_up_to_mirror",
            )
        )
    ia, it = int(np.argmax(dq)), int(np.argmax(dt))
    return {
        "max_angle_deg": dq[ia],
        "max_tension_N": dt[it],
        "worst_angle_case": kept[ia],
        "worst_tension_case": kept[it],
        "max_angle_deg_up_to_mirror": max(dq_m),
        "max_tension_N_up_to_mirror": max(dt_m),
    }


def agreement(
    reference: Sequence,
    other: Sequence,
    names: Sequence[str],
    labels: tuple[str, str],
    designs: Sequence[TailDesign] | None = None,
) -> dict:
    """Largest angle and tension differences between two methods, case by case.

    Parameters
    ----------
    reference, other : sequence of results (S,)
        Anything with ``q`` [rad], ``tensions_N`` [N] and ``success`` (a
        :class:`serpentail.StaticEquilibrium` or a
        :class:`~serpentail.bench.baseline.BaselineResult`).
    names : sequence of str (S,)
        Case names.
    labels : (str, str)
        Names of the two methods (for the excluded cases).
    designs : sequence of TailDesign (S,), optional
        The cases' designs: a case where ``other`` is (much closer to) the mirror image of
        ``reference`` (:func:`mirror_cables`) is then listed in ``mirror_images``.

    Returns
    -------
    dict
        ``compared`` (cases where both succeeded); ``max_angle_deg`` and
        ``max_tension_N`` over them as they are (None when there are none), and the cases
        where they are largest (``worst_angle_case``, ``worst_tension_case``);
        ``mirror_images``: the cases where the two are mirror images, with their
        differences after mirroring, and ``max_angle_deg_up_to_mirror`` /
        ``max_tension_N_up_to_mirror`` with those cases mirrored; ``excluded``: one entry
        per case where either failed, with who failed and the differences anyway (when
        finite).
    """
    if not (len(reference) == len(other) == len(names)):
        raise ValueError("agreement: reference, other and names need the same length")
    if designs is not None and len(designs) != len(names):
        raise ValueError("agreement: need one design per case")
    dq, dt, dq_m, dt_m, kept = [], [], [], [], []
    excluded, mirrored = [], []
    for i, (a, b, name) in enumerate(zip(reference, other, names, strict=True)):
        angle, tension = _differences(a, b)
        if not (a.success and b.success):
            excluded.append(_excluded(name, a, b, labels, angle, tension))
            continue
        dq.append(angle)
        dt.append(tension)
        kept.append(name)
        perm = None if designs is None else mirror_cables(designs[i])
        if perm is not None and angle > 1e-3:
            m_angle, m_tension = _mirror_differences(a, b, perm)
            if m_angle < 0.1 * angle:
                mirrored.append(
                    {
                        "case": name,
                        "angle_deg": angle,
                        "tension_N": tension,
                        "mirrored_angle_deg": m_angle,
                        "mirrored_tension_N": m_tension,
                    }
                )
                angle, tension = m_angle, m_tension
        dq_m.append(angle)
        dt_m.append(tension)
    out: dict = {"compared": len(kept), "excluded": excluded, "mirror_images": mirrored}
    out.update(_summary(kept, dq, dt, dq_m, dt_m))
    return out


def agreement_row(
    label: str,
    on: str,
    reference: Sequence,
    other: Sequence,
    cases: Sequence[Case],
    other_label: str,
) -> dict:
    """Build one row of the report's agreement table: :func:`agreement` on ``cases``.

    Parameters
    ----------
    label : str
        The comparison, e.g. ``"cold vs SLSQP-FD"``.
    on : str
        Which cases, e.g. ``"Section 5"``.
    reference, other : sequence of results (S,)
        serpentail cold's results and the other method's.
    cases : sequence of Case (S,)
        The cases (their names and designs).
    other_label : str
        The other method's name.

    Returns
    -------
    dict
        ``comparison``, ``on`` and the keys of :func:`agreement`.
    """
    row = {"comparison": label, "on": on}
    names = [c.name for c in cases]
    designs = [c.design for c in cases]
    row.update(agreement(reference, other, names, ("serpentail cold", other_label), designs))
    return row
