"""Shared kinematics of the planar serial arms: two-link inverse kinematics."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

__all__ = ["BRANCHES", "elbow_sign", "two_link_inverse"]

#: Elbow branches. "up": q2 <= 0, the elbow on the counter-clockwise side of
#: the line from the base to the wrist (above it for a target along +x);
#: "down": q2 >= 0. For a workspace symmetric about the base's j axis and a
#: diagonal S_T the two give the same GII (mirror images).
BRANCHES = ("up", "down")


def elbow_sign(branch: str) -> float:
    """The sign of q2 on an elbow ``branch``: -1 for "up", +1 for "down"."""
    return -1.0 if branch == "up" else 1.0


# Reachability tolerance on cos(q2): points on the workspace boundary of a
# design (fully stretched arm) count as reachable despite rounding.
_REACH_TOL = 1e-12


def two_link_inverse(
    wx: NDArray[np.float64],
    wy: NDArray[np.float64],
    l1: NDArray[np.float64],
    l2: NDArray[np.float64],
    branch: str,
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.bool_]]:
    """Joint angles (radians) of a planar two-link arm reaching ``(wx, wy)``.

    Parameters
    ----------
    wx, wy : ndarray, shape (...)
        The point to reach (the wrist), in the base frame.
    l1, l2 : ndarray, shape (...)
        Link lengths, both positive for a reachable point.
    branch : {"up", "down"}
        Elbow branch, see :data:`BRANCHES`.

    Returns
    -------
    q1, q2 : ndarray, shape (...)
    reachable : ndarray of bool, shape (...)
        False where the point lies outside the annulus ``|l1 - l2| <= r <= l1 + l2``
        or a link has zero length.
    """
    product = 2.0 * l1 * l2
    safe = np.where(product > 0, product, 1.0)
    cos_q2 = (wx * wx + wy * wy - l1 * l1 - l2 * l2) / safe
    reachable = (product > 0) & (np.abs(cos_q2) <= 1.0 + _REACH_TOL)
    cos_q2 = np.clip(cos_q2, -1.0, 1.0)
    q2 = elbow_sign(branch) * np.arccos(cos_q2)
    q1 = np.arctan2(wy, wx) - np.arctan2(l2 * np.sin(q2), l1 + l2 * np.cos(q2))
    return q1, q2, reachable
