"""What the commands print and write: summaries and atomically written JSON."""

from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path
from typing import Any

import numpy as np

from ..evaluation import DesignEvaluation
from ..optimizers import OptimizeResult
from ..studies import Study

__all__ = ["evaluation_json", "format_params", "result_json", "write_json"]


def format_params(values: dict[str, float]) -> str:
    return " ".join(f"{name}={value:.6g}" for name, value in values.items())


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


def _plain(value: Any) -> Any:
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    raise TypeError(f"cannot write {type(value).__name__} to JSON")


def write_json(path: str | Path, document: dict[str, Any]) -> None:
    """Write ``document`` to ``path`` atomically.

    The JSON goes to a temporary file in the same folder, which replaces
    ``path`` only once complete: an interruption (also Ctrl-C) leaves the old
    file or none, never half a file.
    """
    path = Path(path)
    text = json.dumps(document, indent=2, default=_plain, allow_nan=False)
    directory = path.parent if str(path.parent) else Path(".")
    if not directory.is_dir():
        raise ValueError(f"--json: folder {str(directory)!r} does not exist")
    handle = tempfile.NamedTemporaryFile(
        "w", dir=directory, prefix=f".{path.name}.", suffix=".tmp", delete=False, encoding="utf-8"
    )
    try:
        with handle:
            handle.write(text + "\n")
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(handle.name, path)
    except BaseException:
        Path(handle.name).unlink(missing_ok=True)
        raise
