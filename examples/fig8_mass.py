"""Fig. 8 of the paper: zero-displacement shapes for added mass.

(a) 0 to 20 g added to every disk, (b) 0 to 100 g added to the tip disk.  Joints that
reach their stops are ringed.

Run: ``python examples/fig8_mass.py`` (writes the PNG here).
"""

import numpy as np

from serpentail.plotting import figure_family, save_figure
from serpentail.studies import paper_study

spread = paper_study("mass-distributed").run()
tip = paper_study("mass-tip").run()
fig = figure_family(
    [spread, tip],
    ["(a) added to every disk", "(b) added at the tip"],
    suptitle="Added mass (paper Fig. 8)",
)
(png,) = save_figure(fig, "fig8_mass.png", formats=("png",))

print(f"wrote {png}")
for label, res in (("every disk", spread), ("tip", tip)):
    last = res.results[-1]
    stops = [last.design.joint_names[m] for m in np.flatnonzero(last.stop_sign)]
    print(f"{label}, {res.values[-1]:g} g: beta [deg] = {np.round(last.beta_deg, 2).tolist()}")
    print(f"{label}, {res.values[-1]:g} g: joints on a stop = {stops}")
