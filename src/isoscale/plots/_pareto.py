"""The exact Pareto front of the GII against a cost, each design labelled."""

from __future__ import annotations

from collections.abc import Sequence

from matplotlib.axes import Axes

from ..formatting import format_values
from ..optimizers.pareto import ParetoResult
from ._common import subplots

__all__ = ["plot_pareto_front"]

_FRONT_GID = "pareto-front"
_OPTIMUM_GID = "pareto-optimum"


def plot_pareto_front(
    result: ParetoResult,
    *,
    ax: Axes | None = None,
    cost_label: str | None = None,
    params: Sequence[str] | None = None,
    labels: int = 8,
) -> Axes:
    """Draw the front: GII against cost, a step through the front's designs.

    Parameters
    ----------
    result : ParetoResult
        Of :func:`~isoscale.optimizers.pareto.pareto`.
    ax : Axes, optional
        Where to draw (a new figure when None).
    cost_label : str, optional
        The x axis label (default: ``"cost: <expression>"``).
    params : sequence of str, optional
        The parameters written beside each design (default: those that vary along the front).
    labels : int
        Write the parameters beside this many designs, evenly spread along the front from the
        cheapest to the optimum (0: none; a long front's labels would overlap).

    Returns
    -------
    Axes
        With the front as the line of gid ``"pareto-front"`` and the design of greatest GII
        (the single-objective optimum) as the marker of gid ``"pareto-optimum"``.
    """
    if ax is None:
        _, ax = subplots(figsize=(8.0, 5.0))
    front = result.front
    costs, giis = [p.cost for p in front], [p.value for p in front]
    # Every design between two front designs is dominated: the front is a staircase.
    ax.step(costs, giis, where="post", color="C0", alpha=0.4)
    ax.plot(costs, giis, "o", color="C0", gid=_FRONT_GID, label="Pareto front")
    if front:
        best = "GII" if result.objective == "gii" else result.objective
        ax.plot(
            costs[-1], giis[-1], "*", markersize=14, color="C3", gid=_OPTIMUM_GID, label=f"{best} optimum"
        )
        shown = list(params) if params is not None else _varying(front)
        spread = {round(k * (len(front) - 1) / max(labels - 1, 1)) for k in range(labels)}
        for k in sorted(spread):
            point = front[k]
            text = format_values({name: point.params[name] for name in shown}, ".3g")
            last = k == len(front) - 1  # (the optimum's label to its left, inside the axes)
            ax.annotate(
                text,
                (point.cost, point.value),
                textcoords="offset points",
                xytext=(-8, -14) if last else (6, -10),
                ha="right" if last else "left",
                fontsize=7,
            )
    ax.set_xlabel(cost_label or (result.cost if result.versus is not None else f"cost: {result.cost}"))
    ax.set_ylabel(result.objective if result.objective != "gii" else "GII")
    ax.set_title(f"{len(front)} designs on the exact front")
    ax.legend(loc="lower right")
    return ax


def _varying(front: Sequence) -> list[str]:
    """The parameters whose values differ along the front."""
    names = list(front[0].params)
    return [n for n in names if len({p.params[n] for p in front}) > 1]
