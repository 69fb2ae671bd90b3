"""The compiled inverse loop's building blocks against independent formulations.

Each block of ``serpentail.inverse.outer_kernel`` and ``forced_kernel`` that replaced a
slower formulation is compared with an independent one: the bounded Levenberg-Marquardt
step with scipy's bounded least squares, the Cholesky stability decision with the
eigenvalue margin of the statics, the one-elimination multi-column solve with LAPACK, and
the Newton step's curvature with a central finite difference of the linearised target.
"""

from __future__ import annotations

import numpy as np
import pytest

import serpentail as st
from serpentail.inverse import solver
from serpentail.inverse.forced_kernel import ForcedResult, _gauss_columns
from serpentail.inverse.outer_kernel import _damped_step, _linearised, _stable
from serpentail.inverse.sensitivity import forced_equilibrium
from serpentail.inverse.targets import make_target, target_args
from serpentail.statics.kkt import constraint_normals, reduced_hessian_margin


def held(design, t, q0, sign=None) -> ForcedResult:
    """The tail held by tensions ``t``, as the compiled loop sees it."""
    f = forced_equilibrium(design, t, q0, sign)
    return ForcedResult(
        f.q,
        f.stop_sign.astype(np.int64),
        f.stop_reactions_Nm,
        f.residual_Nm,
        f.converged,
        f.hess,
        f.jac,
        f.dq_dt,
    )


@pytest.mark.parametrize("seed", range(6))
def test_damped_step_is_the_bounded_least_squares_minimiser(seed):
    """``min |A y - r|^2 + lam |y|^2``, ``lo <= t + y <= hi``: the same as scipy's."""
    from scipy.optimize import lsq_linear

    rng = np.random.default_rng(seed)
    m, c = (3, 6) if seed % 2 == 0 else (6, 6)
    a = rng.normal(size=(m, c)) * 1e-2
    r = rng.normal(size=m) * 1e-2
    t = np.abs(rng.normal(size=c)) * 3.0
    lo, hi = np.zeros(c), np.full(c, 8.0 if seed < 3 else np.inf)
    lam = 10.0 ** rng.uniform(-7, -3)
    y = _damped_step(r, a, t, lo, hi, lam)
    ref = lsq_linear(
        np.vstack([a, np.sqrt(lam) * np.eye(c)]),
        np.concatenate([r, np.zeros(c)]),
        bounds=(lo - t, hi - t),
        method="bvls",
        tol=1e-15,
    ).x
    assert np.all(t + y >= lo - 1e-12) and np.all(t + y <= hi + 1e-12)
    assert np.max(np.abs(y - ref)) <= 1e-8 * max(1.0, np.max(np.abs(ref)))


def test_cholesky_stability_decision_matches_the_eigenvalue_margin():
    """The loop's stability test says what the statics' margin says.

    On the tail held by varied tensions (all stable here), and on synthetic Hessians with
    negative eigenvalues, taut cables and stops (both answers).
    """
    design = st.TailDesign.paper()
    settings = solver._settings(design)
    strong = solver.STRONG_TENSION_N
    rng = np.random.default_rng(1)
    cases = []
    for _ in range(10):
        t = np.where(rng.uniform(size=6) < 0.4, 0.0, rng.uniform(0.0, 12.0, 6))
        forced = held(design, t, rng.uniform(-0.2, 0.2, design.n_joints))
        if forced.converged:
            cases.append((forced, t))
    n = design.n_joints
    for _ in range(60):
        basis = np.linalg.qr(rng.normal(size=(n, n)))[0]
        hess = basis @ np.diag(rng.uniform(-1.0, 3.0, n)) @ basis.T
        sign = np.where(rng.uniform(size=n) < 0.15, rng.choice([-1, 1], n), 0).astype(np.int64)
        t = np.where(rng.uniform(size=6) < 0.5, 0.0, rng.uniform(0.0, 5.0, 6))
        synthetic = ForcedResult(
            np.zeros(n), sign, np.abs(sign) * 1.0, 0.0, True, hess, rng.normal(size=(6, n)),
            np.zeros((n, 6)),
        )  # fmt: skip
        cases.append((synthetic, t))
    decisions = set()
    for forced, t in cases:
        stops = np.where(forced.stop_reactions_Nm > strong, forced.stop_sign, 0)
        margin, _ = reduced_hessian_margin(
            forced.hess, constraint_normals(forced.jac, t > strong, stops)
        )
        if abs(margin - solver.STABILITY_MARGIN) < 1e-6:
            continue  # too close to the threshold for two factorisations to agree
        expected = margin > solver.STABILITY_MARGIN
        assert _stable(forced, t, settings) == expected
        decisions.add(expected)
    assert decisions == {True, False}  # both answers occurred


def test_multi_column_elimination_solves_every_column():
    """One factorisation for all right-hand sides gives LAPACK's solutions."""
    rng = np.random.default_rng(2)
    a = rng.normal(size=(12, 12)) + 12 * np.eye(12)
    b = rng.normal(size=(12, 6))
    x, ok = _gauss_columns(a, b, 1e-13, float(np.max(np.abs(a))))
    assert ok
    assert np.max(np.abs(x - np.linalg.solve(a, b))) <= 1e-12
    singular = a.copy()
    singular[3] = singular[5]
    assert not _gauss_columns(singular, b, 1e-13, float(np.max(np.abs(singular))))[1]


def test_linearised_target_derivative_matches_finite_differences():
    """``A = (dh/dq)(dq/dT)``, the Newton step's curvature source, by central differences."""
    design = st.TailDesign.paper()
    settings = solver._settings(design)
    target = make_target(design, com_m=[-0.05, 0.01, 0.2])
    tg = target_args(design, target)
    t = np.array([6.0, 0.0, 2.5, 0.0, 3.5, 2.0])
    base = held(design, t, np.zeros(design.n_joints))
    assert base.converged
    _, a = _linearised(base, tg)
    h = 1e-4
    for c in (0, 2, 4, 5):
        up, down = t.copy(), t.copy()
        up[c] += h
        down[c] -= h
        r_up = _linearised(held(design, up, base.q, base.stop_sign), tg)[0]
        r_dn = _linearised(held(design, down, base.q, base.stop_sign), tg)[0]
        fd = -(r_up - r_dn) / (2 * h)  # r = p - h(q(T))
        assert np.max(np.abs(fd - a[:, c])) <= 1e-6 * max(1e-3, np.max(np.abs(a[:, c])))
    assert settings.fd_step_N > 0
