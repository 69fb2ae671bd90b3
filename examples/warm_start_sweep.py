"""A parallel-bending sweep solved by continuation (each solve warm-started).

Run: ``python examples/warm_start_sweep.py``
"""

import numpy as np

import serpentail as st

design = st.TailDesign.paper()
previous = None
print(f"{'beta_kin [deg]':>14} {'T_1-1 [N]':>10} {'stable':>7} {'stops':>6}")
for beta in np.arange(0.0, 30.01, 2.5):
    lengths = st.cable_lengths(design, st.uniform_bend(design, [beta, beta], [0.0, 0.0]))
    eq = st.solve_statics(design, lengths, initial=previous)
    if not eq.success:
        raise SystemExit(f"beta = {beta}: {eq.message}")
    print(f"{beta:14.1f} {eq.tensions_N[0]:10.3f} {eq.stable!s:>7} {int(eq.at_limit.sum()):6d}")
    previous = eq
