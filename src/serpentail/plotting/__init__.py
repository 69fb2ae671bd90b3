"""Figures of the tail: side views of configurations, and the plots of the paper's Sec. 5.

Everything here builds :class:`matplotlib.figure.Figure` objects directly (no pyplot, no
``show``), so it runs headless and leaves no global state behind.  Plots use mm and
degrees; the geometry comes from :func:`serpentail.forward_kinematics` (SI).

The side view looks along the base y axis: z (along the straight tail) is horizontal
and x (up) vertical, both in mm, with equal aspect.  As in the paper's figures, every
disk is a short line (its diameter ``2 * hole_radius``), the links base disk -> joint
center -> disk are thin lines and the joint centers small dots; the base plate sits at
z = 0.  The kinematic (uniform-bend) configuration is dashed, the static one solid.

A step whose equilibrium failed its checks, is unstable, or is not planar is marked in
every figure (:func:`step_status`): a coloured panel title and frame in configuration
figures, a ringed marker with its own legend entry in tension plots, a note in the
legend of family plots.

The modules, by concern: ``_side_view`` (the points of a side view and drawing them),
``_labels`` (titles, axis labels, step markings, legend entries), ``_configurations``
(Fig. 3, 5, 7, 8), ``_tension`` (Fig. 4, 6), ``_workspace`` (workspace projections) and
``_save`` (atomic, reproducible files).
matplotlib is imported only by the functions that draw or save, so importing this
package does not load it.

Examples
--------
>>> import serpentail as st
>>> from serpentail.plotting import side_view
>>> view = side_view(st.TailDesign.paper(), [0.0] * 12)
>>> view.disk_center_m.shape, round(float(view.disk_center_m[-1, 2]), 3)
((7, 3), 0.48)
"""

from ._configurations import figure_configurations, figure_family
from ._labels import STATUS_COLORS, parameter_label, step_label, step_status
from ._save import save_figure
from ._side_view import (
    STOP_MARKER,
    STYLES,
    SideView,
    draw_base,
    draw_side_view,
    format_side_axes,
    side_view,
)
from ._tension import figure_tension
from ._workspace import figure_workspace

__all__ = [
    "SideView",
    "side_view",
    "draw_base",
    "draw_side_view",
    "format_side_axes",
    "step_status",
    "parameter_label",
    "step_label",
    "figure_configurations",
    "figure_tension",
    "figure_family",
    "figure_workspace",
    "save_figure",
    "STYLES",
    "STATUS_COLORS",
    "STOP_MARKER",
]
