"""Fig. 7 of the paper: zero-displacement shapes for varied spring stiffness.

(a) segment-1 springs 4500 to 16500 N/m, (b) segment-2 springs 1000 to 7000 N/m; the
cables are held at their straight lengths.  Stiffer springs straighten the tail, with
diminishing returns.

Run: ``python examples/fig7_stiffness.py`` (writes the PNG here).
"""

import numpy as np

from serpentail.plotting import figure_family, save_figure
from serpentail.studies import paper_study

seg1 = paper_study("stiffness-1").run()
seg2 = paper_study("stiffness-2").run()
fig = figure_family(
    [seg1, seg2],
    ["(a) segment-1 springs", "(b) segment-2 springs"],
    suptitle="Spring stiffness (paper Fig. 7)",
)
(png,) = save_figure(fig, "fig7_stiffness.png", formats=("png",))

print(f"wrote {png}")
for label, res in (("segment 1", seg1), ("segment 2", seg2)):
    tip_x = np.array([eq.tip_position_m[0] for eq in res.results]) * 1e3
    print(f"{label}: k [N/m] = {res.values.tolist()}")
    print(f"{label}: tip x [mm] = {np.round(tip_x, 1).tolist()}")
