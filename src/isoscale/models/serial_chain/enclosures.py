"""Compiled design enclosures of the serial chains' Jacobians (cell culling), joint-space poses only.

At a fixed joint configuration, with the design's angles (twists, offsets; a URDF chain's
origins' rotations are constants) at one value, every joint axis ``z_i`` and every frame's
rotation is fixed, and every joint origin ``o_i`` and the task point ``c`` are affine in the
lengths: each length ``l`` moves every point after its translation by ``l u`` (``u`` the frame
axis it translates along). A revolute column ``(z_i x (c - o_i), z_i)`` and a prismatic one
``(z_i, 0)`` are therefore affine in the design's lengths, with the constant partial
derivatives ``z_i x sum(u)`` (the sum over the translations by that length after ``o_i``). The
exact range of an entry over a box is its value at the centre plus ``|derivative| x half-width``
summed over the lengths (no overestimation: the bound is attained at a corner), widened by
1e-12 of the chain's size for the floating-point evaluation.

An angle design parameter that is not single-valued in the box gives no bound (False): the
models ask cell culling to split cells along their angle parameters first
(``single_valued_in_cells``), so that every cell has them at one value. Task-space poses go
through the inverse kinematics: the models have no design enclosure for them.
"""

import math

import numpy as np
from numba import njit

from .kernel import (
    _HEAD,
    _PER_JOINT,
    _ROWS,
    _URDF_HEAD,
    _URDF_RECORD,
    _rows,
    _within_limits,
    moved_by,
    turned_about,
    turned_by_origin,
)

# The enclosure is widened by this fraction of the chain's size (its rows of velocities) and of
# one (its rows of axes): the floating-point evaluation's rounding, a few ulps per joint.
MARGIN = 1e-12


@njit(cache=True, inline="always")
def _centre(options, lower, upper, base, e):
    """Entry ``e`` (0 a, 1 alpha, 2 d, 3 theta) of the joint at ``base`` at the box's centre, and
    its half-width (0 for a constant); a design angle is in degrees."""
    source = options[base + 5 + e]
    if source < 0:
        return options[base + 1 + e], 0.0
    s = int(source)
    value = 0.5 * (lower[s] + upper[s])
    if e == 1 or e == 3:
        return math.radians(value), 0.0
    return value, 0.5 * (upper[s] - lower[s])


@njit(cache=True)
def _add_column(
    geometry, column, revolute, factor, cx, cy, cz, sources, first, coefficient, centre, derivative
):
    """Add ``factor`` times a joint's column at the centre, ``(z x (c - o), z)`` (revolute) or
    ``(z, 0)``, to ``centre`` (six entries), and its derivatives per design column (rows v) to
    ``derivative`` (n_design, 3).

    ``geometry[0:3, column]`` is the joint's origin and ``geometry[3:6, column]`` its axis;
    ``geometry[6:9, t]`` the direction of translation ``t``, whose length is design column
    ``sources[t]`` (-1: a constant, or one value in the box); the translations from ``first`` on
    move the task point ``c`` but not the origin. ``coefficient`` (n_design, 3): scratch.
    """
    zx, zy, zz = geometry[3, column], geometry[4, column], geometry[5, column]
    if not revolute:
        centre[0] += factor * zx
        centre[1] += factor * zy
        centre[2] += factor * zz
        return
    ux, uy, uz = cx - geometry[0, column], cy - geometry[1, column], cz - geometry[2, column]
    centre[0] += factor * (zy * uz - zz * uy)
    centre[1] += factor * (zz * ux - zx * uz)
    centre[2] += factor * (zx * uy - zy * ux)
    centre[3] += factor * zx
    centre[4] += factor * zy
    centre[5] += factor * zz
    for s in range(coefficient.shape[0]):
        coefficient[s, 0] = coefficient[s, 1] = coefficient[s, 2] = 0.0
    for t in range(first, sources.size):
        s = sources[t]
        if s >= 0:
            coefficient[s, 0] += geometry[6, t]
            coefficient[s, 1] += geometry[7, t]
            coefficient[s, 2] += geometry[8, t]
    for s in range(coefficient.shape[0]):
        gx, gy, gz = coefficient[s, 0], coefficient[s, 1], coefficient[s, 2]
        derivative[s, 0] += factor * (zy * gz - zz * gy)
        derivative[s, 1] += factor * (zz * gx - zx * gz)
        derivative[s, 2] += factor * (zx * gy - zy * gx)


@njit(cache=True)
def _write(out_lo, out_hi, column, rows, centre, derivative, half, margin_v, margin_w):
    """Column ``column`` of the bounds: the task's rows of ``centre +- sum |derivative| half``,
    widened by the margins (of the rows of velocities and of axes); zeroes ``centre`` and
    ``derivative`` for the next column."""
    radius_x, radius_y, radius_z = 0.0, 0.0, 0.0
    for s in range(half.size):
        radius_x += abs(derivative[s, 0]) * half[s]
        radius_y += abs(derivative[s, 1]) * half[s]
        radius_z += abs(derivative[s, 2]) * half[s]
        derivative[s, 0] = derivative[s, 1] = derivative[s, 2] = 0.0
    for i in range(out_lo.shape[0]):
        r = rows[i]
        if r < 3:
            radius = margin_v + (radius_x if r == 0 else (radius_y if r == 1 else radius_z))
        else:
            radius = margin_w
        out_lo[i, column] = centre[r] - radius
        out_hi[i, column] = centre[r] + radius
    for e in range(6):
        centre[e] = 0.0


@njit(cache=True)
def serial_chain_designs(lower, upper, pose, options, out_lo, out_hi):
    """Entrywise bounds of a DH (or modified DH) chain's Jacobian rows (:func:`.kernel.serial_chain`)
    over the design box ``[lower, upper]`` at one joint-space pose (see the module).

    False for a task-space chain, at a pose outside the joint limits (no matrix there), and where
    an angle design parameter (a twist or an offset) is not single-valued in the box.
    """
    if options[9] == 1.0 or not _within_limits(options, pose):
        return False
    n = int(options[0])
    modified = options[1] == 1.0
    rows = _rows(options, _ROWS)
    for k in range(n):
        base = _HEAD + _PER_JOINT * k
        for e in (1, 3):
            source = options[base + 5 + e]
            if source >= 0 and lower[int(source)] != upper[int(source)]:
                return False
    # Per joint: origin and axis (columns k), and the directions of its translations by a and d
    # (2k, 2k + 1), with their lengths' design columns.
    geometry = np.empty((9, 2 * n))
    sources = np.full(2 * n, -1, dtype=np.int64)
    half = np.zeros(lower.size)
    for s in range(lower.size):
        half[s] = 0.5 * (upper[s] - lower[s])
    size = abs(options[3]) + abs(options[4]) + abs(options[5])
    r00, r01, r02, r10, r11, r12, r20, r21, r22 = 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0
    px, py, pz = 0.0, 0.0, 0.0
    for k in range(n):
        base = _HEAD + _PER_JOINT * k
        a, ha = _centre(options, lower, upper, base, 0)
        d, hd = _centre(options, lower, upper, base, 2)
        theta, _ = _centre(options, lower, upper, base, 3)
        if options[base + 6] < 0:
            ca, sa = options[base + 9], options[base + 10]
        else:
            alpha, _ = _centre(options, lower, upper, base, 1)
            ca, sa = math.cos(alpha), math.sin(alpha)
        if options[base] == 0.0:
            theta += math.radians(pose[k])
        else:
            d += pose[k]
        size += abs(a) + ha + abs(d) + hd
        sources[2 * k] = int(options[base + 5]) if ha > 0.0 else -1
        sources[2 * k + 1] = int(options[base + 7]) if hd > 0.0 else -1
        ct, st = math.cos(theta), math.sin(theta)
        if modified:
            geometry[6, 2 * k], geometry[7, 2 * k], geometry[8, 2 * k] = r00, r10, r20
            px, py, pz = px + a * r00, py + a * r10, pz + a * r20
            r01, r02 = r01 * ca + r02 * sa, -r01 * sa + r02 * ca
            r11, r12 = r11 * ca + r12 * sa, -r11 * sa + r12 * ca
            r21, r22 = r21 * ca + r22 * sa, -r21 * sa + r22 * ca
        geometry[0, k], geometry[1, k], geometry[2, k] = px, py, pz
        geometry[3, k], geometry[4, k], geometry[5, k] = r02, r12, r22
        geometry[6, 2 * k + 1], geometry[7, 2 * k + 1], geometry[8, 2 * k + 1] = r02, r12, r22
        px, py, pz = px + d * r02, py + d * r12, pz + d * r22
        r00, r01 = r00 * ct + r01 * st, -r00 * st + r01 * ct
        r10, r11 = r10 * ct + r11 * st, -r10 * st + r11 * ct
        r20, r21 = r20 * ct + r21 * st, -r20 * st + r21 * ct
        if not modified:
            geometry[6, 2 * k], geometry[7, 2 * k], geometry[8, 2 * k] = r00, r10, r20
            px, py, pz = px + a * r00, py + a * r10, pz + a * r20
            r01, r02 = r01 * ca + r02 * sa, -r01 * sa + r02 * ca
            r11, r12 = r11 * ca + r12 * sa, -r11 * sa + r12 * ca
            r21, r22 = r21 * ca + r22 * sa, -r21 * sa + r22 * ca
    tx, ty, tz = options[3], options[4], options[5]
    cx, cy, cz = moved_by(px, py, pz, r00, r01, r02, r10, r11, r12, r20, r21, r22, tx, ty, tz)
    coefficient = np.empty((lower.size, 3))
    derivative = np.zeros((lower.size, 3))
    centre = np.zeros(6)
    for k in range(n):
        # DH: the origin is before the joint's own d and a; modified DH: after its a.
        first = 2 * k + 1 if modified else 2 * k
        revolute = options[_HEAD + _PER_JOINT * k] == 0.0
        _add_column(geometry, k, revolute, 1.0, cx, cy, cz, sources, first, coefficient, centre, derivative)
        _write(out_lo, out_hi, k, rows, centre, derivative, half, MARGIN * size, MARGIN)
    return True


@njit(cache=True, inline="always")
def _translation(options, lower, upper, base, e):
    """Coordinate ``e`` of the origin of the URDF record at ``base`` at the box's centre, and its
    half-width (0 for a constant)."""
    source = options[base + 4 + e]
    if source < 0:
        return options[base + 1 + e], 0.0
    s = int(source)
    return 0.5 * (lower[s] + upper[s]), 0.5 * (upper[s] - lower[s])


@njit(cache=True)
def urdf_chain_designs(lower, upper, pose, options, out_lo, out_hi):
    """Entrywise bounds of a URDF chain's Jacobian rows (:func:`.kernel.urdf_chain`) over the box
    ``[lower, upper]`` of its origins' coordinates at one joint-space pose (see the module); a
    mimic joint's column, times its factor, is summed into its leader's before the bound is
    taken (exact too). False at a pose outside the joint limits (a mimic joint's included).
    """
    n = int(options[0])
    rows = _rows(options, 5)
    columns = out_lo.shape[1]
    movable = 0
    for k in range(n):
        kind = options[_URDF_HEAD + _URDF_RECORD * k]
        if kind == 0.0 or kind == 1.0:
            movable += 1
    # Per movable joint: origin, axis (columns j < movable), its record and its leader; per
    # record the directions of its three translations (columns 3k + e).
    geometry = np.empty((9, max(movable, 3 * n)))
    sources = np.full(3 * n, -1, dtype=np.int64)
    first = np.empty(movable, dtype=np.int64)
    leaders = np.empty(movable, dtype=np.int64)
    factors = np.empty(movable)
    revolute = np.empty(movable, dtype=np.bool_)
    half = np.zeros(lower.size)
    for s in range(lower.size):
        half[s] = 0.5 * (upper[s] - lower[s])
    size = abs(options[2]) + abs(options[3]) + abs(options[4])
    r00, r01, r02, r10, r11, r12, r20, r21, r22 = 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0
    px, py, pz = 0.0, 0.0, 0.0
    column = 0
    for k in range(n):
        base = _URDF_HEAD + _URDF_RECORD * k
        kind = options[base]
        if kind == 3.0:
            q = pose[int(options[base + 21])]
            if not (options[base + 19] <= q <= options[base + 20]):
                return False
            continue
        x, hx = _translation(options, lower, upper, base, 0)
        y, hy = _translation(options, lower, upper, base, 1)
        z, hz = _translation(options, lower, upper, base, 2)
        size += abs(x) + hx + abs(y) + hy + abs(z) + hz
        for e, h in ((0, hx), (1, hy), (2, hz)):
            if h > 0.0:
                sources[3 * k + e] = int(options[base + 4 + e])
        geometry[6, 3 * k], geometry[7, 3 * k], geometry[8, 3 * k] = r00, r10, r20
        geometry[6, 3 * k + 1], geometry[7, 3 * k + 1], geometry[8, 3 * k + 1] = r01, r11, r21
        geometry[6, 3 * k + 2], geometry[7, 3 * k + 2], geometry[8, 3 * k + 2] = r02, r12, r22
        px, py, pz = moved_by(px, py, pz, r00, r01, r02, r10, r11, r12, r20, r21, r22, x, y, z)
        r00, r01, r02, r10, r11, r12, r20, r21, r22 = turned_by_origin(
            r00, r01, r02, r10, r11, r12, r20, r21, r22, options, base + 7
        )
        if kind == 2.0:
            continue
        q = options[base + 22] * pose[int(options[base + 21])] + options[base + 23]
        if not (options[base + 19] <= q <= options[base + 20]):
            return False
        ux, uy, uz = options[base + 16], options[base + 17], options[base + 18]
        zx = r00 * ux + r01 * uy + r02 * uz
        zy = r10 * ux + r11 * uy + r12 * uz
        zz = r20 * ux + r21 * uy + r22 * uz
        geometry[0, column], geometry[1, column], geometry[2, column] = px, py, pz
        geometry[3, column], geometry[4, column], geometry[5, column] = zx, zy, zz
        first[column] = 3 * (k + 1)
        leaders[column] = int(options[base + 21])
        factors[column] = options[base + 24]
        revolute[column] = kind == 0.0
        if kind == 0.0:
            r00, r01, r02, r10, r11, r12, r20, r21, r22 = turned_about(
                r00, r01, r02, r10, r11, r12, r20, r21, r22, ux, uy, uz, math.radians(q)
            )
        else:
            px, py, pz = px + q * zx, py + q * zy, pz + q * zz
            size += abs(q)
        column += 1
    tx, ty, tz = options[2], options[3], options[4]
    cx, cy, cz = moved_by(px, py, pz, r00, r01, r02, r10, r11, r12, r20, r21, r22, tx, ty, tz)
    coefficient = np.empty((lower.size, 3))
    derivative = np.zeros((lower.size, 3))
    centre = np.zeros(6)
    for j in range(columns):
        # Output column j: its movable joints' columns times their factors (a mimic joint's in
        # its leader's), the derivatives summed before the bound is taken; the margin grows with
        # the factors.
        weight = 1.0
        for c in range(movable):
            if leaders[c] == j:
                weight += abs(factors[c])
                _add_column(
                    geometry, c, revolute[c], factors[c], cx, cy, cz, sources, first[c], coefficient, centre,
                    derivative,
                )  # fmt: skip
        _write(out_lo, out_hi, j, rows, centre, derivative, half, MARGIN * size * weight, MARGIN * weight)
    return True
