"""Fig. 6 of the paper: segment-2 cable tensions for antagonistic bending.

Cables 2-2 and 2-3 go slack between 10 and 15 deg; with unilateral cables, all of
segment 2 is slack for a while before cable 2-1 engages.

Run: ``python examples/fig6_antagonistic_tensions.py`` (writes the PNG here).
"""

import numpy as np

from serpentail.plotting import figure_tension, save_figure
from serpentail.studies import paper_study

study = paper_study("antagonistic")
exact = study.run("exact")
paper = study.run("paper")
cables = ("2-1", "2-2", "2-3")
fig = figure_tension(exact, paper, cables=cables, title="Segment 2, antagonistic bending")
(png,) = save_figure(fig, "fig6_antagonistic_tensions.png", formats=("png",))

print(f"wrote {png}")
print("beta_1-3 [deg]:", exact.values.tolist())
for name in cables:
    print(f"T_{name} exact [N]:", np.round(exact.tension(name), 3).tolist())
