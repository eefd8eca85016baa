"""What the commands print and write: summaries and atomically written JSON."""

from __future__ import annotations

from typing import Any

from ..evaluation import DesignEvaluation
from ..files import write_json
from ..formatting import format_values
from ..optimizers import OptimizeResult
from ..studies import Study

__all__ = ["evaluation_json", "format_params", "result_json", "write_json"]


def format_params(values: dict[str, float]) -> str:
    return format_values(values)


def result_json(result: OptimizeResult, study: Study) -> dict[str, Any]:
    """The JSON document of an optimisation (the keys are a contract)."""
    return result.to_dict() | {"study": study.as_dict()}


def evaluation_json(evaluation: DesignEvaluation, study: Study) -> dict[str, Any]:
    """The JSON document of one design's evaluation."""
    return {"design": evaluation.to_dict(), "study": study.as_dict()}
