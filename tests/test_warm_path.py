"""The fast paths of warm solves and sweeps give the results of the general machinery.

A warm ``solve_statics`` runs the active-set Newton method and the self-check in one
compiled call (``warm_step_kernel``), a sweep's results are read column by column from
its kernel, results are built by ``StaticEquilibrium.from_fields``, and the stability
margin's null space is found from the cable rows when joints sit on stops.  Each is
checked here against the route it replaces, and the margin against an independent
numpy/scipy computation.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.linalg import null_space

import serpentail as st
from serpentail.kernels import kernel_params
from serpentail.kernels.check import finish_kernel
from serpentail.kernels.linalg import null_space_kernel, reduced_hessian_margin_kernel
from serpentail.kernels.newton import active_set_kernel
from serpentail.kernels.sweep import warm_step_kernel
from serpentail.statics.active_set import build_equilibrium, solve_active_set
from serpentail.statics.equilibrium import StaticEquilibrium

TOL = st.Tolerances()
TOLS = np.array(
    [TOL.equilibrium_Nm, TOL.length_m, TOL.multiplier, TOL.limit_rad,
     TOL.strong_multiplier, TOL.stability]
)  # fmt: skip


def _bend(d, beta, gamma=(0.0, 0.0)):
    return st.cable_lengths(d, st.uniform_bend(d, list(beta), list(gamma)))


@pytest.fixture(scope="module")
def chain():
    """The paper's tail bent antagonistically 0 -> 29 deg in 1 deg steps, warm-started.

    Segment 1 bends by +b, segment 2 by -b, segment 1 sideways by 0.3 b: a spatial chain
    along which cables go slack and joints reach their stops (asserted below).
    """
    d = st.TailDesign.paper()
    cmds = [_bend(d, (b, -b), (0.3 * b, 0.0)) for b in np.arange(0.0, 30.0, 1.0)]
    prev, out = None, []
    for lc in cmds:
        eq = st.solve_statics(d, lc, prev)
        out.append((prev, lc, eq))
        prev = eq
    return d, out


def test_warm_solves_are_the_two_call_route(chain):
    # the one-call kernel returns what solve_active_set + build_equilibrium give
    d, steps = chain
    warm = [(p, lc, eq) for p, lc, eq in steps if p is not None]
    assert warm and all(eq.message == "converged (warm start)" for _, _, eq in warm)
    assert any(eq.stop_sign.any() for _, _, eq in warm)  # joints on stops are covered
    for prev, lc, eq in warm:
        cand = solve_active_set(d, lc, prev.q, prev.taut, prev.stop_sign, TOL)
        ref, _ = build_equilibrium(d, lc, cand, TOL, cand.nit, "converged (warm start)")
        assert eq.to_dict() == ref.to_dict()
        for name in ("q", "tensions_N", "cable_lengths_m", "tip_rotation", "com_m"):
            np.testing.assert_array_equal(getattr(eq, name), getattr(ref, name))


def test_warm_step_kernel_is_active_set_then_finish(chain):
    d, steps = chain
    p = kernel_params(d)
    prev, lc, _ = steps[-1]
    args = (prev.q.copy(), prev.taut.copy(), prev.stop_sign.astype(np.int64))
    out = warm_step_kernel(*args, lc, p, TOLS, 4 * (d.n_cables + d.n_joints))
    aset = active_set_kernel(*args, lc, p, *TOLS[:4], 4 * (d.n_cables + d.n_joints))
    fin = finish_kernel(aset.q, lc, aset.active, aset.stop_sign, p, TOL.strong_multiplier)
    assert out.converged and out.nit == aset.nit and out.rule == fin.rule
    np.testing.assert_array_equal(out.q, aset.q)
    np.testing.assert_array_equal(out.taut, aset.active)
    np.testing.assert_array_equal(out.stop_sign, aset.stop_sign)
    for name in ("lengths_m", "tensions_N", "reactions_Nm", "residuals"):
        np.testing.assert_array_equal(getattr(out, name), getattr(fin, name), err_msg=name)
    assert out.energy_J == fin.energy_J and out.margin == fin.margin
    flat = np.concatenate([np.ravel(f) for f in fin.loads])
    np.testing.assert_array_equal(out.loads_flat, flat)


def test_warm_step_kernel_reports_no_convergence():
    # no active set is reached within zero changes from a start far from the command
    d = st.TailDesign.paper()
    q0 = np.zeros(d.n_joints)
    lc = _bend(d, (25.0, 25.0))
    out = warm_step_kernel(
        q0, np.zeros(d.n_cables, np.bool_), np.zeros(d.n_joints, np.int64),
        lc, kernel_params(d), TOLS, 0,
    )  # fmt: skip
    assert not out.converged
    # and solve_statics then solves it in full, from that start
    prev = st.solve_statics(d, st.straight_cable_lengths(d))
    eq = st.solve_statics(d, lc, prev)
    assert eq.success and eq.stable


def test_sweep_results_are_the_warm_solves(chain):
    # the batched rows: the same numbers as one warm solve_statics per step
    d, steps = chain
    cmds = np.array([lc for _, lc, _ in steps])
    swept = st.sweep(d, cmds)
    assert swept.warm_started[1:].all()
    for r, (_, _, eq) in zip(swept.results, steps, strict=True):
        assert r.to_dict() == eq.to_dict()
        assert r.stop_sign.dtype == eq.stop_sign.dtype and r.taut.dtype == eq.taut.dtype
    # each result owns its command: changing the caller's array afterwards changes none
    before = swept.results[3].commanded_lengths_m.copy()
    cmds[3] += 1.0
    np.testing.assert_array_equal(swept.results[3].commanded_lengths_m, before)


def test_from_fields_is_the_constructor(chain):
    _, steps = chain
    eq = steps[-1][2]
    values = {name: getattr(eq, name) for name in StaticEquilibrium.__dataclass_fields__}
    fast = StaticEquilibrium.from_fields(values)
    slow = StaticEquilibrium(**values)
    assert fast.to_dict() == slow.to_dict() and fast.status == slow.status == "ok"
    failed = StaticEquilibrium.from_fields({**values, "success": False, "status": None})
    assert failed.status == "not_converged"  # the invariant of __post_init__
    with pytest.raises(ValueError, match="cannot have status"):
        StaticEquilibrium.from_fields({**values, "status": "singular"})
    del values["hint"]
    with pytest.raises(TypeError, match="hint"):
        StaticEquilibrium.from_fields(values)


def _reference_margin(hess, normals):
    """Smallest eigenvalue of hess on the null space of normals: scipy's SVD null space."""
    z = null_space(normals) if normals.shape[0] else np.eye(hess.shape[0])
    if z.shape[1] == 0:
        return np.inf
    return float(np.linalg.eigvalsh(z.T @ hess @ z)[0])


@pytest.mark.parametrize("seed", range(8))
def test_margin_with_stops_is_the_null_space_margin(seed):
    # random symmetric Hessians, cable-like rows and joint-stop rows (+-e_j)
    rng = np.random.default_rng(seed)
    n = int(rng.integers(6, 31))
    n_stops = int(rng.integers(1, n // 2 + 1))
    n_cab = int(rng.integers(0, n - n_stops))
    a = rng.normal(size=(n, n))
    hess = a @ a.T / n - 0.3 * np.eye(n)  # some negative curvature, so the test is sharp
    stops = rng.choice(n, n_stops, replace=False)
    rows = [0.02 * rng.normal(size=n) for _ in range(n_cab)]
    for j in stops:
        e = np.zeros(n)
        e[j] = rng.choice([-1.0, 1.0])
        rows.append(e)
    normals = np.array(rows).reshape(-1, n)
    margin, direction = reduced_hessian_margin_kernel(hess, normals)
    ref = _reference_margin(hess, normals)
    assert margin == pytest.approx(ref, rel=1e-10, abs=1e-12)
    # the direction: a unit vector in the null space whose Rayleigh quotient is the margin
    assert np.linalg.norm(direction) == pytest.approx(1.0, abs=1e-12)
    assert np.max(np.abs(normals @ direction)) < 1e-12
    assert direction @ hess @ direction == pytest.approx(margin, rel=1e-9, abs=1e-12)


def test_margin_without_free_space_is_infinite():
    # every joint on a stop: the tangent space is {0}
    n = 4
    normals = np.eye(n) * np.array([1.0, -1.0, 1.0, 1.0])[:, None]
    margin, direction = reduced_hessian_margin_kernel(np.eye(n), normals)
    assert margin == np.inf and not direction.any()
    assert null_space_kernel(normals, n).shape == (n, 0)
