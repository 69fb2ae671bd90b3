"""Numpy physics of the tail, batched over configurations.

Rotations, forward kinematics (frames and points), cable routing and path lengths,
springs, gravity, the tip-to-base force recursion, the potential energy and the
paper's uniform-curvature kinematic model.  These modules are the references the
compiled kernels (:mod:`serpentail.kernels`) are tested against.
"""
