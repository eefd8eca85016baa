"""Scaling matrices and the normalised design matrix (paper, section III).

A design matrix relates a joint-space quantity to a task-space quantity. The
task-space scaling matrix ``S_T = S'_R S'_T`` (eq. 11) holds what the task
demands, along axes rotated by ``S'_R``; the joint-space scaling matrix ``S_J``
holds what the actuators can give. Writing every quantity as its maximum times
a unity-bounded percentage removes the physical units, and the condition number
of the normalised matrix becomes a meaningful, dimensionless measure.
"""

from __future__ import annotations

import enum
from typing import cast

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .validation import check_finite, check_positive, check_square_matrix

__all__ = [
    "Relation",
    "joint_scaling",
    "normalization_factors",
    "normalized_matrix",
    "planar_rotation",
    "task_rotation",
    "task_scaling",
]


class Relation(enum.Enum):
    """How a model's design matrix relates the joint and task spaces.

    PARALLEL
        ``qdot = J xdot`` and task wrench ``f = J^T tau`` (eq. 2, 31). The model
        returns ``J`` with shape (..., m, n): actuators by task coordinates.
        Normalised: ``Jhat^T = S_T^-1 J^T S_J`` (eq. 9-12, with ``S'_R`` kept).
    SERIAL
        ``xdot = J qdot`` and ``tau = J^T f`` (eq. 28). The model returns ``J``
        with shape (..., n, m). Normalised: ``Jhat^T = S_J^-1 J^T S_T`` (eq. 29-30).
    MASS
        ``f = D xddot`` (eq. 25), also any impedance mapping task motion to task
        force. The model returns ``D`` with shape (..., n, n); ``S_J`` holds the
        maximum forces, ``S_T`` the maximum accelerations.
        Normalised: ``Dhat = S_J^-1 D S_T`` (eq. 26-27).
    VELOCITY
        ``xdot = J qdot`` (eq. 1) rated by velocities: ``S_T`` holds the maximum
        task velocities, ``S_J`` the maximum joint rates. The model returns ``J``
        with shape (..., n, m). Normalised: ``Jhat = S_T^-1 J S_J``, task
        velocity percentages per joint rate percentage.
    """

    PARALLEL = "parallel"
    SERIAL = "serial"
    MASS = "mass"
    VELOCITY = "velocity"


def planar_rotation(alpha: float) -> NDArray[np.float64]:
    """The planar ``S'_R`` of eq. 13 for an angle ``alpha`` in degrees.

    Returns
    -------
    ndarray, shape (2, 2)
        ``[[cos a, sin a], [-sin a, cos a]]``: rotates the desired force
        ellipse's axes (i', j') into the design matrix's task frame (i, j).
    """
    alpha = float(check_finite(alpha, "rotation"))
    c, s = np.cos(np.deg2rad(alpha)), np.sin(np.deg2rad(alpha))
    return np.array([[c, s], [-s, c]])


def task_rotation(size: int, rotation: float | ArrayLike | None = None) -> NDArray[np.float64]:
    """The task-space rotation ``S'_R`` for a task space of ``size`` coordinates.

    Parameters
    ----------
    size : int
        Number of task coordinates n.
    rotation : float or array_like, optional
        - None: the identity (specifications given in base coordinates, eq. 18);
        - a number: a planar angle alpha in degrees (eq. 13), applied to the first
          two coordinates (forces f_i, f_j); a third coordinate (the torque
          tau_k) is left as it is (eq. 34);
        - a 3 x 3 rotation matrix R: for n = 3 used as it is, for n = 6 as the
          block diagonal ``[[R, 0], [0, R]]`` of eq. 20;
        - an n x n matrix: used as it is (torques specified about a point not
          collocated with the end point give off-diagonal blocks, eq. 20).

    Returns
    -------
    ndarray, shape (n, n)
    """
    if rotation is None:
        return np.eye(size)
    if np.ndim(rotation) == 0:
        if size not in (2, 3):
            raise ValueError(
                f"rotation as a planar angle needs a task space of 2 or 3 coordinates, "
                f"got {size}; give a 3 x 3 rotation or a {size} x {size} matrix"
            )
        result = np.eye(size)
        result[:2, :2] = planar_rotation(cast(float, rotation))  # 0-d: one angle
        return result
    matrix = check_square_matrix(rotation, "rotation", invertible=True)
    if matrix.ndim != 2:
        raise ValueError(f"rotation must be a single matrix, got shape {matrix.shape}")
    if matrix.shape == (3, 3) and size == 6:
        if not np.allclose(matrix @ matrix.T, np.eye(3), atol=1e-9) or np.linalg.det(matrix) < 0:
            raise ValueError(f"rotation must be a proper rotation matrix, got {matrix.tolist()}")
        return np.block([[matrix, np.zeros((3, 3))], [np.zeros((3, 3)), matrix]])
    if matrix.shape != (size, size):
        raise ValueError(
            f"rotation must be a 3 x 3 rotation or a {size} x {size} matrix for a task "
            f"space of {size} coordinates, got shape {matrix.shape}"
        )
    return matrix


def task_scaling(maxima: ArrayLike, rotation: float | ArrayLike | None = None) -> NDArray[np.float64]:
    """The task-space scaling matrix ``S_T = S'_R S'_T`` (eq. 11).

    Parameters
    ----------
    maxima : array_like, shape (..., n)
        Maximum required task-space values along the rotated axes (i', j', ...),
        the diagonal of ``S'_T`` (eq. 14, 21, 36). Positive and finite.
    rotation : float or array_like, optional
        See :func:`task_rotation`.

    Returns
    -------
    ndarray, shape (..., n, n)

    Examples
    --------
    Eq. 37 of the paper:

    >>> task_scaling([1, 5, 10], rotation=30).round(3)
    array([[ 0.866,  2.5  ,  0.   ],
           [-0.5  ,  4.33 ,  0.   ],
           [ 0.   ,  0.   , 10.   ]])
    """
    maxima = check_positive(maxima, "maxima")
    if maxima.ndim == 0:
        raise ValueError(f"maxima must be a vector, got {maxima!r}")
    return task_rotation(maxima.shape[-1], rotation) * maxima[..., None, :]


def joint_scaling(maxima: ArrayLike) -> NDArray[np.float64]:
    """The joint-space scaling matrix ``S_J = Diag[maxima]`` (eq. 15, 22, 39).

    Parameters
    ----------
    maxima : array_like, shape (..., m)
        Maximum actuator capabilities (forces, torques) in the model's actuator
        order; positive and finite. Only ratios matter.

    Returns
    -------
    ndarray, shape (..., m, m)
    """
    maxima = check_positive(maxima, "maxima")
    if maxima.ndim == 0:
        raise ValueError(f"maxima must be a vector, got {maxima!r}")
    return maxima[..., :, None] * np.eye(maxima.shape[-1])


def normalized_matrix(
    matrix: ArrayLike,
    task_scaling: ArrayLike,
    joint_scaling: ArrayLike,
    relation: Relation | str,
) -> NDArray[np.float64]:
    """The normalised, unitless design matrix for one of the paper's relations.

    Parameters
    ----------
    matrix : array_like
        The design matrix as the model defines it (see :class:`Relation`):
        shape (..., m, n) for PARALLEL, (..., n, m) for SERIAL and VELOCITY, (..., n, n) for MASS.
    task_scaling : array_like, shape (..., n, n)
        ``S_T`` (eq. 11), non-singular.
    joint_scaling : array_like, shape (..., m, m)
        ``S_J``, non-singular.
    relation : Relation or str

    Returns
    -------
    ndarray
        PARALLEL: ``S_T^-1 J^T S_J``, shape (..., n, m) (eq. 10 with ``S'_R`` kept);
        SERIAL: ``S_J^-1 J^T S_T``, shape (..., m, n) (eq. 29-30);
        MASS: ``S_J^-1 D S_T``, shape (..., n, n) (eq. 27);
        VELOCITY: ``S_T^-1 J S_J``, shape (..., n, m) (eq. 1).
        Its singular values are those of the paper's ``Jhat`` or ``Dhat``.
    """
    relation = Relation(relation)
    matrix = check_finite(matrix, "matrix", ndim=2)
    s_t = check_square_matrix(task_scaling, "task_scaling", invertible=True)
    s_j = check_square_matrix(joint_scaling, "joint_scaling", invertible=True)
    rows, cols = matrix.shape[-2:]
    n, m = s_t.shape[-1], s_j.shape[-1]
    expected = {
        Relation.PARALLEL: (m, n),
        Relation.SERIAL: (n, m),
        Relation.MASS: (n, m),
        Relation.VELOCITY: (n, m),
    }[relation]
    if (rows, cols) != expected:
        raise ValueError(
            f"matrix has shape {matrix.shape[-2:]} but task_scaling is {n} x {n} and "
            f"joint_scaling is {m} x {m}: a {relation.value} design matrix must be "
            f"{expected[0]} x {expected[1]}"
        )
    left, transpose, right = normalization_factors(s_t, s_j, relation)
    return np.linalg.solve(left, np.swapaxes(matrix, -1, -2) if transpose else matrix) @ right


#: The relations' integer codes in compiled kernels (by :attr:`Relation.value`).
RELATION_CODES = {"parallel": 0, "serial": 1, "mass": 2, "velocity": 3}


def normalization_factors(
    task_scaling: NDArray[np.float64], joint_scaling: NDArray[np.float64], relation: Relation
) -> tuple[NDArray[np.float64], bool, NDArray[np.float64]]:
    """``(L, transpose, R)`` with the normalised matrix ``L^-1 op(J) R`` (see :func:`normalized_matrix`).

    ``op`` transposes when ``transpose``: PARALLEL ``(S_T, True, S_J)``, SERIAL ``(S_J, True, S_T)``,
    VELOCITY ``(S_T, False, S_J)``, MASS ``(S_J, False, S_T)``.
    """
    relation = Relation(relation)
    if relation in (Relation.PARALLEL, Relation.VELOCITY):
        return task_scaling, relation is Relation.PARALLEL, joint_scaling
    return joint_scaling, relation is Relation.SERIAL, task_scaling
