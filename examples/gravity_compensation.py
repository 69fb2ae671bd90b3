"""Gravity compensation: commands that put the segment ends where the kinematic model says.

For the paper's parallel and antagonistic recipes at 0-30 deg, the naive command (the
uniform-bend cable lengths of Sec. 5) lets the tail sag; ``solve_inverse(bend_deg=...)``
finds the commands whose stable equilibrium puts both segment end disks closest (least
squares) to their kinematic positions.  The figure draws each case like Fig. 3:
kinematic dashed, naive grey, compensated solid.  The table is the one quoted in
docs/inverse.md.

Run: ``python examples/gravity_compensation.py`` (writes gravity_compensation.png here).
"""

import numpy as np

import serpentail as st
from serpentail.inverse.targets import kinematic_segment_ends
from serpentail.plotting import save_figure
from serpentail.plotting._side_view import draw_side_view

design = st.TailDesign.paper()
recipes = {"parallel": lambda b: ([b, b], [0, 0]), "antagonistic": lambda b: ([b, -b], [0, 0])}
angles = [0, 10, 15, 20, 30]

from matplotlib.figure import Figure  # noqa: E402

fig = Figure(figsize=(3.2 * len(angles), 6.0))
axes = fig.subplots(2, len(angles), squeeze=False)
print(
    f"{'recipe':>12} {'b [deg]':>7} {'naive end 1, 2 [mm]':>20} {'compensated [mm]':>18}"
    f" {'status':>11}  binding"
)
for row, (name, recipe) in enumerate(recipes.items()):
    for col, b in enumerate(angles):
        betas, gammas = recipe(b)
        q_kin = st.uniform_bend(design, betas, gammas)
        kin = kinematic_segment_ends(design, q_kin)
        naive = st.solve_statics(design, st.cable_lengths(design, q_kin))
        naive_err = np.linalg.norm(kinematic_segment_ends(design, naive.q) - kin, axis=1)
        inv = st.solve_inverse(design, bend_deg=(betas, gammas))
        comp_err = inv.point_errors_m
        print(
            f"{name:>12} {b:>7} {naive_err[0] * 1e3:9.1f} {naive_err[1] * 1e3:9.1f} "
            f"{comp_err[0] * 1e3:8.1f} {comp_err[1] * 1e3:8.1f} {inv.status:>11}  "
            f"{'; '.join(inv.binding)}"
        )
        ax = axes[row, col]
        draw_side_view(ax, design, q_kin, style="kinematic", label="kinematic")
        draw_side_view(ax, design, naive.q, color="0.6", label="naive", show_base=False)
        draw_side_view(
            ax,
            design,
            inv.equilibrium.q,
            label="compensated",
            show_base=False,
            at_stop=inv.equilibrium.stop_sign,
        )
        ax.set_title(
            f"{name} {b} deg: ends off {comp_err[0] * 1e3:.0f}, {comp_err[1] * 1e3:.0f} mm",
            fontsize=8,
        )
        ax.set_aspect("equal")
axes[0, 0].legend(fontsize=7, loc="lower left")
(png,) = save_figure(fig, "gravity_compensation.png", formats=("png",))
print(f"wrote {png}")
