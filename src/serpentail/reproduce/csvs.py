"""The numbers behind the figures of :mod:`serpentail.reproduce`, as CSV rows.

Configuration CSVs have one row per body (base plate, joint center i, disk i, in chain
order) per configuration (``kinematic`` or ``static``) per step, with the coordinates in
mm of the point and of the two ends of the line that stands for a disk.  Tension CSVs
have one row per step with the tensions of both methods and the checks.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from ..plotting import side_view

if TYPE_CHECKING:
    from ..sweep import SweepResult

__all__ = ["configuration_rows", "tension_rows"]


def _edge_columns(edges_mm: np.ndarray | None) -> dict:
    out = {}
    for end, label in enumerate("ab"):
        for axis, name in enumerate("xyz"):
            out[f"disk_edge_{label}_{name}_mm"] = "" if edges_mm is None else edges_mm[end, axis]
    return out


def configuration_rows(study: str, result: SweepResult) -> list[dict]:
    """List the plotted points of every step of a sweep: one row per body per configuration.

    Parameters
    ----------
    study : str
        Study name written in every row.
    result : SweepResult

    Returns
    -------
    list of dict
        Keys ``study, parameter, value, unit, configuration, body, index, x_mm, y_mm,
        z_mm`` and the ends of a disk's line ``disk_edge_{a,b}_{x,y,z}_mm`` (empty for
        joint centers).  Bodies run in chain order: ``base_plate`` (index 0),
        ``joint_center`` 1, ``disk`` 1, ...; ``configuration`` is ``kinematic`` (the
        uniform-bend model) or ``static`` (the exact statics).
    """
    rows = []
    for k, eq in enumerate(result.results):
        configs = [("static", eq.q)]
        if result.kinematic_q is not None:
            configs.insert(0, ("kinematic", result.kinematic_q[k]))
        for config, q in configs:
            view = side_view(eq.design, q)
            head = {
                "study": study,
                "parameter": result.parameter_name,
                "value": float(result.values[k]),
                "unit": result.parameter_unit,
                "configuration": config,
            }
            bodies = [("base_plate", 0, view.disk_center_m[0], view.disk_edge_m[0])]
            for i in range(view.joint_center_m.shape[0]):
                bodies.append(("joint_center", i + 1, view.joint_center_m[i], None))
                bodies.append(("disk", i + 1, view.disk_center_m[i + 1], view.disk_edge_m[i + 1]))
            for body, index, point, edges in bodies:
                row = dict(head, body=body, index=index)
                row.update({f"{a}_mm": float(v * 1e3) for a, v in zip("xyz", point, strict=True)})
                row.update(_edge_columns(None if edges is None else edges * 1e3))
                rows.append(row)
    return rows


def _value_column(result: SweepResult) -> str:
    unit = result.parameter_unit
    return f"{result.parameter_name}_{unit}" if unit else result.parameter_name


def tension_rows(
    exact: SweepResult, paper: SweepResult | None, cables: Sequence[str]
) -> list[dict]:
    """List the plotted numbers of a tension figure: one row per step, both methods."""
    rows = []
    for k in range(len(exact)):
        row = {_value_column(exact): float(exact.values[k])}
        for name in cables:
            row[f"exact_T_{name}_N"] = float(exact.tension(name)[k])
        row["exact_success"] = bool(exact.success[k])
        row["exact_stable"] = bool(exact.stable[k])
        row["exact_planar"] = bool(exact.planar[k])
        row["exact_max_abs_gamma_deg"] = float(np.max(np.abs(exact.gamma_deg[k])))
        if paper is not None:
            for name in cables:
                row[f"paper_T_{name}_N"] = float(paper.tension(name)[k])
            row["paper_is_equilibrium"] = bool(paper.success[k])
            row["paper_max_abs_gamma_deg"] = float(np.max(np.abs(paper.gamma_deg[k])))
        rows.append(row)
    return rows
