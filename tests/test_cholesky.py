"""The Newton step's KKT solve on the augmented Hessian's Cholesky factor, and its reduced
Hessian on the constraints' null space.

Against an independent dense solve (numpy's LU) of the same KKT system, on both sides
of the size where the factor comes from LAPACK instead of the inline loops, with and
without active constraints; the factor's positive-definiteness verdict against the
eigenvalues and against :func:`is_positive_definite_kernel`; and the fall-back signal
when the constraint normals are dependent.
"""

from __future__ import annotations

import numpy as np
import pytest

from serpentail.kernels.cholesky import augmented_kkt_solve_kernel, cholesky_kernel
from serpentail.kernels.linalg import LAPACK_MIN_SIZE, is_positive_definite_kernel


def _system(rng, n, m):
    """A KKT system whose Hessian is positive definite on the constraints' null space
    only (indefinite as a whole when m > 0), the augmented factor and the weight."""
    a = rng.normal(size=(n, n))
    jac = rng.normal(size=(m, n))
    hl = a @ a.T / n + 0.05 * np.eye(n)
    if m:  # make hl indefinite along the constraint normals: J^T J terms cure that
        hl -= 0.5 * jac.T @ jac / np.max(np.sum(jac**2, axis=1))
    rows = np.max(np.sum(jac**2, axis=1)) if m else 0.0
    sigma = 10.0 * np.max(np.abs(np.diag(hl))) / rows if m else 0.0
    floor = 1e-8 * max(1.0, np.max(np.abs(np.diag(hl))))
    ok, ell = cholesky_kernel(hl + sigma * jac.T @ jac, floor)
    return hl, jac, sigma, ok, ell


@pytest.mark.parametrize(
    "n, m", [(1, 0), (6, 0), (6, 2), (30, 4), (LAPACK_MIN_SIZE + 5, 3), (90, 6)]
)
def test_kkt_solve_matches_a_dense_lu_solve(n, m):
    rng = np.random.default_rng(n * 10 + m)
    hl, jac, sigma, ok, ell = _system(rng, n, m)
    assert ok
    b1, b2 = rng.normal(size=n), rng.normal(size=m)
    step, clean = augmented_kkt_solve_kernel(hl, jac, ell, sigma, b1, b2)
    kkt = np.block([[hl, jac.T], [jac, np.zeros((m, m))]])
    reference = np.linalg.solve(kkt, np.concatenate([b1, b2]))
    assert clean
    np.testing.assert_allclose(step, reference, rtol=0, atol=1e-10 * np.max(np.abs(reference)))
    # and it is a solution: the residual of the exact system is at round-off
    resid = kkt @ step - np.concatenate([b1, b2])
    assert np.max(np.abs(resid)) <= 1e-10 * (np.max(np.abs(kkt)) * np.max(np.abs(step)))


@pytest.mark.parametrize("n", [5, 20, LAPACK_MIN_SIZE + 1, 70])
def test_cholesky_verdict_is_that_of_the_eigenvalues_and_the_pd_test(n):
    rng = np.random.default_rng(n)
    a = rng.normal(size=(n, n))
    sym = a @ a.T / n
    low = float(np.linalg.eigvalsh(sym)[0])
    for floor in (0.5 * low, 2.0 * low + 1e-3):
        ok, ell = cholesky_kernel(sym, floor)
        assert ok == (low > floor) == is_positive_definite_kernel(sym, floor)
        if ok:  # the factor reproduces the shifted matrix
            np.testing.assert_allclose(ell @ ell.T, sym - floor * np.eye(n), atol=1e-12 * n)
            assert np.all(np.triu(ell, 1) == 0.0)


def test_dependent_normals_ask_for_the_lu_fallback():
    rng = np.random.default_rng(3)
    n = 12
    row = rng.normal(size=n)
    jac = np.vstack([row, 2.0 * row])  # the same constraint twice: a singular Schur block
    a = rng.normal(size=(n, n))
    hl = a @ a.T / n + 0.1 * np.eye(n)
    sigma = 10.0 * np.max(np.diag(hl)) / np.max(np.sum(jac**2, axis=1))
    ok, ell = cholesky_kernel(hl + sigma * jac.T @ jac, 1e-8)
    assert ok
    _, clean = augmented_kkt_solve_kernel(hl, jac, ell, sigma, rng.normal(size=n), np.ones(2))
    assert not clean


@pytest.mark.parametrize(
    "n, m", [(10, 2), (LAPACK_MIN_SIZE + 5, 0), (LAPACK_MIN_SIZE + 5, 3), (90, 6)]
)
def test_reduced_hessian_has_the_eigenvalues_of_the_projection_on_the_null_space(n, m):
    """The inertia correction's reduced Hessian (Householder reflections from both sides
    above LAPACK_MIN_SIZE) against scipy's null space basis and two explicit products:
    the same matrix in another orthonormal basis, so the same eigenvalues."""
    from scipy.linalg import null_space

    from serpentail.kernels.newton import _reduced_hessian

    rng = np.random.default_rng(n + m)
    a = rng.normal(size=(n, n))
    hl = a + a.T
    jac = rng.normal(size=(m, n))
    reduced = _reduced_hessian(hl, jac)
    z = null_space(jac) if m else np.eye(n)
    assert reduced.shape == (n - m, n - m)
    np.testing.assert_allclose(reduced, reduced.T, atol=1e-12 * n)
    np.testing.assert_allclose(
        np.linalg.eigvalsh(reduced), np.linalg.eigvalsh(z.T @ hl @ z), atol=1e-11 * n
    )
