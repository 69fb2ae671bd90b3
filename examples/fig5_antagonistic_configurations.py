"""Fig. 5 of the paper: antagonistic bending, kinematic (dashed) and static (solid).

Segment 1 is commanded to bend up by b, segment 2 down by b, b = 0 to 30 deg.  At 25
and 30 deg the planar equilibrium is unstable and the tail twists slightly out of plane
(marked in the figure).

Run: ``python examples/fig5_antagonistic_configurations.py`` (writes the PNG here).
"""

import numpy as np

from serpentail.plotting import figure_configurations, save_figure
from serpentail.studies import paper_study

result = paper_study("antagonistic").run()
fig = figure_configurations(result, "Antagonistic bending (paper Fig. 5)")
(png,) = save_figure(fig, "fig5_antagonistic_configurations.png", formats=("png",))

print(f"wrote {png}")
print(f"{'beta_1-3 [deg]':>14} {'max|gamma| [deg]':>16} {'planar':>7} {'stable':>7}")
for k, eq in enumerate(result.results):
    gamma = float(np.max(np.abs(eq.gamma_deg)))
    print(f"{result.values[k]:14.0f} {gamma:16.3f} {bool(result.planar[k])!s:>7} {eq.stable!s:>7}")
