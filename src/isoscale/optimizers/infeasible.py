"""Why no design of a problem is feasible: the designs counted by reason."""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from ..numerics.isotropy import SINGULAR_RTOL
from ..problem import DesignProblem
from .evaluator import PairEvaluator

__all__ = ["InfeasibleDesigns", "infeasible_designs"]

# Poses evaluated at a time: most infeasible designs fail within the first block.
_POSE_BLOCK = 8
_DESIGN_CHUNK = 1 << 15


@dataclass(frozen=True)
class InfeasibleDesigns:
    """The designs of a problem by why they have GII 0.

    Attributes
    ----------
    constraint : int
        Designs that break a constraint (never evaluated).
    unreachable : int
        Designs whose first failing pose (in workspace order) is unreachable.
    singular : int
        Designs whose first failing pose is singular.
    feasible : int
        The others (0 when the problem has no feasible design).
    requirement : int
        Designs that reach every pose, never singular, but break a requirement.
    """

    constraint: int
    unreachable: int
    singular: int
    feasible: int
    requirement: int = 0

    def to_dict(self) -> dict[str, int]:
        return asdict(self)

    def __str__(self) -> str:
        total = self.constraint + self.unreachable + self.singular + self.feasible + self.requirement
        parts = [
            f"{self.unreachable:,} first fail at an unreachable pose",
            f"{self.singular:,} at a singular one",
            f"{self.constraint:,} break a constraint",
        ]
        if self.requirement:
            parts.append(f"{self.requirement:,} break a requirement")
        return f"of {total:,} designs, " + ", ".join(parts)


def infeasible_designs(problem: DesignProblem) -> InfeasibleDesigns:
    """Count the designs of ``problem`` by why they are infeasible.

    Each allowed design is evaluated pose block by pose block and classed by
    the first pose (in workspace order) where it fails: unreachable there, or
    singular (sigma_min <= 1e-12 sigma_max, as for the GII's status). Exact and
    cheap: an infeasible design costs the poses up to its first failure.
    """
    evaluator = PairEvaluator(problem)
    n_poses = problem.workspace.size
    constraint = unreachable = singular = 0
    feasible = 0
    for start in range(0, problem.size, _DESIGN_CHUNK):
        indices = np.arange(start, min(start + _DESIGN_CHUNK, problem.size), dtype=np.int64)
        allowed = problem.satisfies_constraints(indices)
        constraint += int(np.count_nonzero(~allowed))
        live = indices[allowed]
        for first in range(0, n_poses, _POSE_BLOCK):
            if live.size == 0:
                break
            smin, smax, valid = evaluator.at_poses(live, np.arange(first, min(first + _POSE_BLOCK, n_poses)))
            failing = ~valid | (smin <= SINGULAR_RTOL * smax)
            failed = np.any(failing, axis=1)
            first_failure = np.argmax(failing, axis=1)[failed]
            unreachable_first = ~valid[failed, first_failure] if failed.any() else np.zeros(0, dtype=bool)
            unreachable += int(np.count_nonzero(unreachable_first))
            singular += int(np.count_nonzero(~unreachable_first))
            live = live[~failed]
        feasible += live.size
    if problem.requirements:
        # (Called when no design is feasible: each design that reaches every pose broke a requirement.)
        return InfeasibleDesigns(constraint, unreachable, singular, 0, feasible)
    return InfeasibleDesigns(constraint, unreachable, singular, feasible)
