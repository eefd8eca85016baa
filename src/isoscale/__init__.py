"""isoscale: task-specific robot design with scaling matrices.

Implements Stocco, Salcudean and Sassani, "On the Use of Scaling Matrices for
Task-Specific Robot Design" (IEEE Trans. Robotics and Automation, 1999):
normalise a design matrix with task-space and joint-space scaling matrices,
rate a design by its Global Isotropy Index over a workspace, and search a
gridded design space for the best one.

The public names load on first use (PEP 562): ``import isoscale`` imports no
NumPy, Numba, Pint, matplotlib or Dask, so that the command line and a script
pay only for what they use. ``from isoscale import optimize`` imports the
optimisers (and NumPy); the compiled kernels (Numba) load when a model first
compiles, Pint when a unit is parsed, matplotlib with :mod:`isoscale.plots`.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

from ._version import __version__ as __version__  # re-exported: isoscale.__version__

if TYPE_CHECKING:  # what mypy and IDEs see; at run time __getattr__ imports each on first use
    from .certification import Certificate, certify_gii
    from .constraints import Constraint, Expression
    from .evaluation import DesignEvaluation, RatedDesign, design_isotropy, evaluate_design
    from .grids import Axis, Grid, PoseList
    from .models import Coordinate, Model, get_model, model_factory, model_names, register_model
    from .models.base import MechanismGeometry
    from .numerics.isotropy import GlobalIsotropy, global_isotropy_index, local_isotropy
    from .numerics.scaling import (
        Relation,
        joint_scaling,
        normalized_matrix,
        planar_rotation,
        task_rotation,
        task_scaling,
    )
    from .numerics.singular_values import extreme_singular_values
    from .optimizers import (
        CellCulling,
        Culling,
        ExhaustiveSearch,
        IntermediateResult,
        OptimizeResult,
        cell_culling,
        cull,
        exhaustive_search,
        optimize,
    )
    from .optimizers.pareto import ParetoResult, pareto
    from .problem import DesignProblem
    from .sizing import ActuatorSizing, actuator_sizing
    from .studies import Study, StudyError, load_study

# Each public name and the module it lives in (the same as the TYPE_CHECKING block above).
_MODULES = {
    "Certificate": ".certification",
    "certify_gii": ".certification",
    "Constraint": ".constraints",
    "Expression": ".constraints",
    "DesignEvaluation": ".evaluation",
    "RatedDesign": ".evaluation",
    "design_isotropy": ".evaluation",
    "evaluate_design": ".evaluation",
    "Axis": ".grids",
    "Grid": ".grids",
    "PoseList": ".grids",
    "Coordinate": ".models",
    "Model": ".models",
    "get_model": ".models",
    "model_factory": ".models",
    "model_names": ".models",
    "register_model": ".models",
    "MechanismGeometry": ".models.base",
    "GlobalIsotropy": ".numerics.isotropy",
    "global_isotropy_index": ".numerics.isotropy",
    "local_isotropy": ".numerics.isotropy",
    "Relation": ".numerics.scaling",
    "joint_scaling": ".numerics.scaling",
    "normalized_matrix": ".numerics.scaling",
    "planar_rotation": ".numerics.scaling",
    "task_rotation": ".numerics.scaling",
    "task_scaling": ".numerics.scaling",
    "extreme_singular_values": ".numerics.singular_values",
    "CellCulling": ".optimizers",
    "Culling": ".optimizers",
    "ExhaustiveSearch": ".optimizers",
    "IntermediateResult": ".optimizers",
    "OptimizeResult": ".optimizers",
    "cell_culling": ".optimizers",
    "cull": ".optimizers",
    "exhaustive_search": ".optimizers",
    "optimize": ".optimizers",
    "ParetoResult": ".optimizers.pareto",
    "pareto": ".optimizers.pareto",
    "DesignProblem": ".problem",
    "ActuatorSizing": ".sizing",
    "actuator_sizing": ".sizing",
    "Study": ".studies",
    "StudyError": ".studies",
    "load_study": ".studies",
}

__all__ = [
    "ActuatorSizing",
    "Axis",
    "CellCulling",
    "Certificate",
    "Constraint",
    "Coordinate",
    "Culling",
    "DesignEvaluation",
    "DesignProblem",
    "ExhaustiveSearch",
    "Expression",
    "GlobalIsotropy",
    "Grid",
    "IntermediateResult",
    "MechanismGeometry",
    "Model",
    "OptimizeResult",
    "ParetoResult",
    "PoseList",
    "RatedDesign",
    "Relation",
    "Study",
    "StudyError",
    "actuator_sizing",
    "cell_culling",
    "certify_gii",
    "cull",
    "design_isotropy",
    "evaluate_design",
    "exhaustive_search",
    "extreme_singular_values",
    "get_model",
    "global_isotropy_index",
    "joint_scaling",
    "load_study",
    "local_isotropy",
    "model_factory",
    "model_names",
    "normalized_matrix",
    "optimize",
    "pareto",
    "planar_rotation",
    "register_model",
    "task_rotation",
    "task_scaling",
]


def __getattr__(name: str) -> Any:
    """A public name, imported from its module on first use (then cached in the package)."""
    module = _MODULES.get(name)
    if module is None:  # an AttributeError lets ``from isoscale import plots`` import the subpackage
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(importlib.import_module(module, __name__), name)
    globals()[name] = value  # later look-ups skip __getattr__
    return value


def __dir__() -> list[str]:
    return sorted({*globals(), *__all__})
