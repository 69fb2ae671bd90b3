"""Inverse statics: cable commands that put the tip on a circle, each one verified.

The tip (center of the last disk) is asked to visit 12 points of a circle of radius
30 mm around the tip of the tail held at a 10 deg parallel bend, in the plane normal to
the straight tail.  Each step is warm-started from the last (``solve_inverse_path``);
every answer is re-solved by ``solve_statics`` from a cold start too (``reached_cold``).

Run: ``python examples/inverse_tip.py``.
"""

import numpy as np

import serpentail as st

design = st.TailDesign.paper()
center = st.solve_statics(
    design, st.cable_lengths(design, st.uniform_bend(design, [10, 10], [0, 0]))
).tip_position_m
angles = np.linspace(0.0, 2 * np.pi, 12, endpoint=False)
circle = center + 0.03 * np.stack([np.cos(angles), np.sin(angles), np.zeros_like(angles)], 1)

path = st.solve_inverse_path(design, tip_m=circle)
print(f"{len(path)} tip targets on a 30 mm circle, solved in {path.seconds * 1e3:.0f} ms")
print(f"{'step':>4} {'status':>11} {'error [mm]':>10} {'cold':>5}  commands [mm] 1-1 .. 2-3")
for k, r in enumerate(path.results):
    cmds = " ".join(f"{v * 1e3:7.2f}" for v in r.commanded_lengths_m)
    print(f"{k:>4} {r.status:>11} {r.error_m * 1e3:10.2g} {r.reached_cold!s:>5}  {cmds}")
again = [
    st.solve_statics(design, r.commanded_lengths_m, initial=r.equilibrium) for r in path.results
]
worst = max(np.linalg.norm(e.tip_position_m - p) for e, p in zip(again, circle, strict=True))
print(
    f"re-solved by solve_statics: every one stable: {all(e.stable for e in again)}, "
    f"largest tip error {worst * 1e3:.2g} mm; jumps along the path: {len(path.jumps)}"
)
