"""Pictures of designs, drawn with matplotlib (imported only in this package).

In the manner of ``optuna.visualization.matplotlib``: every function takes the
library's objects, computes what it draws with the plotting-free helpers of
:mod:`isoscale.visuals` and :meth:`isoscale.Model.geometry`, draws on the given
``ax`` (a new figure when None) and returns the Axes.

- :func:`plot_mechanism`: the mechanism at a pose (the paper's Fig. 5, 6, 9);
- :func:`plot_chain`: a serial chain in 3-D at a pose;
- :func:`plot_spatial_mechanism`: a hexapod, tripod or Delta robot in 3-D at a pose;
- :func:`plot_isotropy_map`: the local isotropy over the workspace, with the
  poses of the extreme singular values;
- :func:`plot_isotropy_along`: the local isotropy along a list of poses (a
  workspace that is no grid), with the poses of the extreme singular values;
- :func:`plot_isotropy_points`: a list of poses in the plane of two
  coordinates, coloured by local isotropy;
- :func:`plot_sweep`: the optimum's GII and parameters against a swept value
  (Fig. 4, 7, 8);
- :func:`plot_force_ellipses`: percentage force ellipses at poses with their
  inner and outer circles (Fig. 1d, 2);
- :func:`plot_pareto_front`: the exact front of the GII against a cost.

To write files, draw inside :func:`offscreen` (plain matplotlib Figures, no
pyplot state) and save with :func:`save_figure` (atomic PNG)::

    with isoscale.plots.offscreen():
        ax = isoscale.plots.plot_mechanism(model, design)
    isoscale.plots.save_figure(ax, "mechanism.png")

``import isoscale`` does not import matplotlib; ``import isoscale.plots`` does,
and leaves the backend as the user has it.
"""

from ._chain import plot_chain
from ._common import figure_of, offscreen, save_figure, subplots
from ._ellipses import plot_force_ellipses
from ._isotropy import plot_isotropy_along, plot_isotropy_map, plot_isotropy_points
from ._mechanism import plot_mechanism
from ._pareto import plot_pareto_front
from ._spatial import plot_spatial_mechanism
from ._sweep import plot_sweep

__all__ = [
    "figure_of",
    "offscreen",
    "plot_chain",
    "plot_force_ellipses",
    "plot_isotropy_along",
    "plot_isotropy_map",
    "plot_isotropy_points",
    "plot_mechanism",
    "plot_pareto_front",
    "plot_spatial_mechanism",
    "plot_sweep",
    "save_figure",
    "subplots",
]
