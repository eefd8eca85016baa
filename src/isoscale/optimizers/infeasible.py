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
        Designs that cannot reach some workspace pose.
    singular : int
        Designs that reach every pose but are singular at one.
    feasible : int
        The others (0 when the problem has no feasible design).
    """

    constraint: int
    unreachable: int
    singular: int
    feasible: int

    def to_dict(self) -> dict[str, int]:
        return asdict(self)

    def __str__(self) -> str:
        total = self.constraint + self.unreachable + self.singular + self.feasible
        parts = [
            f"{self.unreachable:,} cannot reach every workspace pose",
            f"{self.singular:,} are singular at a pose",
            f"{self.constraint:,} break a constraint",
        ]
        return f"of {total:,} designs, " + ", ".join(parts)


def infeasible_designs(problem: DesignProblem) -> InfeasibleDesigns:
    """Count the designs of ``problem`` by why they are infeasible (the GII's status, eq. 4).

    Each allowed design is evaluated pose block by pose block until it is
    shown unreachable (which decides, as in the GII's status); a design
    singular at a pose is followed to the end, since a later unreachable pose
    takes precedence. Exact, and cheap when designs fail early.
    """
    evaluator = PairEvaluator(problem)
    n_poses = problem.workspace.size
    constraint = unreachable = singular = feasible = 0
    for start in range(0, problem.size, _DESIGN_CHUNK):
        indices = np.arange(start, min(start + _DESIGN_CHUNK, problem.size), dtype=np.int64)
        allowed = problem.satisfies_constraints(indices)
        constraint += int(np.count_nonzero(~allowed))
        live = indices[allowed]
        seen_singular = np.zeros(live.size, dtype=bool)
        for first in range(0, n_poses, _POSE_BLOCK):
            if live.size == 0:
                break
            smin, smax, valid = evaluator.at_poses(live, np.arange(first, min(first + _POSE_BLOCK, n_poses)))
            out = ~np.all(valid, axis=1)
            seen_singular |= np.any(smin <= SINGULAR_RTOL * smax, axis=1)
            unreachable += int(np.count_nonzero(out))
            live, seen_singular = live[~out], seen_singular[~out]
        singular += int(np.count_nonzero(seen_singular))
        feasible += int(np.count_nonzero(~seen_singular))
    return InfeasibleDesigns(constraint, unreachable, singular, feasible)
