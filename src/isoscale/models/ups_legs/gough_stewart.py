"""The Gough-Stewart platform: a hexapod of six prismatic UPS legs (parallel relation, eq. 9-12).

Legs k = 0, 1, 2 come in pairs: leg 2k joins the base point at angle ``120 k - base_spread / 2`` to
the platform point at ``120 k - 60 + platform_spread / 2``, leg 2k+1 the base point at
``120 k + base_spread / 2`` to the platform point at ``120 k + 60 - platform_spread / 2`` (degrees
about the vertical axis; base points ``b_i = base_radius (cos, sin, 0)``, platform points
``p_i = platform_radius (cos, sin, 0)`` in the platform frame). At the pose ``t = (x, y, z)``,
``R = Rz(yaw) Ry(pitch) Rx(roll)``, leg i is ``L_i = t + R p_i - b_i`` with direction
``u_i = L_i / |L_i|``, and row i of the inverse Jacobian (leg rates from the platform twist
``[v; w]`` at its origin) is ``[u_i^T, ((R p_i) x u_i)^T]``. A pose where a leg length leaves
``[leg_min, leg_max]`` is unreachable.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from ...numerics.scaling import Relation
from ..base import Coordinate, columns
from ..task_rows import read_task
from . import NO_LIMIT, LegPlatform

__all__ = ["GoughStewart", "leg_angles"]


def leg_angles(base_spread: NDArray[np.float64], platform_spread: NDArray[np.float64]):
    """The base and platform joint angles (radians) of the six legs, each shape (..., 6)."""
    k = np.arange(3) * 120.0
    base = np.stack([k - base_spread[..., None] / 2, k + base_spread[..., None] / 2], axis=-1)
    platform = np.stack(
        [k - 60 + platform_spread[..., None] / 2, k + 60 - platform_spread[..., None] / 2], axis=-1
    )
    shape = (*base.shape[:-2], 6)
    return np.deg2rad(base.reshape(shape)), np.deg2rad(platform.reshape(shape))


class GoughStewart(LegPlatform):
    """A 6-UPS hexapod with its joints in pairs on a base circle and a platform circle."""

    name = "gough-stewart"
    summary = "Gough-Stewart platform: six prismatic UPS legs in pairs (hexapod)"
    relation = Relation.PARALLEL
    # benchmarks/bench_cells.py (README, "Cell culling"): 1.5 x Culling's speed at 10^6 designs,
    # 63 x at 10^8 with six free parameters; not measured faster below.
    prefers_cells = True
    cells_from_designs = 1_000_000
    design_parameters = (
        Coordinate("base_radius", "length", "radius of the base joint circle", minimum=0.0),
        Coordinate("platform_radius", "length", "radius of the platform joint circle", minimum=0.0),
        Coordinate(
            "base_spread", "angle", "angle between the two base joints of a pair", minimum=0.0, maximum=120.0
        ),
        Coordinate(
            "platform_spread",
            "angle",
            "angle between the two platform joints of a pair",
            minimum=0.0,
            maximum=120.0,
        ),
        Coordinate("leg_min", "length", "shortest leg", default=0.0, minimum=0.0),
        # No upper limit by default: 1e30 in any length unit (design values are finite numbers).
        Coordinate("leg_max", "length", "longest leg (default: no limit)", default=NO_LIMIT, minimum=0.0),
    )
    pose_coordinates = read_task("spatial").pose_coordinates()
    task_coordinates = read_task("spatial").task_coordinates()
    actuator_coordinates = tuple(Coordinate(f"f{i + 1}", "force", f"leg {i + 1}") for i in range(6))

    def points(self, design: NDArray[np.float64]) -> tuple[NDArray[np.float64], ...]:
        """Base points (base frame), platform points (platform frame), each (..., 6, 3), leg_min and
        leg_max (...) at each design."""
        rb, rp, sb, sp = columns(design[..., :4])
        base_angle, platform_angle = leg_angles(sb, sp)
        zeros = np.zeros_like(base_angle)
        base = rb[..., None, None] * np.stack([np.cos(base_angle), np.sin(base_angle), zeros], -1)
        local = rp[..., None, None] * np.stack([np.cos(platform_angle), np.sin(platform_angle), zeros], -1)
        return base, local, design[..., 4], design[..., 5]

    def design_enclosure(self):
        from .enclosures import gough_stewart_designs

        return gough_stewart_designs

    def compiled(self):
        from .kernel import gough_stewart

        return gough_stewart, np.zeros(1)
