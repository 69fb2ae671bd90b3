"""Statics inside a 1 kHz control loop: each tick warm-starts from the previous one.

A tail swing: segment 1 bends sideways and back, segment 2 follows at half the angle, over
two seconds of 1 ms ticks.  Every tick solves the exact statics for that tick's cable
command, warm-started from the last tick's equilibrium, and reads the cable tensions and
the load on the robot's mount.  The printout says how much of the 1 ms budget the solves
used (wall-clock numbers of this run; docs/performance.md has the benchmark).  The first
tick is a cold solve, and in a new process it also loads the compiled kernels, so it is
reported apart.

Run: ``python examples/control_loop.py``
"""

import time

import numpy as np

import serpentail as st

design = st.TailDesign.paper()
tick_s = 1e-3
times_s = np.arange(0.0, 2.0, tick_s)
swing_deg = 20.0 * np.sin(2 * np.pi * 0.5 * times_s)  # segment 1 gamma, deg per joint

previous = None
solve_ms = np.empty(len(times_s))
tension_1_1_N = np.empty(len(times_s))
mount_moment_Nm = np.empty((len(times_s), 3))
for k, gamma in enumerate(swing_deg):
    lengths = st.cable_lengths(design, st.uniform_bend(design, [5.0, 2.5], [gamma, gamma / 2]))
    t0 = time.perf_counter()
    eq = st.solve_statics(design, lengths, initial=previous)
    solve_ms[k] = (time.perf_counter() - t0) * 1e3
    if not eq.success:  # every returned success is a verified stable equilibrium
        raise SystemExit(f"t = {times_s[k]:.3f} s: {eq.message}")
    tension_1_1_N[k] = eq.tensions_N[0]
    mount_moment_Nm[k] = eq.base_moment_Nm
    previous = eq

steady = solve_ms[1:]
print(f"{len(times_s)} ticks of {tick_s * 1e3:.0f} ms, each a verified stable equilibrium")
print(f"first tick (cold start): {solve_ms[0]:.1f} ms")
print(
    f"later ticks: median {np.median(steady):.3f} ms, 99th percentile "
    f"{np.percentile(steady, 99):.3f} ms, max {steady.max():.3f} ms; "
    f"{int(np.sum(steady < tick_s * 1e3))} of {len(steady)} within the 1 ms budget"
)
print(
    f"T_1-1 from {tension_1_1_N.min():.2f} to {tension_1_1_N.max():.2f} N; the tail's roll "
    f"moment on the mount (about its axis, z) from {mount_moment_Nm[:, 2].min():.3f} to "
    f"{mount_moment_Nm[:, 2].max():.3f} N m"
)
