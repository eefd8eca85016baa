"""The result of an optimisation, in the manner of SciPy's ``OptimizeResult``."""

from __future__ import annotations

from dataclasses import asdict, dataclass, field

__all__ = ["OptimizeResult", "best_design_result"]


@dataclass
class OptimizeResult:
    """The best design of a gridded design space and how it was found.

    Attributes
    ----------
    x : dict of str to float
        The best design: design-space parameters, then fixed ones.
    fun : float
        Its GII (eq. 4), the maximum over the design space (eq. 5).
    index : int
        Its flat index in the design space; ties in GII go to the lowest index.
    sigma_min, sigma_max : float
        Its smallest and largest singular values over the workspace.
    worst_poses : dict
        ``{"sigma_min": pose, "sigma_max": pose}``, each pose by coordinate name.
    success : bool
        False when no design is feasible (every GII is 0).
    message : str
    nfev : int
        Matrix evaluations (design-pose pairs) made.
    brute_force_evaluations : int
        |P| x |W|, what exhaustive search of the unconstrained space costs.
    nit : int
        Iterations: Culling's rounds of candidate evaluation after the first
        pass; for exhaustive search, the blocks of designs evaluated.
    designs, poses : int
        |P| and |W|.
    candidates : int
        Designs evaluated over the whole workspace.
    survivors : list of int
        Designs left after each iteration (the first entry after the first pass).
    seconds : float
        Wall time.
    method : str
    """

    x: dict[str, float]
    fun: float
    index: int
    sigma_min: float
    sigma_max: float
    worst_poses: dict[str, dict[str, float]]
    success: bool
    message: str
    nfev: int
    brute_force_evaluations: int
    nit: int
    designs: int
    poses: int
    candidates: int
    survivors: list[int] = field(default_factory=list)
    seconds: float = 0.0
    method: str = ""

    @property
    def gii(self) -> float:
        """Alias of :attr:`fun`."""
        return self.fun

    @property
    def evaluation_fraction(self) -> float:
        """``nfev / brute_force_evaluations``."""
        return self.nfev / self.brute_force_evaluations

    def to_dict(self) -> dict:
        return asdict(self)

    def __str__(self) -> str:
        design = " ".join(f"{k}={v:g}" for k, v in self.x.items())
        return (
            f"{self.method}: GII {self.fun:.4f} at {design}\n"
            f"  {self.nfev:,} matrix evaluations of {self.brute_force_evaluations:,} "
            f"({100 * self.evaluation_fraction:.3f} %), {self.nit} iterations, "
            f"{self.seconds:.2f} s; {self.message}"
        )


def best_design_result(problem, isotropy, index: int, **stats) -> OptimizeResult:
    """An :class:`OptimizeResult` for design ``index`` of ``problem``.

    ``isotropy`` is the :class:`~isoscale.numerics.isotropy.GlobalIsotropy` of
    that one design (batch shape (1,)); ``stats`` fill the counting fields.
    """
    from ..numerics.isotropy import STATUS_MESSAGES

    poses, names = problem.poses, problem.model.pose_names
    gii = float(isotropy.gii[0])
    success = gii > 0
    message = "optimum found" if success else "no feasible design: " + STATUS_MESSAGES[int(isotropy.status[0])]
    return OptimizeResult(
        x=problem.params(index),
        fun=gii,
        index=int(index),
        sigma_min=float(isotropy.sigma_min[0]),
        sigma_max=float(isotropy.sigma_max[0]),
        worst_poses={
            "sigma_min": dict(zip(names, poses[isotropy.pose_of_sigma_min[0]].tolist(), strict=True)),
            "sigma_max": dict(zip(names, poses[isotropy.pose_of_sigma_max[0]].tolist(), strict=True)),
        },
        success=success,
        message=message,
        brute_force_evaluations=problem.brute_force_evaluations,
        designs=problem.size,
        poses=problem.workspace.size,
        **stats,
    )
