"""Shared fixtures of the physics test suite: the paper's tail and a few other designs.

Designs are frozen (immutable) dataclasses, so the design fixtures are session-scoped.
Random numbers always come from a local ``np.random.default_rng(seed)``; nothing seeds
the global generator.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from serpentail import Segment, TailDesign


def pytest_sessionstart(session):
    """Compile the numba kernels (or load them from the disk cache) before any test, so
    that no test's output depends on whether it ran first (the CLI prints a note while
    it compiles)."""
    import serpentail as st

    d = TailDesign.paper()
    cmds = [st.cable_lengths(d, st.uniform_bend(d, [b, b], [0, 0])) for b in (0.0, 0.1, 0.2)]
    st.sweep(d, cmds)
    st.solve_statics(d, [0.18, 0.24, 0.24, 0.42, 0.48, 0.48])  # infeasible: the slow phases


#: Seed of the ``rng`` fixture.
SEED = 20240611


def make_one_segment() -> TailDesign:
    """One segment of 4 subsegments and 3 cables at 0, 120 and 240 deg (paper geometry)."""
    seg = Segment(4, tuple(math.radians(a) for a in (0.0, 120.0, 240.0)), 6000.0, 0.0)
    return TailDesign.paper().replace(segments=(seg,), name="one segment, 4 subsegments")


def make_three_segment() -> TailDesign:
    """Three segments (2, 3, 2 subsegments) with irregular cable angles.

    Segment 2 has four cables and its own disk mass; every segment has a non-zero spring
    preload, and the whole disks have their COM 2 mm from the disk center toward the base.
    """
    deg = math.radians
    segs = (
        Segment(2, (deg(10.0), deg(135.0), deg(250.0)), 6000.0, 1.5),
        Segment(
            3, (deg(45.0), deg(100.0), deg(200.0), deg(290.0)), 4000.0, 0.8, disk_mass_kg=0.045
        ),
        Segment(2, (deg(-30.0), deg(80.0), deg(170.0)), 2000.0, 0.3),
    )
    return TailDesign.paper().replace(segments=segs, disk_com_offset_m=0.002, name="three segments")


def make_paper_five() -> TailDesign:
    """The paper's tail with five subsegments in each segment."""
    return (
        TailDesign.paper()
        .replace_segment(0, subsegments=5)
        .replace_segment(1, subsegments=5)
        .replace(name="paper, 5 + 5 subsegments")
    )


@pytest.fixture(scope="session")
def paper() -> TailDesign:
    return TailDesign.paper()


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(SEED)


@pytest.fixture(scope="session")
def one_segment() -> TailDesign:
    return make_one_segment()


@pytest.fixture(scope="session")
def three_segment() -> TailDesign:
    return make_three_segment()


@pytest.fixture(scope="session")
def paper_five() -> TailDesign:
    return make_paper_five()


#: Names of the design fixtures, for ``request.getfixturevalue`` parametrisation.
ALL_DESIGNS = ("paper", "one_segment", "three_segment", "paper_five")


@pytest.fixture(params=ALL_DESIGNS)
def any_design(request) -> TailDesign:
    """Each of the fixture designs in turn."""
    return request.getfixturevalue(request.param)


def _random_q(design: TailDesign, rng: np.random.Generator, max_deg: float = 35.0, size=()):
    """Random joint vector(s) uniform in ``[-max_deg, max_deg]`` deg, returned in rad."""
    shape = tuple(np.atleast_1d(size)) if size != () else ()
    return np.radians(rng.uniform(-max_deg, max_deg, size=shape + (design.n_joints,)))


@pytest.fixture(scope="session")
def random_q():
    """``random_q(design, rng, max_deg=35, size=())``: random joint angles [rad]."""
    return _random_q


def planar_saddle(design: TailDesign, lengths_m: np.ndarray):
    """The planar equilibrium of a mirror-symmetric command (a saddle for the antagonistic
    25 deg command), as a verified result.

    Reached by a descent that keeps the mirror symmetry: the solver's "SLSQP" phase alone
    (SLSQP from the symmetric uniform-bend start, then the Newton polish, which converges
    at once); the solver's own Newton iteration from that start leaves the mirror plane
    along the negative curvature and goes to the stable equilibrium directly.
    """
    from serpentail.statics.active_set import build_equilibrium
    from serpentail.statics.equilibrium import Tolerances
    from serpentail.statics.phases import Kind, run_phase
    from serpentail.statics.start import uniform_bend_start

    lengths_m = np.asarray(lengths_m, dtype=float)
    outcome = run_phase("SLSQP", design, lengths_m, uniform_bend_start(design, lengths_m))
    if outcome.kind is not Kind.CONVERGED:
        raise AssertionError(f"no planar equilibrium found: {outcome.reason}")
    cand = outcome.candidate
    return build_equilibrium(design, lengths_m, cand, Tolerances(), cand.nit, "planar")[0]
