"""isoscale: task-specific robot design with scaling matrices.

Implements Stocco, Salcudean and Sassani, "On the Use of Scaling Matrices for
Task-Specific Robot Design" (IEEE Trans. Robotics and Automation, 1999):
normalise a design matrix with task-space and joint-space scaling matrices,
rate a design by its Global Isotropy Index over a workspace, and search a
gridded design space for the best one.

Only NumPy is imported here; the compiled kernels (Numba), Pint (units of
study files) and matplotlib (:mod:`isoscale.plots`) load on first use.
"""

from ._version import __version__ as __version__  # re-exported: isoscale.__version__
from .certification import Certificate, certify_gii
from .constraints import Constraint
from .evaluation import DesignEvaluation, RatedDesign, design_isotropy, evaluate_design
from .grids import Axis, Grid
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
    Culling,
    ExhaustiveSearch,
    IntermediateResult,
    OptimizeResult,
    cull,
    exhaustive_search,
    optimize,
)
from .problem import DesignProblem
from .studies import Study, StudyError, load_study

__all__ = [
    "Axis",
    "Certificate",
    "Constraint",
    "Coordinate",
    "Culling",
    "DesignEvaluation",
    "DesignProblem",
    "ExhaustiveSearch",
    "GlobalIsotropy",
    "Grid",
    "IntermediateResult",
    "MechanismGeometry",
    "Model",
    "OptimizeResult",
    "RatedDesign",
    "Relation",
    "Study",
    "StudyError",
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
    "planar_rotation",
    "register_model",
    "task_rotation",
    "task_scaling",
]
