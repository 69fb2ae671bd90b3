"""Every analytic derivative against central finite differences.

Step ``H = 1e-6`` rad: truncation error ~ H^2 |f'''| ~ 1e-12 and round-off
~ eps |f| / H ~ 1e-10 relative to the function's magnitude, so the tolerance is
``1e-6`` relative to the largest derivative entry plus a small absolute floor.
"""

from __future__ import annotations

import numpy as np
import pytest

from serpentail import cable_jacobian, cable_lengths, potential_energy
from serpentail.model.gravity import gravity_energy
from serpentail.model.kinematics import forward_kinematics
from serpentail.model.rotations import rot_x, rot_x_derivatives, rot_y, rot_y_derivatives
from serpentail.model.springs import spring_energy, spring_lengths
from serpentail.statics.evaluation import evaluate

H = 1e-6
N_CONFIGS = 3


def fd(f, q: np.ndarray, h: float = H) -> np.ndarray:
    """Central differences of ``f`` (array-valued) at ``q``: shape ``f(q).shape + (n,)``."""
    cols = []
    for m in range(q.shape[-1]):
        e = np.zeros_like(q)
        e[m] = h
        cols.append((np.asarray(f(q + e)) - np.asarray(f(q - e))) / (2 * h))
    return np.stack(cols, axis=-1)


def assert_close_to_fd(analytic, numeric, rel=1e-6, floor=1e-9):
    analytic, numeric = np.asarray(analytic), np.asarray(numeric)
    assert analytic.shape == numeric.shape
    scale = max(float(np.max(np.abs(numeric))), 1.0e-300)
    np.testing.assert_allclose(analytic, numeric, rtol=0, atol=rel * scale + floor)


@pytest.fixture
def configs(any_design, rng, random_q):
    return any_design, random_q(any_design, rng, max_deg=35.0, size=N_CONFIGS)


def test_potential_gradient(configs):
    d, qs = configs
    for q in qs:
        ev = evaluate(d, q, order=1)
        assert ev.energy_J == pytest.approx(float(potential_energy(d, q)), rel=1e-14)
        assert_close_to_fd(ev.grad, fd(lambda x: potential_energy(d, x), q))


def test_gravity_and_spring_gradients_separately(configs):
    d, qs = configs
    for q in qs:
        _, g_grad, g_hess = gravity_energy(d, forward_kinematics(d, q), order=2)
        assert_close_to_fd(g_grad, fd(lambda x: gravity_energy(d, forward_kinematics(d, x)), q))
        assert_close_to_fd(
            g_hess, fd(lambda x: gravity_energy(d, forward_kinematics(d, x), order=1)[1], q)
        )
        _, s_grad, s_hess = spring_energy(d, q, order=2)
        assert_close_to_fd(s_grad, fd(lambda x: spring_energy(d, x), q))
        assert_close_to_fd(np.diag(s_hess), fd(lambda x: spring_energy(d, x, order=1)[1], q))


def test_potential_hessian(configs):
    d, qs = configs
    for q in qs:
        ev = evaluate(d, q, order=2)
        np.testing.assert_array_equal(ev.hess, ev.hess.T)
        assert_close_to_fd(ev.hess, fd(lambda x: evaluate(d, x, order=1).grad, q))


def test_cable_jacobian(configs):
    d, qs = configs
    for q in qs:
        jac = cable_jacobian(d, q)
        assert jac.shape == (d.n_cables, d.n_joints)
        assert_close_to_fd(jac, fd(lambda x: cable_lengths(d, x), q))
        # the compiled kernel and the numpy reference, two implementations
        np.testing.assert_allclose(evaluate(d, q, order=1).jac, jac, rtol=0, atol=1e-15)


def test_cable_jacobian_is_zero_beyond_the_cable_end(any_design, rng, random_q):
    d = any_design
    jac = cable_jacobian(d, random_q(d, rng))
    ends = d.arrays.cable_end_disk
    for c in range(d.n_cables):
        assert np.all(jac[c, 2 * ends[c] :] == 0.0)
        assert np.all(np.abs(jac[c, 0::2][: ends[c]]) > 0.0)  # every beta it spans matters


def test_cable_second_derivatives(configs, rng):
    d, qs = configs
    for q in qs:
        t = rng.uniform(0.0, 20.0, d.n_cables)
        ev = evaluate(d, q, order=2)
        cable_part = ev.lagrangian_hessian(t) - ev.hess
        assert_close_to_fd(cable_part, fd(lambda x, t=t: cable_jacobian(d, x).T @ t, q))
        np.testing.assert_allclose(cable_part, cable_part.T, atol=1e-15)


def test_spring_length_derivatives(configs):
    d, qs = configs
    for q in qs:
        length, dl, d2l = spring_lengths(d, q, order=2)
        assert length.shape == dl.shape == d2l.shape == (d.n_joints, 2)
        jac = fd(lambda x: spring_lengths(d, x)[0], q)  # (2N, 2, 2N)
        # each spring depends on its own joint only
        expected = np.zeros_like(jac)
        m = np.arange(d.n_joints)
        expected[m, :, m] = dl
        assert_close_to_fd(expected, jac)
        second = fd(lambda x: spring_lengths(d, x, order=1)[1], q)
        expected2 = np.zeros_like(second)
        expected2[m, :, m] = d2l
        assert_close_to_fd(expected2, second)


@pytest.mark.parametrize(
    ("helper", "plain"), [(rot_y_derivatives, rot_y), (rot_x_derivatives, rot_x)]
)
def test_rotation_derivative_helpers(helper, plain, rng):
    t = rng.uniform(-np.pi, np.pi, (3, 4))
    r, d1, d2 = helper(t)
    np.testing.assert_array_equal(r, plain(t))
    num1 = (plain(t + H) - plain(t - H)) / (2 * H)
    num2 = (helper(t + H)[1] - helper(t - H)[1]) / (2 * H)
    np.testing.assert_allclose(d1, num1, rtol=0, atol=1e-9)
    np.testing.assert_allclose(d2, num2, rtol=0, atol=1e-9)
    # d2R/dt2 restricted to the rotation plane is -R there (R = cos/sin of t)
    np.testing.assert_allclose(
        d2 + r, np.broadcast_to(_axis_projector(helper), r.shape), atol=1e-15
    )


def _axis_projector(helper) -> np.ndarray:
    """e e^T of the rotation axis: R + R'' = e e^T for a rotation about unit axis e."""
    e = np.array([0.0, 1.0, 0.0]) if helper is rot_y_derivatives else np.array([1.0, 0.0, 0.0])
    return np.outer(e, e)
