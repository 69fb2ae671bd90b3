"""Fig. 3 of the paper: parallel bending, kinematic (dashed) and static (solid) shapes.

Every beta joint is commanded to the same kinematic angle, 0 to 30 deg in 5 deg steps;
the static shape sags under gravity and approaches the kinematic one as the bend grows.

Run: ``python examples/fig3_parallel_configurations.py`` (writes the PNG here).
"""

import numpy as np

from serpentail.plotting import figure_configurations, save_figure
from serpentail.studies import paper_study

result = paper_study("parallel").run()
fig = figure_configurations(result, "Parallel bending (paper Fig. 3)")
(png,) = save_figure(fig, "fig3_parallel_configurations.png", formats=("png",))

print(f"wrote {png}")
print(f"{'beta_kin [deg]':>14} {'tip x [mm]':>10} {'tip z [mm]':>10} {'stable':>7}")
for value, eq in zip(result.values, result.results, strict=True):
    tip = np.asarray(eq.tip_position_m) * 1e3
    print(f"{value:14.0f} {tip[0]:10.1f} {tip[2]:10.1f} {eq.stable!s:>7}")
