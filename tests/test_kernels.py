"""The compiled kernels against the batched numpy references and scipy, and the batched
sweep path against the per-call solver.

The numpy modules (gravity, springs, cables, loads, kinematic_model) and scipy's
null_space / nnls are independent implementations of the same quantities; the kernels
must reproduce them to round-off.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.linalg import null_space
from scipy.optimize import nnls

import serpentail as st
from serpentail.kernels import kernel_params
from serpentail.kernels.guess import uniform_bend_guess_kernel
from serpentail.kernels.linalg import (
    is_positive_definite_kernel,
    least_squares_kernel,
    min_norm_lstsq_kernel,
    multipliers_kernel,
    nnls_kernel,
    null_space_kernel,
    reduced_hessian_margin_kernel,
    solve_kernel,
)
from serpentail.model.cables import cable_pieces
from serpentail.model.gravity import gravity_energy
from serpentail.model.kinematics import forward_kinematics
from serpentail.model.loads import joint_moments
from serpentail.model.springs import spring_energy
from serpentail.statics.evaluation import evaluate
from serpentail.statics.verification import verify


def test_evaluate_matches_the_numpy_references(any_design, rng, random_q):
    d = any_design
    for q in random_q(d, rng, size=6):
        ev = evaluate(d, q, order=2)
        e_g, g_g, h_g = gravity_energy(d, forward_kinematics(d, q), order=2)
        e_s, g_s, h_s = spring_energy(d, q, order=2)
        pieces = cable_pieces(d, q, order=2)
        assert ev.energy_J == pytest.approx(float(e_g + e_s), rel=1e-13, abs=1e-15)
        np.testing.assert_allclose(ev.grad, g_g + g_s, rtol=1e-12, atol=1e-13)
        np.testing.assert_allclose(ev.hess, h_g + np.diag(h_s), rtol=1e-12, atol=1e-13)
        np.testing.assert_allclose(ev.lengths_m, pieces.length_m.sum(-1), rtol=1e-14)
        jac = pieces.grad_m.reshape(d.n_cables, -1)
        np.testing.assert_allclose(ev.jac, jac, rtol=1e-12, atol=1e-15)
        np.testing.assert_allclose(ev.cable_hess_blocks, pieces.hess_m, rtol=1e-12, atol=1e-15)


def test_lagrangian_hessian_adds_the_cable_blocks(paper, rng, random_q):
    q = random_q(paper, rng)
    ev = evaluate(paper, q)
    t = rng.uniform(0, 20, paper.n_cables)
    expected = ev.hess.copy()
    for c in range(paper.n_cables):
        for i in range(paper.n_subsegments):
            expected[2 * i : 2 * i + 2, 2 * i : 2 * i + 2] += t[c] * ev.cable_hess_blocks[c, i]
    np.testing.assert_allclose(ev.lagrangian_hessian(t), expected, rtol=1e-14, atol=1e-15)


@pytest.mark.parametrize("shape", [(1, 12), (3, 12), (6, 12), (11, 12), (12, 12), (5, 96)])
def test_null_space_spans_the_same_space_as_scipy(rng, shape):
    for _ in range(10):
        a = rng.normal(size=shape) * rng.uniform(0.01, 100, size=(shape[0], 1))
        z, ref = null_space_kernel(a, shape[1]), null_space(a, rcond=1e-10)
        assert z.shape == ref.shape
        np.testing.assert_allclose(a @ z, 0.0, atol=1e-12 * np.abs(a).max())
        np.testing.assert_allclose(z.T @ z, np.eye(z.shape[1]), atol=1e-12)
        np.testing.assert_allclose(z @ z.T, ref @ ref.T, atol=1e-11)


def test_null_space_of_dependent_rows(rng):
    a = rng.normal(size=(3, 12))
    a = np.vstack([a, a[0] + 2 * a[1]])  # rank 3: the SVD path
    z = null_space_kernel(a, 12)
    assert z.shape == (12, 9)
    np.testing.assert_allclose(a @ z, 0.0, atol=1e-12)


@pytest.mark.parametrize("n", [3, 18, 60])
def test_solve_matches_numpy_and_handles_singular_systems(rng, n):
    a = rng.normal(size=(n, n))
    b = rng.normal(size=n)
    np.testing.assert_allclose(solve_kernel(a, b), np.linalg.solve(a, b), rtol=1e-9, atol=1e-11)
    a[-1] = a[0]  # singular: the minimum-norm least-squares solution
    expected = np.linalg.lstsq(a, b, rcond=None)[0]
    np.testing.assert_allclose(solve_kernel(a, b), expected, rtol=1e-7, atol=1e-9)


def test_least_squares_and_rank(rng):
    a = rng.normal(size=(12, 3))
    b = rng.normal(size=12)
    x, full = least_squares_kernel(a, b)
    assert full
    np.testing.assert_allclose(x, np.linalg.lstsq(a, b, rcond=None)[0], rtol=1e-10)
    a[:, 2] = a[:, 0] - a[:, 1]
    x, full = least_squares_kernel(a, b)
    assert not full
    np.testing.assert_allclose(x, np.linalg.lstsq(a, b, rcond=1e-10)[0], rtol=1e-8, atol=1e-12)


@pytest.mark.parametrize("shape", [(3, 6), (3, 4), (3, 3), (1, 5), (6, 3), (9, 6), (5, 1)])
def test_min_norm_lstsq_is_the_minimum_norm_least_squares_solution(rng, shape):
    m, n = shape
    for _ in range(20):
        a = rng.normal(size=shape)
        b = rng.normal(size=m)
        x = min_norm_lstsq_kernel(a, b)
        # the normal equations hold, and x lies in the row space of a (minimum norm)
        np.testing.assert_allclose(a.T @ (a @ x - b), 0.0, atol=1e-11)
        if m < n:
            coef = np.linalg.lstsq(a.T, x, rcond=None)[0]
            np.testing.assert_allclose(a.T @ coef, x, atol=1e-11)
        np.testing.assert_allclose(x, np.linalg.lstsq(a, b, rcond=None)[0], rtol=1e-9, atol=1e-11)


def test_min_norm_lstsq_of_rank_deficient_systems(rng):
    wide = rng.normal(size=(3, 6))
    wide[2] = wide[0] + wide[1]
    tall = rng.normal(size=(6, 3))
    tall[:, 2] = tall[:, 0]
    for a in (wide, tall):
        b = rng.normal(size=a.shape[0])
        x = min_norm_lstsq_kernel(a, b)
        np.testing.assert_allclose(x, np.linalg.lstsq(a, b, rcond=None)[0], rtol=1e-8, atol=1e-12)


def test_nnls_matches_scipy(rng):
    for _ in range(30):
        a = rng.normal(size=(12, 5))
        b = rng.normal(size=12)
        x = nnls_kernel(a, b, 250)
        ref, _ = nnls(a, b)
        assert np.all(x >= 0)
        # the same (unique, a has full column rank) minimiser
        np.testing.assert_allclose(x, ref, atol=1e-9)


def test_multiplier_rules(rng):
    normals = rng.normal(size=(3, 12))
    lam_true = np.array([1.0, 2.0, 0.5])
    lam, rule = multipliers_kernel(-normals.T @ lam_true, normals)
    assert rule == 0
    np.testing.assert_allclose(lam, lam_true, rtol=1e-10)
    dependent = np.vstack([normals, normals[0]])
    lam, rule = multipliers_kernel(-normals.T @ lam_true, dependent)
    assert rule == 1  # minimum norm: the load of normal 0 split over its two copies
    np.testing.assert_allclose(lam, [0.5, 2.0, 0.5, 0.5], rtol=1e-9)
    lam, rule = multipliers_kernel(normals.T @ lam_true, normals)  # pulls the wrong way
    assert rule == 2 and np.all(lam >= 0)


def test_reduced_hessian_margin_against_an_explicit_projection(rng):
    h = rng.normal(size=(12, 12))
    h = h + h.T
    normals = rng.normal(size=(4, 12))
    margin, direction = reduced_hessian_margin_kernel(h, normals)
    z = null_space(normals)
    w = np.linalg.eigvalsh(z.T @ h @ z)
    assert margin == pytest.approx(w[0], rel=1e-10, abs=1e-12)
    np.testing.assert_allclose(normals @ direction, 0.0, atol=1e-12)
    assert direction @ h @ direction == pytest.approx(w[0], rel=1e-9, abs=1e-12)
    assert is_positive_definite_kernel(z.T @ h @ z, w[0] - 1e-6)
    assert not is_positive_definite_kernel(z.T @ h @ z, w[0] + 1e-6)


def test_uniform_bend_guess_is_the_kinematic_model(any_design):
    d = any_design
    if min(len(s.cable_angles_rad) for s in d.segments) < 2:
        pytest.skip("a segment with one cable has no uniform bend")
    arr = d.arrays
    beta = np.linspace(12.0, -6.0, d.n_segments)
    gamma = np.linspace(-4.0, 5.0, d.n_segments)
    q = st.uniform_bend(d, beta, gamma)
    q_guess, ok = uniform_bend_guess_kernel(
        st.cable_lengths(d, q),
        kernel_params(d),
        arr.sub_segment.astype(np.int64),
        arr.cable_segment.astype(np.int64),
        d.n_segments,
    )
    assert ok
    np.testing.assert_allclose(q_guess, q, atol=1e-9)
    np.testing.assert_allclose(q_guess, st.solve_kinematic(d, st.cable_lengths(d, q)).q, atol=1e-9)


def _parallel_commands(design, step_deg=0.1, stop_deg=6.0):
    betas = np.arange(0.0, stop_deg + 1e-9, step_deg)
    cmds = [st.cable_lengths(design, st.uniform_bend(design, [b, b], [0, 0])) for b in betas]
    return betas, np.array(cmds)


def test_batched_sweep_equals_one_warm_solve_per_step(paper):
    """The compiled continuation of sweep() and a Python loop of warm-started solves give
    the same verified equilibria."""
    _, cmds = _parallel_commands(paper)
    res = st.sweep(paper, cmds)
    assert res.success.all() and res.stable.all() and res.warm_started[1:].all()
    previous = None
    for k, cmd in enumerate(cmds):
        eq = st.solve_statics(paper, cmd, initial=previous)
        previous = eq
        np.testing.assert_allclose(res.results[k].q, eq.q, atol=1e-9)
        np.testing.assert_allclose(res.results[k].tensions_N, eq.tensions_N, atol=1e-7)
        np.testing.assert_array_equal(res.results[k].taut, eq.taut)


def test_batched_sweep_results_pass_the_numpy_force_recursion(paper):
    """Every batched step balances in the numpy force view (tip-to-base recursion), which
    shares no code with the compiled kernels, and meets its commands."""
    _, cmds = _parallel_commands(paper, step_deg=1.0, stop_deg=30.0)
    res = st.sweep(paper, cmds)
    for eq, cmd in zip(res.results, cmds, strict=True):
        moments = joint_moments(paper, eq.q, eq.tensions_N)
        np.testing.assert_allclose(moments - eq.stop_sign * eq.stop_reactions_Nm, 0.0, atol=1e-8)
        lengths = st.cable_lengths(paper, eq.q)
        np.testing.assert_allclose(lengths[eq.taut], cmd[eq.taut], atol=1e-10)
        assert np.all(lengths[~eq.taut] <= cmd[~eq.taut] + 1e-10)
        assert np.all(eq.tensions_N >= 0) and np.all(eq.tensions_N[~eq.taut] == 0)


def test_batched_sweep_hands_a_failing_step_to_the_full_solver(paper):
    """A jump that the warm Newton step cannot verify (here: onto the antagonistic saddle
    region, where the warm start is planar) is solved by the full solver, and the sweep
    goes on from there."""
    cmds = np.array(
        [st.cable_lengths(paper, st.uniform_bend(paper, [b, -b], [0, 0])) for b in (20, 25, 30)]
    )
    res = st.sweep(paper, cmds)
    assert res.success.all() and res.stable.all()
    assert np.max(np.abs(res.results[1].gamma_deg)) > 0.1  # the stable non-planar one


def test_verify_flags_a_wrong_tension(paper):
    """The compiled check is not a rubber stamp: a tension off by 1 mN fails it."""
    eq = st.solve_statics(paper, st.straight_cable_lengths(paper))
    tensions = eq.tensions_N.copy()
    tensions[0] += 1e-3
    ev = evaluate(paper, eq.q)
    result, _ = verify(
        paper,
        eq.commanded_lengths_m,
        eq.q,
        ev,
        tensions,
        eq.taut,
        eq.stop_sign,
        eq.stop_reactions_Nm,
        st.Tolerances(),
        nit=0,
        note="",
    )
    assert not result.success and "equilibrium residual" in result.message


@pytest.mark.parametrize("name", ["parallel", "stiffness-1", "stiffness-2", "mass-tip"])
def test_fast_path_equals_the_slsqp_descent_it_skips(name):
    """The fast path (the compiled interior-point method and Newton polish from the
    uniform-bend start) and the descent it skips (the solver's "SLSQP" phase from the
    same start: SLSQP, then the Newton polish) find the same equilibria on Section 5's
    cases."""
    from serpentail.statics.active_set import build_equilibrium
    from serpentail.statics.phases import Kind, run_phase
    from serpentail.statics.start import uniform_bend_start
    from serpentail.studies import paper_study

    study = paper_study(name)
    tol = st.Tolerances()
    for d, cmd in zip(study.designs, study.lengths_m, strict=True):
        fast = st.solve_statics(d, cmd)
        lcmd = np.asarray(cmd, dtype=float)
        outcome = run_phase("SLSQP", d, lcmd, uniform_bend_start(d, lcmd))
        assert outcome.kind is Kind.CONVERGED
        cand = outcome.candidate
        full, _ = build_equilibrium(d, lcmd, cand, tol, cand.nit, cand.note)
        assert fast.success and full.success and fast.stable and full.stable
        assert fast.message == "converged (interior point)"
        assert full.message == "converged (SLSQP)"
        np.testing.assert_allclose(np.degrees(fast.q), np.degrees(full.q), atol=1e-7)
        np.testing.assert_allclose(fast.tensions_N, full.tensions_N, atol=1e-7)


def test_blas_is_single_threaded_only_inside_large_solves():
    """More than LAPACK_MIN_SIZE joints: BLAS limited to one thread for the solve, and
    restored afterwards; smaller tails leave it alone."""
    from threadpoolctl import threadpool_info

    from serpentail.kernels import blas_threads_for
    from serpentail.kernels.linalg import LAPACK_MIN_SIZE

    def blas_threads():
        return [i["num_threads"] for i in threadpool_info() if i["user_api"] == "blas"]

    before = blas_threads()
    with blas_threads_for(LAPACK_MIN_SIZE + 2):
        assert blas_threads() and all(n == 1 for n in blas_threads())
    assert blas_threads() == before
    with blas_threads_for(LAPACK_MIN_SIZE):
        assert blas_threads() == before


def test_compiled_kernels_are_found_on_disk():
    """The session start compiled the kernels (tests/conftest.py), so the CLI's
    first-run note would not be printed now."""
    from serpentail.kernels import compiled_on_disk

    assert compiled_on_disk() is True
