"""The workspace of the paper's tail: the tip positions it can hold, and at what tension.

Samples cable commands (the paper's uniform-bend recipe with cables let out, and
independent joint angles with every cable taut), keeps each certified stable
equilibrium, and draws the tip positions from the side, the top and the end, coloured
by the largest cable tension.  Then the same with every cable pre-tensioned (>= 0.5 N).

Run: ``python examples/workspace.py`` (writes the PNG here; ``serpentail workspace
--out DIR`` does the same with 10 000 samples and writes the CSV and summary too).
"""

import numpy as np

import serpentail as st
from serpentail.plotting import figure_workspace, save_figure

design = st.TailDesign.paper()
ws = st.workspace(design, kind="tip", samples=640, seed=0)
(png,) = save_figure(figure_workspace(ws), "workspace.png", formats=("png",))
print(ws.summary_text())
print(f"wrote {png}")

reach = np.linalg.norm(ws.points_m, axis=1)
print(f"tip distance from the base: {1e3 * reach.min():.0f} .. {1e3 * reach.max():.0f} mm")
taut = st.workspace(design, samples=640, tension_min_N=0.5, seed=0)
print(
    f"with every cable at >= 0.5 N: {taut.held} of {taut.samples} held, "
    f"x from {1e3 * taut.extent_m[0, 0]:.0f} to {1e3 * taut.extent_m[0, 1]:.0f} mm"
)
com = st.workspace(design, kind="com", samples=640, seed=0)
low, high = com.base_moment_envelope_Nm[1]
print(f"static base moment about y (pitch): {low:.3f} .. {high:.3f} N m")
