"""The compiled inverse Jacobian of a parallel robot described by its legs, one (design, pose) at a time.

See :mod:`isoscale.models.legs` for the formulas and the NumPy version the tests hold this to;
:mod:`.layout` says where each value is in ``options``. This module imports Numba: the model
imports it only when a compiled kernel is needed.
"""

import math

from numba import njit

from .._geometry import full_pose, pick
from .layout import (
    BASE,
    BRANCH,
    CRANK,
    CRANK_LEG,
    HEADER,
    KIND,
    LOWER,
    PLATFORM,
    RECORD,
    ROD,
    ROD_LEG,
    SIDE,
    UPPER,
    VECTOR,
    ZERO,
)


@njit(cache=True, inline="always")
def _entry(design, options, k):
    """The entry at ``options[k:k + 3]``: ``offset + factor * design[column]``."""
    column = options[k]
    if column >= 0.0:
        return options[k + 2] + options[k + 1] * design[int(column)]
    return options[k + 2]


@njit(cache=True, inline="always")
def _point(design, options, k, c, s):
    """The point at ``options[k:k + 10]``, turned by the angle of cosine c and sine s about z."""
    a, b, z = _entry(design, options, k + 1), _entry(design, options, k + 4), _entry(design, options, k + 7)
    if options[k] > 0.0:  # polar: radius, angle (deg), z
        angle = math.radians(b)
        a, b = a * math.cos(angle), a * math.sin(angle)
    return c * a - s * b, s * a + c * b, z


@njit(cache=True, inline="always")
def _turned(options, k, c, s):
    """The vector at ``options[k:k + 3]`` turned about z."""
    x, y = options[k], options[k + 1]
    return c * x - s * y, s * x + c * y, options[k + 2]


@njit(cache=True, inline="always")
def _dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


@njit(cache=True, inline="always")
def _cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


@njit(cache=True, inline="always")
def crank_elbow(w, axis, zero, side, crank, rod, radial, branch):
    """The crank's end ``E - b`` closing ``|w - (E - b)| = rod`` on the chosen branch, and whether it does.

    ``w = P - b``; the crank turns about ``axis`` in the plane of ``zero`` and ``side``;
    ``branch`` +-1: the end farther along (or against) ``radial``, the base point's radial
    direction within that plane; +-2: the sign of ``s . dE/dq = (w - e) . (axis x e)``.
    """
    a = 2.0 * crank * _dot(w, zero)
    b = 2.0 * crank * _dot(w, side)
    k = _dot(w, w) + crank * crank - rod * rod
    norm = math.hypot(a, b)
    if norm == 0.0 or abs(k) > norm:
        return (0.0, 0.0, 0.0), False
    centre, half = math.atan2(b, a), math.acos(k / norm)
    best, best_score = (0.0, 0.0, 0.0), 0.0
    for sign in (1.0, -1.0):
        q = centre + sign * half
        cq, sq = crank * math.cos(q), crank * math.sin(q)
        e = (cq * zero[0] + sq * side[0], cq * zero[1] + sq * side[1], cq * zero[2] + sq * side[2])
        if abs(branch) == 2.0:
            score = branch * _dot((w[0] - e[0], w[1] - e[1], w[2] - e[2]), _cross(axis, e))
        else:
            score = branch * _dot(e, radial)
        if sign > 0.0 or score > best_score:
            best, best_score = e, score
    return best, True


@njit(cache=True, inline="always")
def radial_in_plane(b, axis, zero):
    """The unit radial direction of the base point ``b`` (from the z axis) within the crank's plane,
    or ``zero`` where it has none there (``b`` on the z axis, or an axis along the radius)."""
    r = math.hypot(b[0], b[1])
    if r <= 1e-12 * (abs(b[2]) + 1.0):
        return zero
    rho = (b[0] / r, b[1] / r, 0.0)
    along = _dot(rho, axis)
    x, y, z = rho[0] - along * axis[0], rho[1] - along * axis[1], rho[2] - along * axis[2]
    norm = math.sqrt(x * x + y * y + z * z)
    if norm < 1e-9:
        return zero
    return (x / norm, y / norm, z / norm)


@njit(cache=True)
def legs(design, pose, options, out):
    """The n x m inverse Jacobian of the legs: row i ``[s_i, (R p_i) x s_i] / (s_i . dE_i/dq_i)``,
    the task's m columns; False where a leg cannot close, leaves its limits, or is singular."""
    given, symmetry, m = int(options[0]), int(options[1]), int(options[2])
    t, r = full_pose(pose, options, HEADER, m)
    for copy in range(symmetry):
        turn = 2.0 * math.pi * copy / symmetry
        c, s = math.cos(turn), math.sin(turn)
        for g in range(given):
            k = HEADER + m + RECORD * g
            kind = int(options[k + KIND])
            b = _point(design, options, k + BASE, c, s)
            p = _point(design, options, k + PLATFORM, c, s)
            arm = (
                r[0] * p[0] + r[1] * p[1] + r[2] * p[2],
                r[3] * p[0] + r[4] * p[1] + r[5] * p[2],
                r[6] * p[0] + r[7] * p[1] + r[8] * p[2],
            )
            w = (t[0] + arm[0] - b[0], t[1] + arm[1] - b[1], t[2] + arm[2] - b[2])
            lower, upper = _entry(design, options, k + LOWER), _entry(design, options, k + UPPER)
            if kind == ROD_LEG:
                length = math.sqrt(_dot(w, w))
                if not (lower <= length <= upper) or length == 0.0:
                    return False
                rod, drive = w, length
            else:
                vector = _turned(options, k + VECTOR, c, s)
                length = _entry(design, options, k + ROD)
                if kind == CRANK_LEG:
                    zero, side = _turned(options, k + ZERO, c, s), _turned(options, k + SIDE, c, s)
                    crank = _entry(design, options, k + CRANK)
                    radial = radial_in_plane(b, vector, zero)
                    e, closed = crank_elbow(w, vector, zero, side, crank, length, radial, options[k + BRANCH])
                    if not closed:
                        return False
                    rod = (w[0] - e[0], w[1] - e[1], w[2] - e[2])
                    drive = _dot(rod, _cross(vector, e))
                else:
                    along = _dot(w, vector)
                    disc = along * along - _dot(w, w) + length * length
                    if disc < 0.0:
                        return False
                    q = along + options[k + BRANCH] * math.sqrt(disc)
                    if not (lower <= q <= upper):
                        return False
                    rod = (w[0] - q * vector[0], w[1] - q * vector[1], w[2] - q * vector[2])
                    drive = _dot(rod, vector)
                if drive == 0.0:
                    return False
            moment = _cross(arm, rod)
            i = copy * given + g
            for j in range(m):
                out[i, j] = (
                    pick(int(options[HEADER + j]), rod[0], rod[1], rod[2], moment[0], moment[1], moment[2])
                    / drive
                )
    return True
