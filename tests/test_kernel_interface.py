"""The named interface of the compiled kernels: KernelParams is read from the design's
arrays, and every kernel result is the documented named tuple with the documented field
shapes and dtypes (serpentail.kernels.results), on the paper's design."""

from __future__ import annotations

import numpy as np
import pytest

import serpentail as st
from serpentail.kernels import KernelParams, kernel_params, results
from serpentail.kernels.check import check_kernel, finish_kernel
from serpentail.kernels.energy import evaluate_kernel, frames_kernel
from serpentail.kernels.guess import uniform_bend_guess_kernel
from serpentail.kernels.loads import loads_kernel
from serpentail.kernels.newton import (
    NEWTON_CONVERGED,
    active_set_kernel,
    guess_active_set_kernel,
    newton_kernel,
)
from serpentail.kernels.sweep import warm_sweep_kernel


@pytest.fixture(scope="module")
def case():
    """The paper's tail bent to 15 deg in both segments, its equilibrium and sizes."""
    d = st.TailDesign.paper()
    lcmd = np.ascontiguousarray(st.cable_lengths(d, st.uniform_bend(d, [15.0, 15.0], [0, 0])))
    eq = st.solve_statics(d, lcmd)
    assert eq.success
    return {
        "design": d,
        "params": kernel_params(d),
        "lcmd": lcmd,
        "eq": eq,
        "q": np.ascontiguousarray(eq.q, dtype=float),
        "taut": np.asarray(eq.taut, dtype=np.bool_),
        "stops": np.asarray(eq.stop_sign, dtype=np.int64),
        "N": d.n_subsegments,
        "C": d.n_cables,
    }


def _loads_shapes(lead=()):
    three, rot = (*lead, 3), (*lead, 3, 3)
    return {
        "base_force_N": three,
        "base_moment_Nm": three,
        "joint1_force_N": three,
        "joint1_moment_Nm": three,
        "com_m": three,
        "tip_position_m": three,
        "tip_rotation": rot,
    }


def _assert_loads(loads, lead=()):
    assert type(loads) is results.Loads
    for name, shape in _loads_shapes(lead).items():
        value = getattr(loads, name)
        assert value.shape == shape and value.dtype == np.float64, name


def _assert_fields(result, cls, shapes):
    """``result`` is a ``cls`` whose fields are exactly ``shapes``: name -> the shape of
    an array field, or the Python type of a scalar (or nested named tuple) field."""
    assert type(result) is cls
    assert cls._fields == tuple(shapes)
    for name, want in shapes.items():
        value = getattr(result, name)
        if isinstance(want, type):
            assert isinstance(value, want), (name, type(value))
        else:
            assert isinstance(value, np.ndarray) and value.shape == want, (name, value)


def test_kernel_params_fields_are_the_designs_arrays(case):
    d, p = case["design"], case["params"]
    arr = d.arrays
    assert type(p) is KernelParams
    same = {
        "hole_m": arr.hole_local_m,
        "cable_mask": arr.cable_mask.astype(float),
        "stiffness_N_per_m": arr.sub_stiffness_N_per_m,
        "preload_N": arr.sub_preload_N,
        "disk_com_offset_m": arr.disk_com_offset_m,
        "spring_parent_anchor_m": arr.spring_parent_anchor_m,
        "spring_child_anchor_m": arr.spring_child_anchor_m,
    }
    for name, want in same.items():
        got = getattr(p, name)
        assert got.dtype == np.float64 and got.flags.c_contiguous, name
        np.testing.assert_array_equal(got, want, err_msg=name)
    np.testing.assert_array_equal(p.body_mass_kg[0::2], arr.joint_center_mass_kg)
    np.testing.assert_array_equal(p.body_mass_kg[1::2], arr.disk_mass_kg)
    for name in (
        "disk_to_joint_m",
        "joint_to_disk_m",
        "spring_rest_length_m",
        "gravity_m_s2",
        "joint_limit_rad",
    ):
        assert getattr(p, name) == getattr(d, name), name
        assert type(getattr(p, name)) is float, name
    # the spring coefficients are those of the same anchors (Eq. 21 at q = 0: |u - v|^2)
    length2 = np.sum((p.spring_parent_anchor_m - p.spring_child_anchor_m) ** 2, axis=-1)
    np.testing.assert_allclose(p.spring_c0_m2 - 2 * p.spring_p_m2, length2, rtol=1e-12)


def test_kernel_params_is_cached_on_the_design(case):
    assert kernel_params(case["design"]) is case["params"]


def test_frames_and_energy(case):
    n, c, p, q = case["N"], case["C"], case["params"], case["q"]
    fr = frames_kernel(q, p.disk_to_joint_m, p.joint_to_disk_m)
    _assert_fields(
        fr,
        results.Frames,
        {
            "joint2base": (n, 3, 3),
            "disk2base": (n, 3, 3),
            "joint_center_m": (n, 3),
            "disk_center_m": (n, 3),
        },
    )
    np.testing.assert_allclose(fr.disk_center_m[-1], case["eq"].tip_position_m, atol=1e-15)
    shapes = {
        "energy_J": float,
        "grad": (2 * n,),
        "hess": (2 * n, 2 * n),
        "lengths_m": (c,),
        "jac": (c, 2 * n),
        "cable_hess_blocks": (c, n, 2, 2),
    }
    for order in (0, 1, 2):
        ev = evaluate_kernel(q, p, order)
        _assert_fields(ev, results.EnergyEval, shapes)
        # the documented zeros beyond the requested order
        assert np.any(ev.grad != 0.0) == (order >= 1)
        assert np.any(ev.hess != 0.0) == (order >= 2)
    ev = evaluate_kernel(q, p, 2)
    np.testing.assert_allclose(ev.lengths_m[case["taut"]], case["lcmd"][case["taut"]], atol=1e-9)


def test_loads_and_checks(case):
    n, c, p, q, eq = case["N"], case["C"], case["params"], case["q"], case["eq"]
    tensions = np.ascontiguousarray(eq.tensions_N, dtype=float)
    view = loads_kernel(q, tensions, p)
    _assert_fields(view, results.ForceView, {"moments_Nm": (2 * n,), "loads": results.Loads})
    _assert_loads(view.loads)

    ev = evaluate_kernel(q, p, 2)
    reactions = np.ascontiguousarray(eq.stop_reactions_Nm, dtype=float)
    chk = check_kernel(
        q, case["lcmd"], tensions, case["taut"], case["stops"], reactions,
        ev.hess, ev.cable_hess_blocks, ev.lengths_m, ev.jac, p, 1e-9,
    )  # fmt: skip
    _assert_fields(
        chk,
        results.CheckResult,
        {"residuals": (6,), "margin": float, "direction": (2 * n,), "loads": results.Loads},
    )
    _assert_loads(chk.loads)

    fin = finish_kernel(q, case["lcmd"], case["taut"], case["stops"], p, 1e-9)
    _assert_fields(
        fin,
        results.FinishResult,
        {
            "energy_J": float,
            "lengths_m": (c,),
            "tensions_N": (c,),
            "reactions_Nm": (2 * n,),
            "rule": int,
            "residuals": (6,),
            "margin": float,
            "direction": (2 * n,),
            "loads": results.Loads,
        },
    )
    _assert_loads(fin.loads)
    # the named fields are the ones the verified result reports
    np.testing.assert_allclose(fin.tensions_N, eq.tensions_N, rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(fin.loads.base_moment_Nm, eq.base_moment_Nm, atol=1e-9)
    np.testing.assert_allclose(fin.loads.joint1_force_N, eq.joint1_force_N, atol=1e-9)
    np.testing.assert_allclose(fin.loads.com_m, eq.com_m, atol=1e-12)
    assert fin.margin == pytest.approx(eq.stability_margin, rel=1e-9)


def test_newton_active_set_and_guesses(case):
    n, c, p, q = case["N"], case["C"], case["params"], case["q"]
    lcmd, taut, stops = case["lcmd"], case["taut"], case["stops"]
    nr = newton_kernel(q, taut, stops, lcmd, p, 1e-9, 1e-12, 60)
    _assert_fields(
        nr,
        results.NewtonResult,
        {"q": (2 * n,), "t_active": (int(taut.sum()),), "nit": int, "status": int, "joint": int},
    )
    assert nr.status == NEWTON_CONVERGED and nr.joint == -1

    aset = active_set_kernel(
        np.zeros(2 * n), np.zeros(c, np.bool_), np.zeros(2 * n, np.int64), lcmd, p,
        1e-9, 1e-12, 1e-9, 1e-12, 40,
    )  # fmt: skip
    _assert_fields(
        aset,
        results.ActiveSetResult,
        {"q": (2 * n,), "active": (c,), "stop_sign": (2 * n,), "ok": bool, "nit": int},
    )
    assert aset.active.dtype == np.bool_ and aset.stop_sign.dtype == np.int64

    guess = guess_active_set_kernel(q, lcmd, p, 1e-7, 1e-7, True)
    _assert_fields(guess, results.ActiveSetGuess, {"active": (c,), "stop_sign": (2 * n,)})
    assert guess.active.dtype == np.bool_ and guess.stop_sign.dtype == np.int64

    arr = case["design"].arrays
    bend = uniform_bend_guess_kernel(
        lcmd,
        p,
        np.asarray(arr.sub_segment, dtype=np.int64),
        np.asarray(arr.cable_segment, dtype=np.int64),
        case["design"].n_segments,
    )
    _assert_fields(bend, results.UniformBend, {"q": (2 * n,), "ok": bool})
    assert bend.ok


def test_warm_sweep_rows_are_the_sweep_results(case):
    d, p, n, c = case["design"], case["params"], case["N"], case["C"]
    betas = np.arange(0.0, 21.0, 5.0)
    cmds = np.array([st.cable_lengths(d, st.uniform_bend(d, [b, b], [0, 0])) for b in betas])
    first = st.solve_statics(d, cmds[0])
    tol = st.Tolerances()
    tols = np.array(
        [tol.equilibrium_Nm, tol.length_m, tol.multiplier, tol.limit_rad,
         tol.strong_multiplier, tol.stability]
    )  # fmt: skip
    out = warm_sweep_kernel(
        np.ascontiguousarray(first.q),
        np.asarray(first.taut, np.bool_),
        np.asarray(first.stop_sign, np.int64),
        np.ascontiguousarray(cmds[1:]),
        p,
        tols,
        4 * (c + 2 * n),
    )
    s = len(betas) - 1
    _assert_fields(out, results.WarmSweep, {"done": int, "steps": results.SweepSteps})
    assert out.done == s
    _assert_fields(
        out.steps,
        results.SweepSteps,
        {
            "q": (s, 2 * n),
            "taut": (s, c),
            "stop_sign": (s, 2 * n),
            "tensions_N": (s, c),
            "reactions_Nm": (s, 2 * n),
            "residuals": (s, 6),
            "margin": (s,),
            "energy_J": (s,),
            "lengths_m": (s, c),
            "rule": (s,),
            "nit": (s,),
            "loads": results.Loads,
        },
    )
    _assert_loads(out.steps.loads, lead=(s,))
    # sweep() reads every row by name into the step's result
    swept = st.sweep(d, cmds)
    assert swept.warm_started[1:].all()
    for k, r in enumerate(swept.results[1:]):
        np.testing.assert_array_equal(r.q, out.steps.q[k])
        np.testing.assert_array_equal(r.tensions_N, out.steps.tensions_N[k])
        np.testing.assert_array_equal(r.cable_lengths_m, out.steps.lengths_m[k])
        assert r.energy_J == out.steps.energy_J[k]
        assert r.stability_margin == out.steps.margin[k]
        for name in _loads_shapes():
            np.testing.assert_array_equal(
                getattr(r, name), getattr(out.steps.loads, name)[k], err_msg=name
            )
