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
    return {
        "best": {
            "params": result.x,
            "gii": result.fun,
            "sigma_min": result.sigma_min,
            "sigma_max": result.sigma_max,
            "worst_poses": result.worst_poses,
            "index": result.index,
            "success": result.success,
            "message": result.message,
        },
        "stats": {
            "method": result.method,
            "designs": result.designs,
            "poses": result.poses,
            "evaluations": result.nfev,
            "brute_force_evaluations": result.brute_force_evaluations,
            "evaluation_fraction": result.evaluation_fraction,
            "iterations": result.nit,
            "candidates": result.candidates,
            "survivors": result.survivors,
            "seconds": result.seconds,
        },
        "study": study.as_dict(),
    }


def evaluation_json(evaluation: DesignEvaluation, study: Study) -> dict[str, Any]:
    """The JSON document of one design's evaluation."""
    return {
        "design": {
            "params": evaluation.params,
            "gii": evaluation.gii,
            "sigma_min": evaluation.sigma_min,
            "sigma_max": evaluation.sigma_max,
            "worst_poses": {"sigma_min": evaluation.pose_of_sigma_min,
                            "sigma_max": evaluation.pose_of_sigma_max},
            "feasible": evaluation.feasible,
            "status": evaluation.status,
        },
        "study": study.as_dict(),
    }
