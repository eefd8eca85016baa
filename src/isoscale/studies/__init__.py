"""Study files (TOML with physical units) and running them."""

from .runner import (
    SweepResult,
    Variation,
    certify_study,
    design_warnings,
    evaluate_study,
    limit_notes,
    mimic_notes,
    optimize_study,
    parse_design_values,
    parse_variation,
    rate_study_design,
    sweep_study,
)
from .study import ModelNotImported, Study, StudyError, installed_model, load_study, parse_study

__all__ = [
    "ModelNotImported",
    "Study",
    "StudyError",
    "SweepResult",
    "Variation",
    "certify_study",
    "design_warnings",
    "evaluate_study",
    "installed_model",
    "limit_notes",
    "load_study",
    "mimic_notes",
    "optimize_study",
    "parse_design_values",
    "parse_study",
    "parse_variation",
    "rate_study_design",
    "sweep_study",
]
