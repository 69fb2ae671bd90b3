"""Fig. 4 of the paper: tension of cable 1-1 for parallel bending.

The exact statics (solid) next to the paper's own procedure of Sec. 4.2 (dashed), whose
solutions tension a cable that is slack and so are not physical equilibria.

Run: ``python examples/fig4_parallel_tension.py`` (writes the PNG here).
"""

import numpy as np

from serpentail.plotting import figure_tension, save_figure
from serpentail.studies import paper_study

study = paper_study("parallel")
exact = study.run("exact")
paper = study.run("paper")
fig = figure_tension(exact, paper, cables=("1-1",), title="Cable 1-1, parallel bending")
(png,) = save_figure(fig, "fig4_parallel_tension.png", formats=("png",))

t11 = exact.tension("1-1")
print(f"wrote {png}")
print("beta_kin [deg]:     ", exact.values.tolist())
print("T_1-1 exact [N]:    ", np.round(t11, 3).tolist())
print("T_1-1 paper [N]:    ", np.round(paper.tension("1-1"), 3).tolist())
print(f"peak of T_1-1 at {exact.values[np.argmax(t11)]:g} deg (paper: 15 deg)")
print(f"paper-procedure steps that are physical equilibria: {int(paper.success.sum())}")
