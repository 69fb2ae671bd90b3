"""Property-based tests (hypothesis): random valid tails and random commands.

For every generated case exactly one of two things may happen:

* ``solve_statics`` returns ``success = True`` and the result passes an independent
  re-check (:func:`assert_equilibrium_checks_out`): moment balance through the force
  recursion, stationarity through the energy gradient, cable lengths through world-frame
  hole positions, complementarity, signs and limits;
* or it returns ``success = False`` with a documented ``status``, and ``require_success``
  raises the matching documented exception.

Any other exception, or a success that fails the re-check, fails the test.  The TOML
loader gets random bytes and mutated valid files and may only raise ``DesignError``.

Runs are reproducible (``derandomize=True``, no example database) and bounded
(``max_examples``); ``deadline=None`` because one solve takes 0.03 to 2 s.
"""

from __future__ import annotations

import math
import warnings

import numpy as np
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

import serpentail as sp
from serpentail.design.files import dump_design, loads_design
from serpentail.model.cables import cable_lengths_from_holes
from serpentail.statics.equilibrium import STATUSES
from serpentail.statics.evaluation import evaluate

# On a failure, hypothesis' pytest plugin imports libcst (when installed) to write a patch;
# that import raises a DeprecationWarning, which filterwarnings = error turns into an
# INTERNALERROR that hides the failing example.  Import it once here, warning ignored.
with warnings.catch_warnings():
    warnings.simplefilter("ignore", DeprecationWarning)
    try:
        import hypothesis.extra._patching  # noqa: F401
    except ImportError:  # pragma: no cover - libcst not installed
        pass

#: Settings shared by every property: reproducible, bounded, no time limit per example.
FIXED = {
    "derandomize": True,
    "database": None,
    "deadline": None,
    "suppress_health_check": [HealthCheck.too_slow, HealthCheck.data_too_large],
}

#: The exception raised by require_success for each failure status.
ERROR_OF_STATUS = {
    "infeasible": sp.InfeasibleCommandError,
    "not_converged": sp.ConvergenceError,
    "singular": sp.SingularSystemError,
    "unstable": sp.UnstableEquilibriumError,
}

#: Slack of the independent re-check over the solver's own tolerances: the energy view
#: and the world-frame cable lengths round differently from the solver's own route.
MOMENT_ATOL_NM = 2e-8
LENGTH_ATOL_M = 1e-9


# --------------------------------------------------------------------------- the re-check
def assert_equilibrium_checks_out(design: sp.TailDesign, eq: sp.StaticEquilibrium) -> None:
    """Everything a successful result promises, recomputed from outside the solver."""
    assert eq.success and eq.status == "ok", eq.message
    lcmd = eq.commanded_lengths_m
    lim = design.joint_limit_rad
    t, taut, sign, mu = eq.tensions_N, eq.taut, eq.stop_sign, eq.stop_reactions_Nm
    assert np.all(np.isfinite(eq.q)) and np.all(np.isfinite(t)) and np.all(np.isfinite(mu))
    # cable lengths along the world-frame hole positions (Eqs. 5-8 literally)
    lengths = cable_lengths_from_holes(design, eq.q)
    np.testing.assert_allclose(eq.cable_lengths_m, lengths, rtol=0, atol=LENGTH_ATOL_M)
    # complementarity: taut cables at their command with T >= 0, slack ones shorter, T = 0
    assert np.all(t >= 0.0)
    np.testing.assert_array_equal(t[~taut], 0.0)
    np.testing.assert_allclose(lengths[taut], lcmd[taut], rtol=0, atol=LENGTH_ATOL_M)
    assert np.all(lengths[~taut] <= lcmd[~taut] + LENGTH_ATOL_M)
    # joints within range; those on a stop exactly at it, pushed back by a reaction >= 0
    free = sign == 0
    assert np.all(np.abs(eq.q[free]) <= lim + 1e-12)
    np.testing.assert_array_equal(eq.q[~free], sign[~free] * lim)
    assert np.all(mu >= 0.0)
    np.testing.assert_array_equal(mu[free], 0.0)
    # moment balance, force view (Eq. 10 through the tip-to-base recursion)
    moments = sp.joint_moments(design, eq.q, t)
    np.testing.assert_allclose(moments - sign * mu, 0.0, rtol=0, atol=MOMENT_ATOL_NM)
    # stationarity, energy view: grad V + J^T T + sign * mu = 0
    ev = evaluate(design, eq.q, order=1)
    np.testing.assert_allclose(ev.grad + ev.jac.T @ t + sign * mu, 0.0, rtol=0, atol=MOMENT_ATOL_NM)
    assert eq.stable and eq.stability_margin > 0  # require_stable is the default
    energy = float(sp.potential_energy(design, eq.q))
    assert math.isclose(eq.energy_J, energy, rel_tol=1e-12, abs_tol=1e-15)


def assert_verified_or_documented(design: sp.TailDesign, eq: sp.StaticEquilibrium) -> str:
    """Either a re-checked success, or a documented failure; returns the status."""
    assert isinstance(eq, sp.StaticEquilibrium)
    assert eq.status in STATUSES
    if eq.success:
        assert_equilibrium_checks_out(design, eq)
        assert sp.require_success(eq) is eq
        return "ok"
    assert eq.status != "ok"
    assert eq.message and len(eq.message.splitlines()) == 1
    error = ERROR_OF_STATUS[eq.status]
    try:
        sp.require_success(eq)
    except error as exc:
        assert exc.kind == eq.status
        assert exc.iterations == eq.nit and exc.residuals is not None and exc.hint
        if eq.status == "infeasible":
            assert exc.cables and len(exc.shortfall_mm) == len(exc.cables)
            assert all(s > 0 for s in exc.shortfall_mm)
            nearest = exc.nearest_feasible_lengths_m
            assert np.all(nearest >= eq.commanded_lengths_m)
            # the nearest command is met by the least-violation configuration
            at_q = cable_lengths_from_holes(design, eq.infeasibility.q)
            assert np.all(at_q <= nearest + LENGTH_ATOL_M)
    else:  # pragma: no cover - require_success must raise
        raise AssertionError(f"require_success did not raise for status {eq.status}")
    return eq.status


# --------------------------------------------------------------------------- strategies
def _log_uniform(low: float, high: float):
    return st.floats(math.log(low), math.log(high)).map(math.exp)


@st.composite
def cable_angles(draw, n_cables: int) -> tuple[float, ...]:
    """``n_cables`` hole angles [rad], at least 5 deg apart: distinct 10-deg slots, each
    jittered by up to 5 deg, the whole pattern turned by a random offset."""
    slots = draw(st.lists(st.integers(0, 35), min_size=n_cables, max_size=n_cables, unique=True))
    jitter = draw(st.lists(st.floats(0.0, 5.0), min_size=n_cables, max_size=n_cables))
    offset = draw(st.floats(0.0, 360.0))
    return tuple(math.radians(offset + 10.0 * s + j) for s, j in zip(slots, jitter, strict=True))


@st.composite
def designs(draw, max_segments: int = 4, max_subsegments: int = 8) -> sp.TailDesign:
    """A random valid tail in realistic ranges (the ranges of the issue, and buildable)."""
    mm, g = 1e-3, 1e-3
    n_seg = draw(st.integers(1, max_segments))
    a = draw(st.floats(20.0, 60.0)) * mm
    b = draw(st.floats(20.0, 60.0)) * mm
    dj = draw(st.floats(0.0, 8.0)) * mm
    dd = draw(st.floats(0.0, 8.0)) * mm
    limit = math.radians(draw(st.floats(15.0, 60.0)))
    # the holes must clear the neighbouring disk at the joint limit (design.check_geometry)
    phi = math.acos(math.cos(limit) ** 2)
    r_max = (min(a + b * math.cos(phi), b + a * math.cos(phi)) - 1e-3) / math.sin(phi)
    hole = draw(st.floats(10.0, 45.0)) * mm
    hole = min(hole, 0.9 * r_max)
    spring_r = draw(st.floats(0.1, 0.5)) * hole
    straight = min(a, b) - dd - dj  # shortest straight spring
    rest = draw(st.floats(0.5, 1.0)) * straight
    segments = []
    for _ in range(n_seg):
        n_cab = draw(st.integers(2, 5))
        segments.append(
            sp.Segment(
                draw(st.integers(1, max_subsegments)),
                draw(cable_angles(n_cab)),
                draw(_log_uniform(500.0, 2e4)),
                draw(st.floats(0.0, 2.0)),
                draw(st.one_of(st.none(), st.floats(10.0, 150.0).map(lambda x: x * g))),
            )
        )
    return sp.TailDesign(
        segments=tuple(segments),
        disk_to_joint_m=a,
        joint_to_disk_m=b,
        hole_radius_m=hole,
        spring_radius_m=spring_r,
        spring_joint_offset_m=dj,
        spring_disk_offset_m=dd,
        spring_rest_length_m=rest,
        disk_mass_kg=draw(st.floats(10.0, 150.0)) * g,
        tip_disk_mass_kg=draw(st.floats(5.0, 100.0)) * g,
        joint_center_mass_kg=draw(st.floats(2.0, 30.0)) * g,
        disk_com_offset_m=draw(st.floats(0.0, 10.0)) * mm,
        tip_com_offset_m=draw(st.floats(0.0, 10.0)) * mm,
        joint_limit_rad=limit,
        gravity_m_s2=draw(st.sampled_from([0.0, 9.81, 1.62, 20.0])),
        name="hypothesis",
    )


@st.composite
def commands(draw, design: sp.TailDesign) -> np.ndarray:
    """Commanded lengths [m]: a uniform bend within the limits, such a bend with every
    cable moved by up to 3 mm, straight lengths scaled cable by cable (often infeasible),
    or straight lengths plus slack."""
    n_seg, n_cab = design.n_segments, design.n_cables
    lim_deg = math.degrees(design.joint_limit_rad)
    kind = draw(st.sampled_from(["bend", "perturbed", "scaled", "slack"]))
    straight = sp.straight_cable_lengths(design)
    if kind in ("bend", "perturbed"):
        angle = st.floats(-0.9 * lim_deg, 0.9 * lim_deg)
        beta = draw(st.lists(angle, min_size=n_seg, max_size=n_seg))
        gamma = draw(st.lists(angle, min_size=n_seg, max_size=n_seg))
        lengths = sp.cable_lengths(design, sp.uniform_bend(design, beta, gamma))
        if kind == "perturbed":
            shift = draw(st.lists(st.floats(-3.0, 3.0), min_size=n_cab, max_size=n_cab))
            lengths = lengths + np.array(shift) * 1e-3
        return lengths
    if kind == "scaled":
        factors = draw(st.lists(st.floats(0.85, 1.05), min_size=n_cab, max_size=n_cab))
        return straight * np.array(factors)
    return straight + draw(st.floats(0.0, 20.0)) * 1e-3


# --------------------------------------------------------------------------- properties
@settings(max_examples=60, **FIXED)
@given(data=st.data())
def test_random_design_and_command_verified_or_documented(data):
    design = data.draw(designs(), label="design")
    lengths = data.draw(commands(design), label="lengths_m")
    eq = sp.solve_statics(design, lengths)
    event(f"status {assert_verified_or_documented(design, eq)}")
    event(f"{design.n_segments} segments")


@settings(max_examples=15, **FIXED)
@given(data=st.data())
def test_warm_start_along_a_small_step_verified_or_documented(data):
    """A sweep step: the solve from the previous result is held to the same standard."""
    design = data.draw(designs(max_segments=2, max_subsegments=4), label="design")
    lengths = data.draw(commands(design), label="lengths_m")
    first = sp.solve_statics(design, lengths)
    assert_verified_or_documented(design, first)
    step = np.array(data.draw(st.lists(st.floats(-0.5, 0.5), min_size=len(lengths),
                                       max_size=len(lengths)), label="step_mm")) * 1e-3  # fmt: skip
    second = sp.solve_statics(design, lengths + step, initial=first)
    assert_verified_or_documented(design, second)


@settings(max_examples=15, **FIXED)
@given(data=st.data())
def test_batched_sweep_steps_verified_or_documented(data):
    """sweep()'s compiled continuation on random tails: every step is re-checked from
    outside the solver, whichever path (batched kernel or solve_statics) produced it."""
    design = data.draw(designs(max_segments=3, max_subsegments=6), label="design")
    start = data.draw(commands(design), label="lengths_m")
    step = np.array(data.draw(st.lists(st.floats(-0.3, 0.3), min_size=len(start),
                                       max_size=len(start)), label="step_mm")) * 1e-3  # fmt: skip
    cmds = start + np.arange(12)[:, None] * step
    result = sp.sweep(design, cmds)
    for eq in result.results:
        assert_verified_or_documented(design, eq)
    event(f"{int(result.warm_started.sum())} of 12 steps warm")


@settings(max_examples=25, **FIXED)
@given(design=designs(max_segments=3, max_subsegments=3))
def test_random_design_round_trips_through_toml(design):
    """Every generated design is accepted by the file format and loads back equal."""
    assert loads_design(dump_design(design)) == design


# --------------------------------------------------------------------------- TOML fuzzing
PAPER_TEXT = dump_design(sp.TailDesign.paper())


def _check_loader(data: bytes) -> None:
    try:
        design = loads_design(data, source="fuzz.toml")
    except sp.DesignError as exc:
        message = str(exc)
        assert message and len(message.splitlines()) == 1
    else:
        assert isinstance(design, sp.TailDesign)


@settings(max_examples=300, **FIXED)
@given(data=st.binary(max_size=400))
def test_random_bytes_only_raise_design_error(data):
    _check_loader(data)


TOKENS = ["0", "-1", "1e400", "nan", "inf", "true", '"x"', "[]", "{}", "[1, 2]", "1979-05-27",
          "[[segments]]", "[geometry]", "=", '"', "0.034", "40000", "-0.0", "1e-9"]  # fmt: skip


@st.composite
def mutated_paper_files(draw) -> bytes:
    """The paper's file with one to three line edits: a value replaced, a line deleted,
    duplicated, or spliced with a token or random text."""
    lines = PAPER_TEXT.split("\n")
    for _ in range(draw(st.integers(1, 3))):
        i = draw(st.integers(0, len(lines) - 1))
        op = draw(st.sampled_from(["value", "delete", "duplicate", "insert", "text"]))
        if op == "value" and "=" in lines[i]:
            key = lines[i].split("=", 1)[0]
            lines[i] = f"{key}= {draw(st.sampled_from(TOKENS))}"
        elif op == "delete":
            del lines[i]
        elif op == "duplicate":
            lines.insert(i, lines[i])
        elif op == "insert":
            pos = draw(st.integers(0, len(lines[i])))
            token = draw(st.sampled_from(TOKENS))
            lines[i] = lines[i][:pos] + token + lines[i][pos:]
        else:
            lines[i] = draw(st.text(max_size=30))
        if not lines:
            lines = [""]
    return "\n".join(lines).encode("utf-8", "surrogatepass")


@settings(max_examples=300, **FIXED)
@given(data=mutated_paper_files())
def test_mutated_design_files_only_raise_design_error(data):
    _check_loader(data)
