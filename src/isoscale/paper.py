"""The published designs of Stocco, Salcudean and Sassani, with their settings.

Each :class:`PaperDesign` holds one design example of the paper: the model,
the published optimum, the scaling it was found with, the workspace and the
published GII. The settings follow ``READING-NOTES.md`` (the readings that
reproduce the published numbers). Lengths are in cm, angles in degrees.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

from .grids import Axis, Grid
from .models import Model, get_model
from .numerics.scaling import joint_scaling, task_scaling

__all__ = ["PAPER_DESIGNS", "PaperDesign", "default_workspace_num"]

# Workspaces (cm, deg): the 3-RPR works around the base centre, the serial
# arms in a 10 cm square whose near edge is y0 = 5 cm above the base joint.
_PARALLEL_WORKSPACE = {"x": (-5.0, 5.0), "y": (-5.0, 5.0), "theta": (-30.0, 30.0)}
_SERIAL_WORKSPACE = {"x": (-5.0, 5.0), "y": (5.0, 15.0), "theta": (-180.0, 180.0)}
_MASS_WORKSPACE = {"x": (-5.0, 5.0), "y": (5.0, 15.0)}


@dataclass(frozen=True)
class PaperDesign:
    """A published design example.

    Attributes
    ----------
    name, title, source : str
        Short name (``"fig5a"``), a description and where in the paper it is.
    model : str
        Registered model name.
    design : dict
        The published optimum (all model parameters).
    task_max : tuple of float
        Diagonal of ``S'_T`` in the model's task order.
    rotation : float
        Planar ``S'_R`` angle alpha in degrees (eq. 13).
    actuator_max : tuple of float
        Diagonal of ``S_J`` in the model's actuator order.
    workspace_bounds : dict of str to (min, max)
        The workspace, one interval per pose coordinate.
    published_gii : float
    options : dict
        Model options.
    """

    name: str
    title: str
    source: str
    model: str
    design: Mapping[str, float]
    task_max: tuple[float, ...]
    actuator_max: tuple[float, ...]
    workspace_bounds: Mapping[str, tuple[float, float]]
    published_gii: float
    rotation: float = 0.0
    options: Mapping[str, str] = field(default_factory=dict)

    def make_model(self) -> Model:
        return get_model(self.model, **self.options)

    def workspace(self, num: Mapping[str, int]) -> Grid:
        """The workspace grid with ``num[name]`` evenly spaced points per axis."""
        return Grid(
            Axis.from_num(name, low, high, num[name])
            for name, (low, high) in self.workspace_bounds.items()
        )

    def scalings(self):
        """``(S_T, S_J)`` of this example."""
        return task_scaling(self.task_max, self.rotation), joint_scaling(self.actuator_max)


def _parallel(name, source, title, design, rotation, gii, actuators=(1.0, 1.0, 1.0)):
    return PaperDesign(
        name, title, source, "planar-3rpr", {"l4": 20.0, **design}, (1.0, 5.0, 10.0),
        actuators, _PARALLEL_WORKSPACE, gii, rotation,
    )


def _mass(name, accelerations, design, gii):
    return PaperDesign(
        name, f"RR mass matrix, desired accelerations {accelerations}", "Table I",
        "planar-rr", design, accelerations, (1.0, 1.0), _MASS_WORKSPACE, gii,
    )


PAPER_DESIGNS: dict[str, PaperDesign] = {
    design.name: design
    for design in (
        _parallel("fig5a", "Fig. 5a, eq. 37", "3-RPR, asymmetric task, alpha = 30 deg",
                  {"l1": 4.75, "l2": 1.75, "l3": 7.75, "theta0": 77.0}, 30.0, 0.158),
        _parallel("fig5b", "Fig. 5b", "3-RPR, mirrored task, alpha = -30 deg",
                  {"l1": 4.75, "l2": 7.75, "l3": 1.75, "theta0": -77.0}, -30.0, 0.158),
        _parallel("fig5c", "Fig. 5c", "3-RPR, unrotated task, alpha = 0",
                  {"l1": 3.25, "l2": 8.5, "l3": 7.75, "theta0": 97.0}, 0.0, 0.155),
        _parallel("fig5d", "Fig. 5d, eq. 38-39", "3-RPR with free actuator sizes",
                  {"l1": 4.5, "l2": 1.0, "l3": 14.5, "theta0": 64.0}, 30.0, 0.22,
                  actuators=(1.0, 0.9, 0.5)),
        PaperDesign("eq42", "RRR, S_T = Diag[1 3 5], S_J = Diag[4 2 1]", "eq. 42-43",
                    "planar-rrr", {"l1": 9.6, "l2": 6.6, "l3": 0.0}, (1.0, 3.0, 5.0),
                    (4.0, 2.0, 1.0), _SERIAL_WORKSPACE, 0.104),
        PaperDesign("rpr", "RPR, S_T = Diag[1 3 5], free S_J", "Fig. 9, eq. 46-47",
                    "planar-rpr", {"l": 0.0}, (1.0, 3.0, 5.0), (3.6, 0.9, 1.0),
                    _SERIAL_WORKSPACE, 0.203),
        _mass("table1-uniform", (1.0, 1.0), {"l1": 7.9, "l2": 8.7}, 0.096),
        _mass("table1-light-i", (1.5, 1.0), {"l1": 7.5, "l2": 8.9}, 0.069),
        _mass("table1-light-j", (1.0, 1.5), {"l1": 8.7, "l2": 8.3}, 0.082),
    )
}


def default_workspace_num(example: PaperDesign) -> dict[str, int]:
    """Workspace points per axis used by default (and by the tests).

    11 points (1 cm steps) along x and y; the 3-RPR's theta in 10 deg steps
    (7 points over +-30 deg), a serial arm's theta in 10 deg steps (37 points
    over +-180 deg). At the published designs these grids give the GII within
    0.001 of much finer ones.
    """
    num = {"x": 11, "y": 11}
    if "theta" in example.workspace_bounds:
        low, high = example.workspace_bounds["theta"]
        num["theta"] = round((high - low) / 10) + 1
    return num
