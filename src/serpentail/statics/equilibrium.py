"""Result types of the statics: tolerances, residuals and the equilibrium itself."""

from __future__ import annotations

from dataclasses import dataclass, field, fields
from typing import TYPE_CHECKING

import numpy as np

from ..design.tail import TailDesign
from ..model.kinematics import JointAngles

if TYPE_CHECKING:  # pragma: no cover
    from .feasibility import Infeasibility

__all__ = [
    "PRINT_ZERO_TOL",
    "STATUSES",
    "Residuals",
    "StaticEquilibrium",
    "Tolerances",
    "printed",
]

#: Every ``StaticEquilibrium.status``: ``"ok"`` exactly when ``success``; the others name
#: the kind of failure (and the error that :func:`serpentail.require_success` raises).
STATUSES = ("ok", "infeasible", "not_converged", "singular", "unstable")
#: In text output, a value whose magnitude in SI units (N, N m, m, rad, J) is below this
#: is printed as 0 (docs/model.md, "Numerical thresholds").  Round-off of the force and
#: moment sums (~1e-14 N on the paper's tail) differs between CPUs; this is far above it
#: and far below anything the solver resolves (residuals of 1e-8 N m, 1e-10 m).  JSON
#: keeps the full values.
PRINT_ZERO_TOL = 1e-9


def printed(value_si: float) -> float:
    """Return ``value_si``, or 0.0 when its magnitude is below :data:`PRINT_ZERO_TOL`.

    For text output only: ``-1.4e-14`` N (round-off) prints as ``0``, the same on every
    machine.  Non-finite values are returned as they are.

    Examples
    --------
    >>> printed(-1.421e-14), printed(2.5e-3)
    (0.0, 0.0025)
    """
    v = float(value_si)
    return 0.0 if abs(v) < PRINT_ZERO_TOL else v


@dataclass(frozen=True)
class Tolerances:
    """Acceptance thresholds for a returned equilibrium (SI units).

    Attributes
    ----------
    equilibrium_Nm : float
        Largest allowed joint moment residual of Eq. (10) [N m].
    length_m : float
        Largest allowed length error of a taut cable, and slack violation [m].
    multiplier : float
        Largest allowed negative tension [N] or stop reaction [N m].
    limit_rad : float
        Largest allowed excursion past a joint stop [rad].
    strong_multiplier : float
        A constraint whose multiplier exceeds this is "strongly active" in the stability
        test [N or N m].
    stability : float
        The reduced-Hessian margin must exceed this for "stable" [N m/rad^2].
    """

    equilibrium_Nm: float = 1e-8
    length_m: float = 1e-10
    multiplier: float = 1e-8
    limit_rad: float = 1e-10
    strong_multiplier: float = 1e-8
    stability: float = 1e-9

    def kernel_array(self) -> np.ndarray:
        """Return the six thresholds in the order the warm kernels take them, shape (6,).

        ``equilibrium_Nm, length_m, multiplier, limit_rad, strong_multiplier, stability``
        (:func:`serpentail.kernels.sweep.warm_step_kernel`, ``warm_sweep_kernel``).
        """
        return np.array(
            [
                self.equilibrium_Nm,
                self.length_m,
                self.multiplier,
                self.limit_rad,
                self.strong_multiplier,
                self.stability,
            ]
        )


@dataclass(frozen=True)
class Residuals:
    """How well a solution satisfies its own conditions (all >= 0; 0 is exact).

    Attributes
    ----------
    equilibrium_Nm : float
        max over joints of |axis moment of Eq. (10) + stop reaction| [N m], computed
        with the tip-to-base force recursion.
    length_error_m : float
        max |L - L_cmd| over taut cables [m].
    slack_violation_m : float
        max(0, L - L_cmd) over slack cables [m].
    negative_tension_N : float
        max(0, -min T) [N].
    negative_stop_reaction_Nm : float
        max(0, -min reaction) over joints on a stop [N m].
    limit_violation_rad : float
        max(0, |q| - limit) [rad].
    """

    equilibrium_Nm: float
    length_error_m: float
    slack_violation_m: float
    negative_tension_N: float
    negative_stop_reaction_Nm: float
    limit_violation_rad: float

    def failures(self, tol: Tolerances) -> list[str]:
        """Names of the conditions that exceed their tolerance."""
        checks = [
            ("equilibrium", self.equilibrium_Nm, tol.equilibrium_Nm, "N m"),
            ("taut-cable length", self.length_error_m, tol.length_m, "m"),
            ("slack-cable length", self.slack_violation_m, tol.length_m, "m"),
            ("tension sign", self.negative_tension_N, tol.multiplier, "N"),
            ("stop-reaction sign", self.negative_stop_reaction_Nm, tol.multiplier, "N m"),
            ("joint limit", self.limit_violation_rad, tol.limit_rad, "rad"),
        ]
        return [
            f"{name} residual {value:.3g} {unit} > {limit:.1g}"
            for name, value, limit, unit in checks
            if not value <= limit
        ]

    def to_dict(self) -> dict:
        """Return every residual as a float, keyed by field name."""
        return {k: float(v) for k, v in self.__dict__.items()}


@dataclass(frozen=True)
class StaticEquilibrium(JointAngles):
    """Result of :func:`solve_statics` (SI units; joints and cables base to tip).

    Attributes
    ----------
    design : TailDesign
    q : ndarray (2N,)
        Joint angles [rad], chain order ``[beta_1, gamma_1, ...]``.
    commanded_lengths_m, cable_lengths_m : ndarray (C,)
        Commanded and actual cable path lengths [m].
    tensions_N : ndarray (C,)
        Cable tensions [N]; exactly 0 for slack cables.
    taut : ndarray (C,) of bool
        Cables held at their commanded length.
    stop_sign : ndarray (2N,) of int
        +1 at the upper stop, -1 at the lower stop, 0 for a free joint.
    stop_reactions_Nm : ndarray (2N,)
        Magnitude of each stop's reaction moment, >= 0 when it pushes the joint back into
        range [N m]; 0 for free joints.  The signed moment about the joint axis is
        ``-stop_sign * stop_reactions_Nm``.
    energy_J : float
        Potential energy (gravity + springs) [J].
    stability_margin : float
        Smallest eigenvalue of the Lagrangian Hessian on the tangent space of the
        strongly active constraints [N m/rad^2]; ``inf`` when fully constrained.
    stable : bool
        ``stability_margin`` exceeds ``tolerances.stability``.
    residuals : Residuals
    base_force_N, base_moment_Nm : ndarray (3,)
        Load that the tail exerts on its mount (base plate with actuators), about the
        base origin, in the base frame.  In statics it equals the tail's weight and the
        moment of that weight.
    joint1_force_N, joint1_moment_Nm : ndarray (3,)
        The part of that load carried by the first universal joint.
    com_m, tip_position_m : ndarray (3,)
    tip_rotation : ndarray (3, 3)
        Orientation of the last disk (disk-to-base).
    nit : int
        Iterations (SLSQP plus Newton).
    success : bool
        Every residual within tolerance and (unless not required) stable.
    message : str
    tension_rule : str
        How tensions were chosen: ``"unique"``, ``"minimum-norm"`` or ``"nnls"``.
    method : str
        The solver that produced it: ``"exact"`` or ``"paper"`` (Sec. 4.2).
    status : str
        One of :data:`STATUSES`: ``"ok"`` exactly when ``success``; otherwise
        ``"infeasible"`` (no configuration meets the commands), ``"not_converged"``,
        ``"singular"`` or ``"unstable"``.  Left out (``None``), it follows ``success``:
        ``"ok"`` or ``"not_converged"``.
    hint : str
        For a failure, what the user can try ("" on success).
    infeasibility : Infeasibility or None
        For ``status == "infeasible"``: the cables that fall short, by how much, and the
        nearest feasible command (:class:`serpentail.statics.feasibility.Infeasibility`).
    search : str
        ``"local"`` (default): the equilibrium the solver's start leads to.
        ``"global"``: the lowest-energy one of a global search
        (:mod:`serpentail.statics.global_search`).
    other_equilibria : tuple of StaticEquilibrium
        After a global search, the other distinct stable equilibria it found, sorted by
        energy (empty otherwise).
    """

    design: TailDesign = field(repr=False)
    q: np.ndarray
    commanded_lengths_m: np.ndarray
    cable_lengths_m: np.ndarray
    tensions_N: np.ndarray
    taut: np.ndarray
    stop_sign: np.ndarray
    stop_reactions_Nm: np.ndarray
    energy_J: float
    stability_margin: float
    stable: bool
    residuals: Residuals
    base_force_N: np.ndarray
    base_moment_Nm: np.ndarray
    joint1_force_N: np.ndarray
    joint1_moment_Nm: np.ndarray
    com_m: np.ndarray
    tip_position_m: np.ndarray
    tip_rotation: np.ndarray
    nit: int
    success: bool
    message: str
    tension_rule: str = "unique"
    method: str = "exact"
    status: str | None = None
    hint: str = ""
    infeasibility: Infeasibility | None = None
    search: str = "local"
    other_equilibria: tuple[StaticEquilibrium, ...] = ()

    def __post_init__(self) -> None:
        # the invariant "success <=> status ok", whatever built or replaced the result
        status = self.status
        if status is None or (status == "ok" and not self.success):
            status = "ok" if self.success else "not_converged"
        if status not in STATUSES:
            raise ValueError(f"status = {status!r}: must be one of {', '.join(STATUSES)}")
        if self.success and status != "ok":
            raise ValueError(f"a successful result cannot have status {status!r}")
        object.__setattr__(self, "status", status)
        if self.search not in ("local", "global"):
            raise ValueError(f"search = {self.search!r}: must be 'local' or 'global'")

    @classmethod
    def from_fields(cls, values: dict) -> StaticEquilibrium:
        """Build a result from a dict holding every field, without the keyword parsing.

        The same object as ``StaticEquilibrium(**values)`` (the same ``status``
        invariant, checked by ``__post_init__``), in about a third of the time: the
        frozen dataclass's ``__init__`` sets its 29 fields one ``object.__setattr__`` at
        a time, which is most of the Python cost of a warm solve's result.

        Raises
        ------
        TypeError
            ``values`` does not name every field exactly once.
        """
        if values.keys() != _FIELD_NAMES:
            missing = sorted(_FIELD_NAMES - values.keys())
            extra = sorted(values.keys() - _FIELD_NAMES)
            raise TypeError(f"StaticEquilibrium fields: missing {missing}, unknown {extra}")
        obj = object.__new__(cls)
        obj.__dict__.update(values)
        obj.__post_init__()
        return obj

    @property
    def at_limit(self) -> np.ndarray:
        """(2N,) bool: joints resting on a stop."""
        return self.stop_sign != 0

    @property
    def x(self) -> np.ndarray:
        """Alias of ``q``, as in ``scipy.optimize.OptimizeResult``."""
        return self.q

    def to_dict(self) -> dict:
        """JSON-ready summary (degrees, mm, N, N m); what ``serpentail solve --json`` prints.

        Values are kept at full precision (no :data:`PRINT_ZERO_TOL`).  After a global
        search the dict also has ``"search": "global"`` and ``"other_equilibria"``: a
        list (possibly empty) of the other equilibria's dicts, each with the same keys
        (``energy_J``, ``beta_deg``, ``gamma_deg``, ``tensions_N``, ``taut``,
        ``stability_margin_Nm_per_rad``, ...); after a local solve neither key is
        present.
        """
        names = self.design.cable_names
        joints = self.design.joint_names

        def finite_or_none(v: float):
            return float(v) if np.isfinite(v) else None

        out = {
            "design": self.design.name,
            "success": bool(self.success),
            "status": self.status,
            "stable": bool(self.stable),
            "message": self.message,
            "beta_deg": [float(v) for v in self.beta_deg],
            "gamma_deg": [float(v) for v in self.gamma_deg],
            "tensions_N": {n: float(t) for n, t in zip(names, self.tensions_N, strict=True)},
            "cable_lengths_mm": {
                n: float(v * 1e3) for n, v in zip(names, self.cable_lengths_m, strict=True)
            },
            "commanded_lengths_mm": {
                n: float(v * 1e3) for n, v in zip(names, self.commanded_lengths_m, strict=True)
            },
            "taut": [n for n, t in zip(names, self.taut, strict=True) if t],
            "at_limit": {
                joints[m]: float(self.stop_reactions_Nm[m]) for m in np.flatnonzero(self.at_limit)
            },
            "stability_margin_Nm_per_rad": finite_or_none(self.stability_margin),
            "energy_J": float(self.energy_J),
            "base_force_N": [float(v) for v in self.base_force_N],
            "base_moment_Nm": [float(v) for v in self.base_moment_Nm],
            "joint1_force_N": [float(v) for v in self.joint1_force_N],
            "joint1_moment_Nm": [float(v) for v in self.joint1_moment_Nm],
            "com_mm": [float(v * 1e3) for v in self.com_m],
            "tip_position_mm": [float(v * 1e3) for v in self.tip_position_m],
            "tip_rotation": [[float(v) for v in row] for row in self.tip_rotation],
            "residuals": self.residuals.to_dict(),
            "tension_rule": self.tension_rule,
            "method": self.method,
            "iterations": int(self.nit),
        }
        if self.search == "global":
            out["search"] = self.search
            out["other_equilibria"] = [e.to_dict() for e in self.other_equilibria]
        return out


#: The names of :class:`StaticEquilibrium`'s fields (:meth:`StaticEquilibrium.from_fields`).
_FIELD_NAMES = frozenset(f.name for f in fields(StaticEquilibrium))
