"""Quick start: shape and cable tensions of the paper's tail for one command.

Run: ``python examples/quickstart.py``
"""

import numpy as np

import serpentail as st

design = st.TailDesign.paper()  # Table 3 of the paper (or st.TailDesign.from_toml(path))

# The paper's recipe: commanded lengths from a uniform bend, 15 deg per beta joint.
q_kinematic = st.uniform_bend(design, beta_deg=[15, 15], gamma_deg=[0, 0])
lengths = st.cable_lengths(design, q_kinematic)  # [m], cables 1-1 .. 2-3

eq = st.solve_statics(design, lengths)  # exact statics: slack cables, stops, stability
assert eq.success and eq.stable, eq.message

print("beta  [deg]:", np.round(eq.beta_deg, 2))
print("gamma [deg]:", np.round(eq.gamma_deg, 2) + 0.0)  # + 0.0: no "-0."
for name, tension, taut in zip(design.cable_names, eq.tensions_N, eq.taut, strict=True):
    print(f"cable {name}: {tension:7.3f} N  ({'taut' if taut else 'slack'})")
print("joints on a stop:", [design.joint_names[m] for m in np.flatnonzero(eq.at_limit)])
print("base moment on the mount [N m]:", np.round(eq.base_moment_Nm, 4))

kin = st.solve_kinematic(design, lengths)  # the uniform-curvature model, for comparison
print("kinematic beta per segment [deg]:", np.round(kin.segment_beta_deg, 3))
