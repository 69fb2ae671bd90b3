"""The claims of the paper's Section 5, each checked against a run of the studies.

Every claim carries the paper's statement and printed value; "ours" and the verdict are
computed here from the sweep results handed in (nothing is typed in by hand).  Where a
claim does not hold, ``reason`` gives the physical explanation; it is shown only then.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass

import numpy as np

from ..model.cables import cable_lengths
from ..model.kinematics import forward_kinematics
from ..sweep import SweepResult

__all__ = ["Claim", "section5_claims"]


@dataclass(frozen=True)
class Claim:
    """One claim of Section 5 and how it fares.

    Attributes
    ----------
    where : str
        Section and figure, e.g. ``"5.1, Fig. 4"``.
    claim : str
        The paper's statement, paraphrased.
    paper : str
        The paper's value or statement as printed.
    ours : str
        What serpentail computes (numbers from the run).
    verdict : str
        ``"holds"`` or ``"differs"``.
    reason : str
        The physical reason for a difference ("" when the claim holds).
    """

    where: str
    claim: str
    paper: str
    ours: str
    verdict: str
    reason: str


def _fmt(values, digits=2, unit="") -> str:
    return ", ".join(f"{v:.{digits}f}" for v in np.asarray(values, float)) + unit


def _second_order_sum_deg(design, q_segment: np.ndarray) -> float:
    """Second-order estimate of the beta sum that keeps a theta = 0 cable's length [deg]."""
    a, b = design.disk_to_joint_m, design.joint_to_disk_m
    c = a * b / (2 * (a + b))
    beta = q_segment[0::2]
    return float(np.degrees(-c / design.hole_radius_m * np.sum(beta**2)))


def _length_solve_deg(res, joint: int, others: dict[int, float]) -> float:
    """Angle of ``joint`` [deg] that keeps cable 1-1 at its command, other joints as given."""
    from scipy.optimize import brentq

    d = res.design

    def misfit(x):
        q = res.q.copy()
        for m, v in others.items():
            q[m] = v
        q[joint] = x
        return cable_lengths(d, q)[0] - res.commanded_lengths_m[0]

    return float(np.degrees(brentq(misfit, -np.pi / 2, np.pi / 2, xtol=1e-14)))


def _deviation_deg(r: SweepResult) -> np.ndarray:
    """(S,) largest |static - kinematic| joint angle of each step [deg]."""
    return np.degrees(np.max(np.abs(r.q - r.kinematic_q), axis=1))


def _claim(where, claim, paper, ours, holds, reason) -> Claim:
    return Claim(
        where, claim, paper, ours, "holds" if holds else "differs", "" if holds else reason
    )


def _baseline(ex) -> list[Claim]:
    r = ex["parallel"]
    t11, t22, t23 = r.tension("1-1")[0], r.tension("2-2")[0], r.tension("2-3")[0]
    return [
        _claim(
            "5.1",
            "Baseline (straight cable lengths): tension of cable 1-1",
            "14.36 N",
            f"{t11:.4f} N",
            abs(t11 - 14.36) <= 0.01,
            "",
        ),
        _claim(
            "5.1",
            "Baseline: tensions of cables 2-2 and 2-3",
            "1.89 N each",
            f"{t22:.4f} N and {t23:.4f} N",
            abs(t22 - 1.89) <= 0.005 and abs(t23 - 1.89) <= 0.005,
            "",
        ),
    ]


def _parallel(ex) -> list[Claim]:
    r = ex["parallel"]
    b0 = r.results[0]
    beta = b0.beta_deg
    n1 = b0.design.segments[0].subsegments
    tip_x = b0.tip_position_m[0] * 1e3
    sums = beta[:n1].sum(), beta[n1:].sum()
    dev = _deviation_deg(r)
    t11 = r.tension("1-1")
    k_peak = int(np.argmax(t11))
    rises = np.all(np.diff(t11[: k_peak + 1]) > 0)
    falls = np.all(np.diff(t11[k_peak:]) < 0)
    com_z = np.array([s.com_m[2] for s in r.results]) * 1e3
    k_com = int(np.argmax(com_z))
    tip_axis_z = np.array([s.tip_rotation[2, 2] for s in r.results])
    back = np.flatnonzero(tip_axis_z < 0)
    t22 = r.tension("2-2")
    vals = r.values
    return [
        _claim(
            "5.1, Fig. 3",
            "At kinematic beta = 0 the static tail sags significantly",
            "significant sag",
            f"tip at x = {tip_x:.1f} mm (straight: 0 mm), joints beta = [{_fmt(beta, 1)}] deg",
            tip_x < -0.1 * b0.tip_position_m[2] * 1e3,
            "",
        ),
        _claim(
            "5.1, Fig. 3",
            "At beta = 0: beta_1 < 0, beta_3 > 0, and each segment's joint angles sum to "
            "about zero",
            "beta_1 < 0 < beta_3; sums ~ 0",
            f"beta_1 = {beta[0]:.2f} deg, beta_3 = {beta[n1 - 1]:.2f} deg; sums "
            f"{sums[0]:.2f} and {sums[1]:.2f} deg",
            beta[0] < 0 < beta[n1 - 1]
            and all(
                abs(s) < 0.25 * np.max(np.abs(part))
                for s, part in zip(sums, (beta[:n1], beta[n1:]), strict=True)
            ),
            "Bending either way shortens a cable's path by the same second-order amount: "
            "per subsegment dL = -r_h beta cos(theta) - c beta^2 with c = ab / (2 (a + b)) "
            "(a, b the link lengths).  A cable held at its straight length therefore needs "
            "a negative sum, about -c / r_h * sum(beta^2) = "
            f"{_second_order_sum_deg(b0.design, b0.q[: 2 * n1]):.2f} deg for segment 1 "
            "(cable 1-1, theta = 0).  The taut cables of segment 2 (2-2, 2-3) sit at "
            "+-60 deg, half the lever arm, so its sum is more negative still.  The "
            "paper notes the asymmetry but calls the sum about zero.",
        ),
        _claim(
            "5.1, Fig. 3",
            "As the cable displacements grow, the static shape approaches the kinematic one",
            "closer with larger displacement",
            f"max |static - kinematic| = [{_fmt(dev, 1)}] deg at beta = [{_fmt(vals, 0)}] deg",
            dev[-1] < dev[0] and np.all(np.diff(dev[int(np.argmax(dev)) :]) < 0),
            "The deviation first grows (up to the peak of T_1-1) before it shrinks.",
        ),
        _claim(
            "5.1, Fig. 3",
            "The tail is almost fully extended at 10 deg; from 15 deg its center of mass "
            "moves toward the base",
            "COM moves back after 10 deg",
            f"COM z = [{_fmt(com_z, 1)}] mm; furthest at beta = {vals[k_com]:.0f} deg",
            vals[k_com] == 10.0 and np.all(np.diff(com_z[k_com:]) < 0),
            "",
        ),
        _claim(
            "5.1, Fig. 4",
            "T_1-1 increases until kinematic beta = 15 deg, then decreases",
            "peak at 15 deg",
            f"T_1-1 = [{_fmt(t11)}] N; peak at {vals[k_peak]:.0f} deg",
            vals[k_peak] == 15.0 and rises and falls,
            "",
        ),
        _claim(
            "5.1, Fig. 3/4",
            "Between 15 and 20 deg the tip bends back over the tail",
            "between 15 and 20 deg",
            "tip disk axis first points back toward the base (z < 0) at beta = "
            + (f"{vals[back[0]]:.0f} deg" if len(back) else "never"),
            len(back) > 0 and vals[back[0]] == 20.0,
            "",
        ),
        _claim(
            "5.1",
            "Cables 2-2 and 2-3 follow a profile of similar shape to T_1-1",
            "similar shape",
            f"T_2-2 = T_2-3 = [{_fmt(t22)}] N; peak at {vals[int(np.argmax(t22))]:.0f} deg",
            int(np.argmax(t22)) == k_peak,
            "",
        ),
    ]


def _antagonistic(ex) -> list[Claim]:
    r, rp = ex["antagonistic"], ex["parallel"]
    vals = r.values
    dev, dev_p = _deviation_deg(r), _deviation_deg(rp)
    t21, t22, t23 = r.tension("2-1"), r.tension("2-2"), r.tension("2-3")
    zero = np.flatnonzero((t22 <= 1e-9) & (t23 <= 1e-9))
    engage = np.flatnonzero(t21 > 1e-9)
    slack_all = np.flatnonzero((t21 <= 1e-9) & (t22 <= 1e-9) & (t23 <= 1e-9))
    bad = np.flatnonzero(~(r.planar & r.stable))
    low = np.flatnonzero((vals > 0) & (vals <= 15.0))
    return [
        _claim(
            "5.1, Fig. 5",
            "Antagonistic bending: low actuation sags, larger actuation approaches the "
            "kinematic shape",
            "closer with larger displacement",
            f"max |static - kinematic| = [{_fmt(dev, 1)}] deg",
            dev[-1] < dev[0],
            "",
        ),
        _claim(
            "5.1, Fig. 5",
            "Even at low actuation, antagonistic shapes are closer to the kinematic ones "
            "than parallel ones (segment 2 bends with gravity)",
            "more accurate at low actuation",
            f"max deviation at beta = [{_fmt(vals[low], 0)}] deg, antagonistic vs parallel: "
            f"[{_fmt(dev[low], 1)}] vs [{_fmt(dev_p[low], 1)}] deg",
            bool(np.all(dev[low] < dev_p[low])),
            "",
        ),
        _claim(
            "5.1, Fig. 6",
            "Between 10 and 15 deg cables 2-2 and 2-3 drop to zero tension",
            "between 10 and 15 deg",
            "both zero from beta = " + (f"{vals[zero[0]]:.0f} deg" if len(zero) else "never"),
            len(zero) > 0 and vals[zero[0]] == 15.0,
            "",
        ),
        _claim(
            "5.1, Fig. 6",
            "... and cable 2-1 engages there (between 10 and 15 deg)",
            "2-1 engages between 10 and 15 deg",
            (
                "2-1 first taut at beta = "
                + (f"{vals[engage[0]]:.0f} deg" if len(engage) else "never")
            )
            + (
                f"; all segment-2 cables slack at beta = [{_fmt(vals[slack_all], 0)}] deg"
                if len(slack_all)
                else ""
            ),
            len(engage) > 0 and vals[engage[0]] == 15.0,
            "Cables are unilateral: after 2-2/2-3 go slack the springs of segment 2 alone "
            "hold its shape, and 2-1 only tightens once the commanded bend exceeds what "
            "gravity and the springs produce.  The paper's (M, phi) formulation always "
            "has one non-zero pull per segment, so it cannot show a fully slack segment.",
        ),
        _claim(
            "5.1, Fig. 5",
            "The static configurations are planar (the paper draws side views only)",
            "planar",
            "non-planar or unstable-planar at beta = "
            + (_fmt(vals[bad], 0) + " deg" if len(bad) else "none")
            + (f" (max |gamma| = {np.max(np.abs(r.gamma_deg[bad])):.2f} deg)" if len(bad) else ""),
            len(bad) == 0,
            "There the planar equilibrium is a saddle (negative reduced-Hessian "
            "eigenvalue): segment 2 pulls against segment 1, and a small twist lowers the "
            "energy.  A root solver started from the planar guess, as in the paper, can "
            "converge to the saddle; serpentail steps off it along negative curvature.",
        ),
    ]


def _rms_joint_angle_deg(r: SweepResult) -> np.ndarray:
    """(S,) root-mean-square joint angle of each step [deg]: 0 for a straight tail."""
    return np.degrees(np.sqrt(np.mean(r.q**2, axis=1)))


def _stiffness(ex) -> list[Claim]:
    out = []
    for name, seg in (("stiffness-1", 1), ("stiffness-2", 2)):
        vals, rms = ex[name].values, _rms_joint_angle_deg(ex[name])
        gains = -np.diff(rms)
        out.append(
            _claim(
                "5.2, Fig. 7",
                f"A stiffer segment {seg} gives a straighter tail",
                "straighter",
                f"rms joint angle = [{_fmt(rms)}] deg for k = [{_fmt(vals, 0)}] N/m",
                bool(np.all(np.diff(rms) < 0)),
                "",
            )
        )
        out.append(
            _claim(
                "5.2, Fig. 7",
                f"... with diminishing returns (segment {seg})",
                "diminishing returns",
                f"gain per step = [{_fmt(gains)}] deg",
                bool(np.all(np.diff(gains) < 0)),
                "",
            )
        )
    r = ex["stiffness-2"]
    b1 = r.beta_deg[:, 0]
    t22 = r.tension("2-2")
    out.append(
        _claim(
            "5.2, Fig. 7",
            "A stiffer segment 2 makes beta_1 sag more",
            "|beta_1| grows with k_2",
            f"beta_1 = [{_fmt(b1)}] deg for k_2 = [{_fmt(r.values, 0)}] N/m",
            bool(np.all(np.diff(np.abs(b1)) > 0)),
            "beta_1 balances the weight moment of everything beyond joint 1 against the "
            "lift of every cable crossing it, segment 2's included.  A stiffer segment 2 "
            "moves its weight outward but also changes its cable tensions (T_2-2 = "
            f"[{_fmt(t22)}] N), and above the middle values the two effects cancel.",
        )
    )
    return out


def _added_moment_g_mm(r: SweepResult) -> np.ndarray:
    """(S,) moment of the added masses about the base in the straight tail [g mm]."""
    d0 = r.results[0].design
    z = forward_kinematics(d0, np.zeros(d0.n_joints)).disk_center_m[:, 2] * 1e3
    added_g = [(res.design.arrays.disk_mass_kg - d0.arrays.disk_mass_kg) * 1e3 for res in r.results]
    return np.array([float(np.sum(a * z)) for a in added_g])


def _mass(ex, paper) -> list[Claim]:
    rd, rt = ex["mass-distributed"], ex["mass-tip"]
    diff = np.degrees(np.max(np.abs(rd.q - rt.q), axis=1))
    md, mt = _added_moment_g_mm(rd), _added_moment_g_mm(rt)
    lim = np.degrees(rd.results[0].design.joint_limit_rad)
    out = [
        _claim(
            "5.3, Fig. 8",
            "Adding 5 g to every disk and 25 g to the tip have the same marginal effect",
            "same marginal effects",
            f"max joint-angle difference between matching steps = [{_fmt(diff, 1)}] deg",
            bool(np.all(diff[1:] < 1.0)),
            "The tip mass has the longer lever arm: about the base, each 25 g step at the "
            f"tip adds {mt[1]:.0f} g mm of moment, each 5 g-per-disk step "
            f"{md[1]:.0f} g mm, so the tip steps bend the tail further.",
        ),
    ]
    for label, r in (("distributed", rd), ("tip", rt)):
        last = r.results[-1]
        beta = last.beta_deg
        n1 = last.design.segments[0].subsegments
        on_stop = [last.design.joint_names[m] for m in np.flatnonzero(last.stop_sign)]
        out.append(
            _claim(
                "5.3, Fig. 8",
                f"Heaviest {label} mass: joints 1 and 4 at -{lim:.0f} deg",
                f"beta_1 = beta_4 = -{lim:.0f} deg",
                f"beta_1 = {beta[0]:.2f}, beta_4 = {beta[n1]:.2f} deg (on a stop: "
                f"{', '.join(on_stop) or 'none'})",
                abs(beta[0] + lim) < 1e-6 and abs(beta[n1] + lim) < 1e-6,
                "Joint 4 stops short of its limit: the weight beyond it is balanced by its "
                "springs and the tension of 2-2/2-3 before the stop is reached.",
            )
        )
        b3_len = _length_solve_deg(last, 2 * (n1 - 1), {})
        b2_need = _length_solve_deg(last, 2, {2 * (n1 - 1): np.radians(lim)})
        p_text = ""
        if paper is not None and "mass-distributed" in paper:
            pr = paper["mass-distributed" if label == "distributed" else "mass-tip"]
            pb = pr.results[-1].beta_deg
            p_text = (
                f" The paper's own procedure (Sec. 4.2, two enforced lengths per segment) "
                f"gives beta_3 = {pb[n1 - 1]:.2f} and beta_6 = {pb[-1]:.2f} deg here."
            )
        out.append(
            _claim(
                "5.3, Fig. 8",
                f"Heaviest {label} mass: joints 3 and 6 at +{lim:.0f} deg",
                f"beta_3 = beta_6 = +{lim:.0f} deg",
                f"beta_3 = {beta[n1 - 1]:.2f}, beta_6 = {beta[-1]:.2f} deg",
                abs(beta[n1 - 1] - lim) < 1e-6 and abs(beta[-1] - lim) < 1e-6,
                "At zero displacement cable 1-1 keeps its straight length, and bending "
                "either way shortens it to second order.  With beta_1 on its stop and "
                f"beta_2 = {beta[1]:.2f} deg (joint 2 carries almost no moment), that "
                f"length alone allows beta_3 = {b3_len:.2f} deg; beta_3 = +{lim:.0f} deg "
                f"would need beta_2 = {b2_need:.2f} deg, "
                "which joint 2's equilibrium does not give: joint 3 never reaches its stop."
                + p_text,
            )
        )
    return out


_GROUPS: tuple[tuple[tuple[str, ...], Callable], ...] = (
    (("parallel",), _baseline),
    (("parallel",), _parallel),
    (("antagonistic", "parallel"), _antagonistic),
    (("stiffness-1", "stiffness-2"), _stiffness),
)


def section5_claims(
    exact: Mapping[str, SweepResult], paper: Mapping[str, SweepResult] | None = None
) -> list[Claim]:
    """Check the claims of Section 5 that the given study results can check.

    Parameters
    ----------
    exact : mapping study name -> SweepResult
        Exact-statics results of the studies in :data:`serpentail.STUDY_NAMES` (any
        subset; claims whose studies are missing are left out).
    paper : mapping study name -> SweepResult, optional
        The same studies by the paper's procedure (quoted in some reasons).

    Returns
    -------
    list of Claim
    """
    claims: list[Claim] = []
    for needs, build in _GROUPS:
        if all(n in exact for n in needs):
            claims += build(exact)
    if "mass-distributed" in exact and "mass-tip" in exact:
        claims += _mass(exact, paper)
    return claims
