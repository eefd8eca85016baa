"""Study files (TOML with physical units) and running them."""

from .runner import (
    SweepResult,
    Variation,
    evaluate_study,
    optimize_study,
    parse_variation,
    sweep_study,
)
from .study import Study, StudyError, load_study, parse_study

__all__ = [
    "Study",
    "StudyError",
    "SweepResult",
    "Variation",
    "evaluate_study",
    "load_study",
    "optimize_study",
    "parse_study",
    "parse_variation",
    "sweep_study",
]
