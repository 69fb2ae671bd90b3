"""Exact statics: a stable equilibrium with unilateral cables and one-way joint stops.

The equilibrium is found as a local minimum of the potential ``V(q)`` (gravity plus
springs) subject to ``L_c(q) <= L_cmd,c`` for every cable and ``|q_m| <= limit`` for every
joint (MODEL_NOTES, "Identities worth testing").  Steps:

1. a start: the previous result (warm start) or the uniform-bend configuration that
   meets the commands (the paper's own initial guess);
2. SLSQP with exact gradients, to locate the active set (taut cables, joints on stops);
3. an active-set Newton method on the KKT equations with the exact Hessian, which adds
   and releases cables and stops until every complementarity condition holds;
4. the stability test on the reduced Hessian; at a saddle, a step along the direction of
   negative curvature and a new descent (this breaks mirror symmetry when it must).

Every result is then checked against its own equilibrium (through the independent
force recursion of :mod:`serpentail.loads`) and complementarity conditions.
"""

from __future__ import annotations

import dataclasses
import warnings
from dataclasses import dataclass, field

import numpy as np
from scipy.linalg import null_space
from scipy.optimize import minimize, nnls

from .design import TailDesign
from .errors import CommandError, SolverError
from .gravity import tail_com
from .kinematic_model import check_lengths, solve_kinematic
from .kinematics import forward_kinematics
from .kkt import RANK_RTOL, constraint_normals, multipliers, reduced_hessian_margin
from .loads import base_wrench, joint_moments
from .potential import Evaluation, evaluate

__all__ = ["Tolerances", "Residuals", "StaticEquilibrium", "solve_statics"]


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
        return {k: float(v) for k, v in self.__dict__.items()}


@dataclass(frozen=True)
class StaticEquilibrium:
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

    @property
    def beta_rad(self) -> np.ndarray:
        return self.q[0::2]

    @property
    def gamma_rad(self) -> np.ndarray:
        return self.q[1::2]

    @property
    def beta_deg(self) -> np.ndarray:
        """beta_1 .. beta_N [deg]."""
        return np.degrees(self.q[0::2])

    @property
    def gamma_deg(self) -> np.ndarray:
        """gamma_1 .. gamma_N [deg]."""
        return np.degrees(self.q[1::2])

    @property
    def at_limit(self) -> np.ndarray:
        """(2N,) bool: joints resting on a stop."""
        return self.stop_sign != 0

    @property
    def x(self) -> np.ndarray:
        """Alias of ``q``, as in ``scipy.optimize.OptimizeResult``."""
        return self.q

    def to_dict(self) -> dict:
        """JSON-ready summary (degrees, mm, N, N m); what ``serpentail solve --json`` prints."""
        names = self.design.cable_names
        joints = self.design.joint_names

        def finite_or_none(v: float):
            return float(v) if np.isfinite(v) else None

        return {
            "design": self.design.name,
            "success": bool(self.success),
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
            "iterations": int(self.nit),
        }


# --------------------------------------------------------------------------- internals
#: A cable within this of its commanded length after SLSQP starts out taut [m].
ACTIVE_LENGTH_M = 1e-7
#: A joint within this of its limit after SLSQP starts out on the stop [rad].
ACTIVE_LIMIT_RAD = 1e-7
#: Largest joint step of one Newton iteration [rad].
MAX_NEWTON_STEP_RAD = 0.2
#: First penalty of the augmented-Lagrangian fallback [N/m]: a cable then acts like a
#: spring of this stiffness, comparable to the tail's own springs.
AL_INITIAL_PENALTY_N_PER_M = 1e4
#: Smallest reduced-Hessian eigenvalue accepted unshifted in a Newton step, relative to
#: the largest (see _inertia_shift).
INERTIA_FLOOR_REL = 1e-8
#: Size of the step off a saddle, along the negative-curvature direction [rad].
SADDLE_STEP_RAD = 0.05


@dataclass
class _Candidate:
    q: np.ndarray
    active: np.ndarray
    stop_sign: np.ndarray
    nit: int
    note: str = ""


def _with_stops(design: TailDesign, q: np.ndarray, stop_sign: np.ndarray) -> np.ndarray:
    q = q.copy()
    fixed = stop_sign != 0
    q[fixed] = stop_sign[fixed] * design.joint_limit_rad
    return q


def _inertia_shift(hess: np.ndarray, normals: np.ndarray) -> float:
    """Diagonal shift that makes ``hess`` positive definite on the null space of ``normals``.

    Zero near a stable equilibrium, so Newton keeps its quadratic convergence there.
    Elsewhere the shifted step is a descent step, which keeps the active-set iteration
    from climbing towards saddles and maxima (the idea of IPOPT's inertia correction).
    """
    n = hess.shape[0]
    if n == 0:
        return 0.0
    z = null_space(normals, rcond=RANK_RTOL) if normals.shape[0] else np.eye(n)
    if z.shape[1] == 0:
        return 0.0
    w = np.linalg.eigvalsh(z.T @ hess @ z)
    floor = INERTIA_FLOOR_REL * max(1.0, float(np.max(np.abs(w))))
    return 0.0 if w[0] > floor else float(floor - w[0])


def _newton(design, lcmd, q, active, stop_sign, tol, max_iter=60):
    """Newton on the KKT equations for a fixed active set, kept inside the joint range.

    Returns ``(q, T_active, nit, status, joint)`` with status ``"converged"``, ``"failed"``,
    or ``"hit"`` when a step reached the stop of free joint ``joint`` (``q`` is then on
    that stop and the caller adds it to the active set).
    """
    lim = design.joint_limit_rad
    free = stop_sign == 0
    free_idx = np.flatnonzero(free)
    idx = np.flatnonzero(active)
    q = _with_stops(design, q, stop_sign)
    q[free] = np.clip(q[free], -lim, lim)
    kappa = 100.0  # N: weighs length errors against moment errors in the merit

    def residual(ev: Evaluation, t_a: np.ndarray):
        r1 = ev.grad[free] + ev.jac[idx][:, free].T @ t_a
        r2 = ev.lengths_m[idx] - lcmd[idx]
        return r1, r2

    ev = evaluate(design, q)
    jaf = ev.jac[idx][:, free]
    t_a = np.linalg.lstsq(jaf.T, -ev.grad[free], rcond=None)[0] if len(idx) else np.zeros(0)
    r1, r2 = residual(ev, t_a)
    for it in range(1, max_iter + 1):
        if (
            np.max(np.abs(r1), initial=0) <= 0.05 * tol.equilibrium_Nm
            and np.max(np.abs(r2), initial=0) <= 0.05 * tol.length_m
        ):
            return q, t_a, it - 1, "converged", -1
        t_full = np.zeros(len(lcmd))
        t_full[idx] = t_a
        hl = ev.lagrangian_hessian(t_full)[np.ix_(free, free)]
        jaf = ev.jac[idx][:, free]
        nf, na = int(free.sum()), len(idx)
        shift = _inertia_shift(hl, jaf)
        k = np.zeros((nf + na, nf + na))
        k[:nf, :nf] = hl + shift * np.eye(nf)
        k[:nf, nf:] = jaf.T
        k[nf:, :nf] = jaf
        step = np.linalg.lstsq(k, -np.concatenate([r1, r2]), rcond=None)[0]
        dq, dt = step[:nf], step[nf:]
        scale = min(1.0, MAX_NEWTON_STEP_RAD / max(np.max(np.abs(dq), initial=0), 1e-300))
        # ratio test: the longest step that keeps every free joint within its range
        with np.errstate(divide="ignore", invalid="ignore"):
            room = np.where(
                dq > 0, (lim - q[free]) / dq, np.where(dq < 0, (-lim - q[free]) / dq, np.inf)
            )
        j_hit = int(np.argmin(room)) if nf else -1
        if nf and room[j_hit] < scale:
            q = q.copy()
            q[free] += room[j_hit] * dq
            joint = int(free_idx[j_hit])
            q[joint] = np.sign(dq[j_hit]) * lim
            q[free] = np.clip(q[free], -lim, lim)
            return q, t_a + room[j_hit] * dt, it, "hit", joint
        # merit: the KKT residual for a true Newton step; an exact l1 penalty function
        # (energy plus weighted length errors) for a curvature-corrected descent step
        penalty = 1.0 + 2.0 * np.max(np.abs(t_a), initial=0.0)

        def merit(e, r1_, r2_, shift=shift, penalty=penalty):
            if shift > 0:
                return e.energy_J + penalty * np.sum(np.abs(r2_))
            return np.sum(r1_**2) + np.sum((kappa * r2_) ** 2)

        merit0 = merit(ev, r1, r2)
        for _ in range(30):
            q_try = q.copy()
            q_try[free] += scale * dq
            ev_try = evaluate(design, q_try)
            t_try = t_a + scale * dt
            r1_t, r2_t = residual(ev_try, t_try)
            if merit(ev_try, r1_t, r2_t) < merit0 or scale < 1e-6:
                break
            scale *= 0.5
        q, ev, t_a, r1, r2 = q_try, ev_try, t_try, r1_t, r2_t
    return q, t_a, max_iter, "failed", -1


def _active_set(design, lcmd, q, active, stop_sign, tol, max_changes=None):
    """Primal-dual active-set loop around :func:`_newton`.  Returns a _Candidate or None."""
    active = active.copy()
    stop_sign = stop_sign.copy()
    lim = design.joint_limit_rad
    nit = 0
    n_changes = 0
    max_changes = max_changes or 4 * (len(lcmd) + len(q))
    seen = set()
    while n_changes <= max_changes:
        q_new, t_a, it, status, joint = _newton(design, lcmd, q, active, stop_sign, tol)
        nit += it
        if status == "failed":
            return None
        q = q_new
        if status == "hit":
            stop_sign[joint] = int(np.sign(q[joint]))
            n_changes += 1
            continue
        key = (active.tobytes(), stop_sign.tobytes())
        if key in seen:
            return None  # the same converged active set twice: cycling
        seen.add(key)
        ev = evaluate(design, q, order=1)
        normals = constraint_normals(ev.jac, active, stop_sign)
        signed = (
            np.linalg.lstsq(normals.T, -ev.grad, rcond=None)[0] if len(normals) else np.zeros(0)
        )
        n_a = int(active.sum())
        stops = np.flatnonzero(stop_sign)
        # 1. a multiplier of the wrong sign: release that constraint
        if len(signed) and signed.min() < -tol.multiplier:
            lam, _ = multipliers(ev.grad, normals)
            balanced = np.max(np.abs(ev.grad + normals.T @ lam)) <= 0.05 * tol.equilibrium_Nm
            if not balanced:  # dependent normals may still admit a non-negative set
                worst = int(np.argmin(signed))
                if worst < n_a:
                    active[np.flatnonzero(active)[worst]] = False
                else:
                    stop_sign[stops[worst - n_a]] = 0
                n_changes += 1
                continue
        # 2. a primal violation: add the worst cable
        excess = np.where(active, -np.inf, ev.lengths_m - lcmd)
        c_worst = int(np.argmax(excess))
        if excess[c_worst] > tol.length_m:
            active[c_worst] = True
            n_changes += 1
            continue
        if np.max(np.abs(q)) > lim + tol.limit_rad:  # cannot happen: Newton stays in range
            return None
        return _Candidate(q, active, stop_sign, nit)
    return None


def _slsqp(design, lcmd, q0, maxiter=500):
    lim = design.joint_limit_rad
    cache: dict[bytes, Evaluation] = {}

    def ev_at(q):
        key = q.tobytes()
        if key not in cache:
            cache.clear()
            cache[key] = evaluate(design, q, order=1)
        return cache[key]

    def fun(q):
        e = ev_at(q)
        return e.energy_J, e.grad

    constraints = [
        {
            "type": "ineq",
            "fun": lambda q: lcmd - ev_at(q).lengths_m,
            "jac": lambda q: -ev_at(q).jac,
        }
    ]
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message="Values in x were outside bounds")
        res = minimize(
            fun,
            np.clip(q0, -lim, lim),
            jac=True,
            method="SLSQP",
            bounds=[(-lim, lim)] * len(q0),
            constraints=constraints,
            options={"ftol": 1e-14, "maxiter": maxiter},
        )
    return res


def _augmented_lagrangian(design, lcmd, q0, max_outer=40):
    """Bound-constrained augmented-Lagrangian descent (L-BFGS-B inner solves).

    Slower than SLSQP but it does not stall on bad active-set guesses; it hands a point
    near the solution to the active-set Newton polish.
    """
    lim = design.joint_limit_rad
    lam = np.zeros(len(lcmd))
    rho = AL_INITIAL_PENALTY_N_PER_M
    q = np.clip(q0, -lim, lim)
    violation_prev = np.inf
    nit = 0

    def fun(x):
        ev = evaluate(design, x, order=1)
        shifted = np.maximum(0.0, lam + rho * (ev.lengths_m - lcmd))
        phi = ev.energy_J + (np.sum(shifted**2) - np.sum(lam**2)) / (2 * rho)
        return phi, ev.grad + ev.jac.T @ shifted

    for _ in range(max_outer):
        res = minimize(
            fun,
            q,
            jac=True,
            method="L-BFGS-B",
            bounds=[(-lim, lim)] * len(q),
            options={"maxiter": 2000, "gtol": 1e-11, "ftol": 1e-15},
        )
        q = res.x
        nit += int(res.nit)
        c = evaluate(design, q, order=1).lengths_m - lcmd
        lam = np.maximum(0.0, lam + rho * c)
        violation = float(np.max(np.maximum(c, -lam / rho)))
        if violation < 1e-9:
            break
        if violation > 0.25 * violation_prev:
            rho *= 10.0
        violation_prev = violation
    return q, nit


def _restore_feasibility(design, lcmd, q0, n_starts=8):
    """A configuration within the limits where no cable is longer than commanded.

    Minimises the squared length excess from ``q0`` and from seeded random starts (the
    feasible set can be disconnected).  Returns ``(q, worst_excess_m)`` of the best try.
    """
    lim = design.joint_limit_rad
    rng = np.random.default_rng(0)

    def fun(x):
        ev = evaluate(design, x, order=1)
        excess = np.maximum(ev.lengths_m - lcmd, 0.0)
        return 0.5 * np.sum(excess**2), ev.jac.T @ excess

    best_q, best_excess = np.clip(q0, -lim, lim), np.inf
    starts = [best_q] + [rng.uniform(-lim, lim, len(q0)) for _ in range(n_starts - 1)]
    for start in starts:
        res = minimize(
            fun,
            start,
            jac=True,
            method="L-BFGS-B",
            bounds=[(-lim, lim)] * len(q0),
            options={"maxiter": 1000, "gtol": 1e-14, "ftol": 1e-16},
        )
        excess = float(np.max(evaluate(design, res.x, order=1).lengths_m - lcmd))
        if excess < best_excess:
            best_q, best_excess = res.x, excess
        if best_excess <= 0:
            break
    return best_q, best_excess


def _active_set_guesses(design, lcmd, q):
    """Active sets to try from a descent end point: near-active constraints, then those of
    them that carry load (a non-negative least-squares support is minimal, which prunes
    redundant near-active cables)."""
    lim = design.joint_limit_rad
    ev = evaluate(design, q, order=1)
    active = ev.lengths_m >= lcmd - ACTIVE_LENGTH_M
    stop_sign = np.where(np.abs(q) >= lim - ACTIVE_LIMIT_RAD, np.sign(q), 0).astype(int)
    yield active, stop_sign
    normals = constraint_normals(ev.jac, active, stop_sign)
    if len(normals):
        lam, _ = nnls(normals.T, -ev.grad, maxiter=50 * normals.shape[0])
        keep = lam > 0
        n_a = int(active.sum())
        pruned_active = active.copy()
        pruned_active[np.flatnonzero(active)[~keep[:n_a]]] = False
        pruned_stops = stop_sign.copy()
        pruned_stops[np.flatnonzero(stop_sign)[~keep[n_a:]]] = 0
        if not (np.array_equal(pruned_active, active) and np.array_equal(pruned_stops, stop_sign)):
            yield pruned_active, pruned_stops


def _local_solve(design, lcmd, q0, tol, warm: _Candidate | None = None):
    """Warm active-set Newton if possible; else a descent phase and the active-set polish.

    The descent phase is SLSQP, and an augmented-Lagrangian search when SLSQP's end point
    does not lead the polish to a KKT point.
    """
    if warm is not None:
        cand = _active_set(design, lcmd, warm.q, warm.active, warm.stop_sign, tol)
        if cand is not None:
            cand.note = "converged (warm start)"
            return cand, True
    nit = 0
    notes = []
    for phase in ("SLSQP", "augmented Lagrangian", "feasibility restoration"):
        if phase == "SLSQP":
            res = _slsqp(design, lcmd, q0)
            q, it = np.asarray(res.x, dtype=float), int(res.nit)
            notes.append(f"SLSQP: {res.message}")
        elif phase == "augmented Lagrangian":
            q, it = _augmented_lagrangian(design, lcmd, q0)
            notes.append("augmented Lagrangian: no KKT point")
        else:
            q_feasible, excess = _restore_feasibility(design, lcmd, q0)
            if excess > ACTIVE_LENGTH_M:
                names = design.cable_names
                over = evaluate(design, q_feasible, order=1).lengths_m - lcmd
                worst = int(np.argmax(over))
                notes.append(
                    f"the commands look infeasible within the joint limits: the best "
                    f"configuration found still has cable {names[worst]} "
                    f"{over[worst] * 1e3:.3g} mm longer than commanded"
                )
                break
            res = _slsqp(design, lcmd, q_feasible)
            q, it = np.asarray(res.x, dtype=float), int(res.nit)
            notes.append("no KKT point from a restored feasible start")
        nit += it
        for active, stop_sign in _active_set_guesses(design, lcmd, q):
            cand = _active_set(design, lcmd, q, active, stop_sign, tol)
            if cand is not None:
                cand.nit += nit
                cand.note = f"converged ({phase})"
                return cand, True
    active, stop_sign = next(_active_set_guesses(design, lcmd, q))
    return _Candidate(q, active, stop_sign, nit, "; ".join(notes)), False


def _build(design, lcmd, cand: _Candidate, tol: Tolerances, nit: int, note: str):
    q = cand.q
    ev = evaluate(design, q)
    normals = constraint_normals(ev.jac, cand.active, cand.stop_sign)
    lam, rule = multipliers(ev.grad, normals)
    n_a = int(cand.active.sum())
    tensions = np.zeros(design.n_cables)
    tensions[cand.active] = lam[:n_a]
    reactions = np.zeros(design.n_joints)
    stops = np.flatnonzero(cand.stop_sign)
    reactions[stops] = lam[n_a:]
    strong = lam > tol.strong_multiplier
    margin, direction = reduced_hessian_margin(ev.lagrangian_hessian(tensions), normals[strong])
    stable = margin > tol.stability

    moments = joint_moments(design, q, tensions)  # the force view, independent of ev
    signed_stop = -cand.stop_sign * reactions
    lengths = ev.lengths_m
    taut = cand.active
    lim = design.joint_limit_rad
    residuals = Residuals(
        equilibrium_Nm=float(np.max(np.abs(moments + signed_stop))),
        length_error_m=float(np.max(np.abs(lengths - lcmd)[taut], initial=0.0)),
        slack_violation_m=float(np.max((lengths - lcmd)[~taut], initial=0.0)),
        negative_tension_N=float(max(0.0, -tensions.min(initial=0.0))),
        negative_stop_reaction_Nm=float(max(0.0, -reactions.min(initial=0.0))),
        limit_violation_rad=float(max(0.0, np.max(np.abs(q)) - lim)),
    )
    pose = forward_kinematics(design, q)
    f_base, m_base, f_j1, m_j1 = base_wrench(design, q, tensions)
    failures = residuals.failures(tol)
    return StaticEquilibrium(
        design=design,
        q=q,
        commanded_lengths_m=lcmd.copy(),
        cable_lengths_m=lengths,
        tensions_N=tensions,
        taut=taut.copy(),
        stop_sign=cand.stop_sign.copy(),
        stop_reactions_Nm=reactions,
        energy_J=ev.energy_J,
        stability_margin=margin,
        stable=bool(stable),
        residuals=residuals,
        base_force_N=f_base,
        base_moment_Nm=m_base,
        joint1_force_N=f_j1,
        joint1_moment_Nm=m_j1,
        com_m=tail_com(design, pose),
        tip_position_m=pose.tip_position_m,
        tip_rotation=pose.tip_rotation,
        nit=nit,
        success=not failures,
        message="; ".join(failures) if failures else note,
        tension_rule=rule,
    ), direction


def _initial_guess(design: TailDesign, lcmd: np.ndarray) -> np.ndarray:
    try:
        q = solve_kinematic(design, lcmd).q
    except CommandError:  # a segment with a single cable: no uniform-bend guess
        q = np.zeros(design.n_joints)
    lim = design.joint_limit_rad
    return np.clip(q, -lim, lim)


def solve_statics(
    design: TailDesign,
    lengths_m,
    initial=None,
    *,
    tolerances: Tolerances | None = None,
    require_stable: bool = True,
    max_saddle_escapes: int = 4,
) -> StaticEquilibrium:
    """Stable static equilibrium of the tail for commanded cable lengths.

    Parameters
    ----------
    design : TailDesign
    lengths_m : array_like (C,)
        Commanded path length of every cable [m], in ``design.cable_names`` order.  A
        cable may be slack (shorter path, zero tension) but never longer.
    initial : StaticEquilibrium or array_like (2N,), optional
        Warm start: a previous result (its active set is reused) or joint angles [rad].
        By default, the uniform-bend configuration meeting the commands.
    tolerances : Tolerances, optional
        Acceptance thresholds of the self-check.
    require_stable : bool
        If True (default), a saddle is never returned as a success: the solver steps
        off it along negative curvature, at most ``max_saddle_escapes`` times.
    max_saddle_escapes : int

    Returns
    -------
    StaticEquilibrium
        ``success`` is True only if every residual is within tolerance (and the
        equilibrium is stable when ``require_stable``).  Otherwise ``message`` says why.

    Examples
    --------
    >>> import serpentail as st
    >>> d = st.TailDesign.paper()
    >>> eq = st.solve_statics(d, st.straight_cable_lengths(d))
    >>> eq.success, eq.stable, round(float(eq.tensions_N[0]), 2)
    (True, True, 14.37)
    """
    tol = tolerances or Tolerances()
    lcmd = check_lengths(design, lengths_m)
    warm = None
    if initial is None:
        q0 = _initial_guess(design, lcmd)
    elif isinstance(initial, StaticEquilibrium):
        if initial.design.n_joints != design.n_joints or initial.design.n_cables != design.n_cables:
            raise CommandError("initial: the previous result belongs to a tail of another shape")
        q0 = initial.q.copy()
        warm = _Candidate(initial.q.copy(), initial.taut.copy(), initial.stop_sign.copy(), 0)
    else:
        q0 = np.asarray(initial, dtype=float)
        if q0.shape != (design.n_joints,) or not np.all(np.isfinite(q0)):
            raise CommandError(
                f"initial: need {design.n_joints} finite joint angles in rad, got {q0.shape}"
            )
    total_nit = 0
    best: StaticEquilibrium | None = None
    start, warm_cand = q0, warm
    for attempt in range(max_saddle_escapes + 1):
        found = []
        starts = [(start, warm_cand)] if attempt == 0 else start
        for q_start, w in starts:
            cand, ok = _local_solve(design, lcmd, q_start, tol, w)
            total_nit += cand.nit
            result, direction = _build(design, lcmd, cand, tol, total_nit, cand.note or "converged")
            if not ok:
                result = _failed(result, tol, f"no equilibrium found ({cand.note})")
            found.append((result, direction))
        good = [f for f in found if f[0].success]
        if not good:
            if best is None:  # keep a verified saddle over an unverified point
                best = min((f[0] for f in found), key=lambda r: r.residuals.equilibrium_Nm)
            break
        stable = [f for f in good if f[0].stable]
        if stable or not require_stable:
            pool = stable or good
            best = min((f[0] for f in pool), key=lambda r: r.energy_J)
            break
        saddle, direction = min(good, key=lambda f: f[0].energy_J)
        best = saddle
        step = SADDLE_STEP_RAD * direction / max(np.max(np.abs(direction)), 1e-300)
        start = [(saddle.q + step, None), (saddle.q - step, None)]
    if require_stable and best.success and not best.stable:
        best = _failed(
            best,
            tol,
            f"only an unstable equilibrium was found (stability margin "
            f"{best.stability_margin:.3g} N m/rad^2) after {max_saddle_escapes} escapes",
        )
    return best


def _failed(result: StaticEquilibrium, tol: Tolerances, why: str) -> StaticEquilibrium:
    failures = result.residuals.failures(tol)
    detail = f"{why}; " + "; ".join(failures) if failures else why
    return dataclasses.replace(result, success=False, message=detail)


def require_success(result: StaticEquilibrium) -> StaticEquilibrium:
    """Return ``result`` if it succeeded, else raise :class:`SolverError` with its message."""
    if not result.success:
        raise SolverError(result.message)
    return result
