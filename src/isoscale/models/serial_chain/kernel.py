"""The compiled per-pair Jacobian and inverse kinematics of :class:`~isoscale.models.SerialChain` and
:class:`~isoscale.models.UrdfChain`.

The chain travels as the flat array of :meth:`SerialChain.encoded_options`:
``[n, convention (0 dh, 1 mdh), m (the task's row count),
reference point x y z (where the task's torques are taken), tool point x y z,
poses (0 joint, 1 task), the task's rows in the order of S_T (6 slots, each an index into
[v_x v_y v_z w_x w_y w_z], -1 unused), the index of each of x y z roll pitch yaw in a
task-space pose (6 slots, -1: free)]``, then, per joint, ``[type (0 R, 1 P), a, alpha, d,
theta, and the design column of each of the four (-1: the constant)]``
(angles in radians), then the seed of the inverse kinematics (joint values), then, if a
joint has limits, every joint's lower and upper limit (widened by the tolerance).
A joint-space pair keeps every frame in scalars (no allocation): a first pass
finds the task point, a second builds the columns.
"""

import math

import numpy as np
from numba import njit

from .._geometry import rotation_rpy

_HEAD = 22
_PER_JOINT = 11
_ROWS = 10  # where the rows start in the head
_SLOTS = 16  # where the pose slots start
# Inverse kinematics (see SerialChain): continuation steps from the seed's pose to the
# target, Newton iterations per step, and the tolerances relative to the chain's size.
IK_STEPS = 10
_IK_ITERATIONS = 8
_IK_FINAL_ITERATIONS = 30
_IK_STEP_TOLERANCE = 1e-6
_IK_TOLERANCE = 1e-12


# Plain @njit, not inline="always": Numba's IR inlining of this small function costs ~25 ns a
# call here, LLVM's inlining nothing.
@njit(cache=True)
def _entry(options, design, base, e):
    """Entry ``e`` (0 a, 1 alpha, 2 d, 3 theta) of the joint at ``base``; a design angle is in degrees."""
    source = options[base + 5 + e]
    if source < 0:
        return options[base + 1 + e]
    value = design[int(source)]
    return math.radians(value) if e == 1 or e == 3 else value


@njit(cache=True, inline="always")
def _rows(options, at):
    """The six row slots at ``options[at:at + 6]`` (the task's rows, then -1s), as integers."""
    return (
        int(options[at]), int(options[at + 1]), int(options[at + 2]),
        int(options[at + 3]), int(options[at + 4]), int(options[at + 5]),
    )  # fmt: skip


@njit(cache=True, inline="always")
def _layout(rows, m):
    """How :func:`_column` writes the rows: 0 the six in order, 1 ``v`` (x y z), 2 ``v_x v_y
    w_z`` (the named tasks' fast paths), 3 any other rows (one at a time)."""
    if rows[0] == 0 and rows[1] == 1:
        if m == 6 and rows[2] == 2 and rows[3] == 3 and rows[4] == 4 and rows[5] == 5:
            return 0
        if m == 3 and rows[2] == 2:
            return 1
        if m == 3 and rows[2] == 5:
            return 2
    return 3


@njit(cache=True)
def _chain(options, design, q, tx, ty, tz, out, write):
    """The last link frame at joint values ``q`` (degrees for R), and, if ``write``, the task rows
    of the Jacobian of its point ``t`` into ``out`` (shape (m, n): the head's rows, in order).

    Returns the frame as ``(r, p)`` (9 + 3 scalars) and the point ``p + R t``. One pass over the
    joints keeps the frame in loop-carried scalars (tuples passed between functions are several
    times slower) and stores each joint's axis and origin (in ``out`` itself for a task of six
    rows); the columns follow once the point is known.
    """
    n = int(options[0])
    modified = options[1] == 1.0
    rows = _rows(options, _ROWS)
    layout = _layout(rows, out.shape[0])
    work = out if (layout == 0 or not write) else np.empty((6, n))
    r00, r01, r02, r10, r11, r12, r20, r21, r22 = 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0
    px, py, pz = 0.0, 0.0, 0.0
    for k in range(n):
        base = _HEAD + _PER_JOINT * k
        a = _entry(options, design, base, 0)
        d = _entry(options, design, base, 2)
        theta = _entry(options, design, base, 3)
        if options[base + 6] < 0:  # a constant twist: its cosine and sine are in the table
            ca, sa = options[base + 9], options[base + 10]
        else:
            alpha = _entry(options, design, base, 1)
            ca, sa = math.cos(alpha), math.sin(alpha)
        if options[base] == 0.0:
            theta += math.radians(q[k])
        else:
            d += q[k]
        ct, st = math.cos(theta), math.sin(theta)
        if modified:  # Tx(a), Rx(alpha): the joint axis is the new z; then Rz(theta), Tz(d)
            px, py, pz = px + a * r00, py + a * r10, pz + a * r20
            r01, r02 = r01 * ca + r02 * sa, -r01 * sa + r02 * ca
            r11, r12 = r11 * ca + r12 * sa, -r11 * sa + r12 * ca
            r21, r22 = r21 * ca + r22 * sa, -r21 * sa + r22 * ca
        if write:
            work[0, k], work[1, k], work[2, k] = px, py, pz
            work[3, k], work[4, k], work[5, k] = r02, r12, r22
        # The joint acts along the current z: Rz(theta), Tz(d) (and for DH then Tx(a), Rx(alpha)).
        px, py, pz = px + d * r02, py + d * r12, pz + d * r22
        r00, r01 = r00 * ct + r01 * st, -r00 * st + r01 * ct
        r10, r11 = r10 * ct + r11 * st, -r10 * st + r11 * ct
        r20, r21 = r20 * ct + r21 * st, -r20 * st + r21 * ct
        if not modified:
            px, py, pz = px + a * r00, py + a * r10, pz + a * r20
            r01, r02 = r01 * ca + r02 * sa, -r01 * sa + r02 * ca
            r11, r12 = r11 * ca + r12 * sa, -r11 * sa + r12 * ca
            r21, r22 = r21 * ca + r22 * sa, -r21 * sa + r22 * ca
    r = (r00, r01, r02, r10, r11, r12, r20, r21, r22)
    c = moved_by(px, py, pz, r00, r01, r02, r10, r11, r12, r20, r21, r22, tx, ty, tz)
    if write:
        cx, cy, cz = c
        for k in range(n):
            _column(work, k, options[_HEAD + _PER_JOINT * k] == 0.0, cx, cy, cz, rows, layout, out)
    return r, c


@njit(cache=True)
def _column(work, k, revolute, cx, cy, cz, rows, layout, out):
    """Column ``k`` of the Jacobian of the point ``c`` from the joint's origin and axis in
    ``work[:, k]``: ``(z x (c - o), z)`` for a revolute joint, ``(z, 0)`` for a prismatic one;
    ``out[i, k]`` is its entry ``rows[i]`` (0 v_x ... 5 w_z) for each of the ``out.shape[0]``
    task rows, written as :func:`_layout` says (``work`` may be ``out``: it is read first)."""
    ox, oy, oz = work[0, k], work[1, k], work[2, k]
    zx, zy, zz = work[3, k], work[4, k], work[5, k]
    if revolute:
        ux, uy, uz = cx - ox, cy - oy, cz - oz
        vx, vy, vz = zy * uz - zz * uy, zz * ux - zx * uz, zx * uy - zy * ux
        wx, wy, wz = zx, zy, zz
    else:
        vx, vy, vz = zx, zy, zz
        wx, wy, wz = 0.0, 0.0, 0.0
    if layout == 3:  # (work is not out: the column's six entries go there first)
        work[0, k], work[1, k], work[2, k], work[3, k], work[4, k], work[5, k] = vx, vy, vz, wx, wy, wz
        for i in range(out.shape[0]):
            out[i, k] = work[rows[i], k]
        return
    out[0, k], out[1, k] = vx, vy
    if layout == 0:
        out[2, k], out[3, k], out[4, k], out[5, k] = vz, wx, wy, wz
    elif layout == 1:
        out[2, k] = vz
    else:
        out[2, k] = wz


@njit(cache=True, inline="always")
def _matmul(a, b):
    return (
        a[0] * b[0] + a[1] * b[3] + a[2] * b[6], a[0] * b[1] + a[1] * b[4] + a[2] * b[7],
        a[0] * b[2] + a[1] * b[5] + a[2] * b[8],
        a[3] * b[0] + a[4] * b[3] + a[5] * b[6], a[3] * b[1] + a[4] * b[4] + a[5] * b[7],
        a[3] * b[2] + a[4] * b[5] + a[5] * b[8],
        a[6] * b[0] + a[7] * b[3] + a[8] * b[6], a[6] * b[1] + a[7] * b[4] + a[8] * b[7],
        a[6] * b[2] + a[7] * b[5] + a[8] * b[8],
    )  # fmt: skip


@njit(cache=True, inline="always")
def _transpose(a):
    return (a[0], a[3], a[6], a[1], a[4], a[7], a[2], a[5], a[8])


@njit(cache=True, inline="always")
def _log(r):
    """The rotation vector (axis times angle) of a rotation matrix."""
    cosine = min(1.0, max(-1.0, 0.5 * (r[0] + r[4] + r[8] - 1.0)))
    angle = math.acos(cosine)
    vx, vy, vz = r[7] - r[5], r[2] - r[6], r[3] - r[1]
    if angle < 1e-6:  # near the identity: the skew part, to second order
        return 0.5 * vx, 0.5 * vy, 0.5 * vz
    if angle < math.pi - 1e-6:
        f = angle / (2.0 * math.sin(angle))
        return f * vx, f * vy, f * vz
    # Near a half turn: the axis from the largest diagonal entry of R = 2 k k^T - I,
    # its sign from the (small) skew part.
    if r[0] >= r[4] and r[0] >= r[8]:
        kx = math.sqrt(max(1e-300, 0.5 * (r[0] + 1.0)))
        ky, kz = (r[1] + r[3]) / (4.0 * kx), (r[2] + r[6]) / (4.0 * kx)
    elif r[4] >= r[8]:
        ky = math.sqrt(max(1e-300, 0.5 * (r[4] + 1.0)))
        kx, kz = (r[1] + r[3]) / (4.0 * ky), (r[5] + r[7]) / (4.0 * ky)
    else:
        kz = math.sqrt(max(1e-300, 0.5 * (r[8] + 1.0)))
        kx, ky = (r[2] + r[6]) / (4.0 * kz), (r[5] + r[7]) / (4.0 * kz)
    if kx * vx + ky * vy + kz * vz < 0.0:
        kx, ky, kz = -kx, -ky, -kz
    return angle * kx, angle * ky, angle * kz


@njit(cache=True, inline="always")
def _exp(vx, vy, vz):
    """The rotation matrix of a rotation vector (Rodrigues)."""
    angle = math.sqrt(vx * vx + vy * vy + vz * vz)
    if angle < 1e-12:
        return (1.0, -vz, vy, vz, 1.0, -vx, -vy, vx, 1.0)
    kx, ky, kz = vx / angle, vy / angle, vz / angle
    c, s = math.cos(angle), math.sin(angle)
    t = 1.0 - c
    return (
        c + kx * kx * t, kx * ky * t - kz * s, kx * kz * t + ky * s,
        ky * kx * t + kz * s, c + ky * ky * t, ky * kz * t - kx * s,
        kz * kx * t - ky * s, kz * ky * t + kx * s, c + kz * kz * t,
    )  # fmt: skip


@njit(cache=True, inline="always")
def _pose_error(options, design, q, rotation, target_p, target_r, target_yaw, error, scratch):
    """Task-space error of the tool at ``q`` against the target, the task's rows in order into
    ``error``; returns the norms of its position and its rotation rows.

    ``rotation``: 0 none (no rotation row), 1 yaw (``tau_z`` alone: the error is the turn about
    the base z to ``target_yaw``, yaw = atan2(R10, R00)), 2 all (the rotation vector of
    ``R_target R^T``, in the base frame). ``scratch``: any 2-D array (unused: the frame only).
    """
    r, tool = _chain(options, design, q, options[6], options[7], options[8], scratch, False)
    ex, ey, ez = target_p[0] - tool[0], target_p[1] - tool[1], target_p[2] - tool[2]
    wx, wy, wz = 0.0, 0.0, 0.0
    if rotation == 2:
        wx, wy, wz = _log(_matmul(target_r, _transpose(r)))
    elif rotation == 1:
        turn = target_yaw - math.atan2(r[3], r[0])
        wz = turn - 2.0 * math.pi * math.floor(turn / (2.0 * math.pi) + 0.5)  # in [-pi, pi)
    values = (ex, ey, ez, wx, wy, wz)
    position, angle = 0.0, 0.0
    for i in range(error.shape[0]):
        row = int(options[_ROWS + i])
        value = values[row]
        error[i] = value
        if row < 3:
            position += value * value
        else:
            angle += value * value
    return math.sqrt(position), math.sqrt(angle)


@njit(cache=True, inline="always")
def _solve(a, b, size):
    """Solve ``a x = b`` (size x size, in place: x into b) by Gaussian elimination with partial
    pivoting; returns the sign of det(a), 0 if it is singular."""
    sign = 1.0
    for k in range(size):
        pivot = k
        for i in range(k + 1, size):
            if abs(a[i, k]) > abs(a[pivot, k]):
                pivot = i
        if a[pivot, k] == 0.0:
            return 0.0
        if pivot != k:
            sign = -sign
            for j in range(size):
                a[k, j], a[pivot, j] = a[pivot, j], a[k, j]
            b[k], b[pivot] = b[pivot], b[k]
        if a[k, k] < 0.0:
            sign = -sign
        for i in range(k + 1, size):
            f = a[i, k] / a[k, k]
            for j in range(k, size):
                a[i, j] -= f * a[k, j]
            b[i] -= f * b[k]
    for k in range(size - 1, -1, -1):
        total = b[k]
        for j in range(k + 1, size):
            total -= a[k, j] * b[j]
        b[k] = total / a[k, k]
    return sign


@njit(cache=True)
def inverse_kinematics(options, design, target, q):
    """Joint values reaching a task-space ``target``, by continuation from the seed.

    Parameters
    ----------
    options : ndarray
        :meth:`SerialChain.encoded_options`.
    design : ndarray, shape (n_design,)
    target : ndarray, shape (n_task,)
        The pose coordinates the task's rows control, in the order ``x y z roll pitch yaw``
        (``x y theta`` for planar; angles in degrees): the head's pose slots say where each is.
    q : ndarray, shape (n_joints,)
        Output: the joint values (degrees for R).

    Returns
    -------
    bool
        False where the target is unreachable by the rule: the straight path from
        the seed's tool pose to the target (positions linearly, orientations along
        the geodesic; a free coordinate keeps the seed's value; a task whose only rotation
        row is w_z turns about the base z) is followed in IK_STEPS steps, Newton-corrected at each; it
        fails if a step does not converge or, for a square chain, if det J changes
        sign on the way (the path crossed a singularity to another branch).
    """
    n = int(options[0])
    rows = int(options[2])
    seed = _HEAD + _PER_JOINT * n
    for k in range(n):
        q[k] = options[seed + k]
    # The chain's size: the scale of the position tolerance.
    scale = abs(options[6]) + abs(options[7]) + abs(options[8])
    for k in range(n):
        base = _HEAD + _PER_JOINT * k
        scale += abs(_entry(options, design, base, 0)) + abs(_entry(options, design, base, 2))
        if options[base] == 1.0:
            scale += abs(q[k])
    scale = max(scale, 1e-300)
    # The path: from the seed's tool pose to the target (a free coordinate keeps the seed's).
    jacobian = np.empty((rows, n))
    normal = np.empty((rows, rows))
    error = np.empty(rows)
    step = np.empty(n)
    r0, start = _chain(options, design, q, options[6], options[7], options[8], jacobian, False)
    slots = _rows(options, _SLOTS)
    goal_p = (
        start[0] if slots[0] < 0 else target[slots[0]],
        start[1] if slots[1] < 0 else target[slots[1]],
        start[2] if slots[2] < 0 else target[slots[2]],
    )
    # Rotation: all three rows (roll pitch yaw: along the geodesic), w_z alone (the turn about
    # the base z), or none (the orientation is free).
    rotation = 2 if slots[3] >= 0 else (1 if slots[5] >= 0 else 0)
    turn = (0.0, 0.0, 0.0)
    yaw0, delta = 0.0, 0.0
    if rotation == 2:
        goal_r = rotation_rpy(
            math.radians(target[slots[3]]), math.radians(target[slots[4]]), math.radians(target[slots[5]])
        )
        turn = _log(_matmul(_transpose(r0), goal_r))
    elif rotation == 1:
        yaw0 = math.atan2(r0[3], r0[0])
        delta = math.radians(target[slots[5]]) - yaw0
        delta = math.atan2(math.sin(delta), math.cos(delta))
    sign0 = 0.0
    for s in range(1, IK_STEPS + 1):
        t = s / IK_STEPS
        via_p = (
            start[0] + t * (goal_p[0] - start[0]),
            start[1] + t * (goal_p[1] - start[1]),
            start[2] + t * (goal_p[2] - start[2]),
        )
        via_r = _matmul(r0, _exp(t * turn[0], t * turn[1], t * turn[2])) if rotation == 2 else r0
        via_yaw = yaw0 + t * delta
        last = s == IK_STEPS
        tolerance = _IK_TOLERANCE if last else _IK_STEP_TOLERANCE
        converged = False
        for _ in range(_IK_FINAL_ITERATIONS if last else _IK_ITERATIONS):
            position_error, rotation_error = _pose_error(
                options, design, q, rotation, via_p, via_r, via_yaw, error, jacobian
            )
            if position_error <= tolerance * scale and rotation_error <= tolerance:
                converged = True
                break
            _chain(options, design, q, options[6], options[7], options[8], jacobian, True)
            if rows == n:  # square: Newton, and the sign of det J for the branch
                for i in range(n):
                    for j in range(n):
                        normal[i, j] = jacobian[i, j]
                    step[i] = error[i]
                sign = _solve(normal, step, n)
            else:  # redundant: the minimum-norm step J^T (J J^T)^-1 e
                for i in range(rows):
                    for j in range(rows):
                        total = 0.0
                        for k in range(n):
                            total += jacobian[i, k] * jacobian[j, k]
                        normal[i, j] = total
                sign = _solve(normal, error, rows)
                for k in range(n):
                    total = 0.0
                    for i in range(rows):
                        total += jacobian[i, k] * error[i]
                    step[k] = total
                sign = 1.0 if sign != 0.0 else 0.0
            if sign == 0.0:
                return False
            if sign0 == 0.0:
                sign0 = sign
            elif sign != sign0:
                return False
            for k in range(n):
                revolute = options[_HEAD + _PER_JOINT * k] == 0.0
                q[k] += math.degrees(step[k]) if revolute else step[k]
        if not converged:
            position_error, rotation_error = _pose_error(
                options, design, q, rotation, via_p, via_r, via_yaw, error, jacobian
            )
            if not (position_error <= tolerance * scale and rotation_error <= tolerance):
                return False
    return True


@njit(cache=True)
def serial_chain(design, pose, options, out):
    """The task rows of the geometric Jacobian of a serial chain at one design and pose.

    Parameters
    ----------
    design : ndarray, shape (n_design,)
    pose : ndarray, shape (n_joints,) or (n_task,)
        Joint values (degrees for R, lengths for P), or a task-space pose
        (see :func:`inverse_kinematics`).
    options : ndarray
        :meth:`SerialChain.encoded_options`.
    out : ndarray, shape (n_task, n_joints)

    Returns
    -------
    bool
        False where a task-space pose is unreachable.
    """
    if options[9] == 1.0:
        q = np.empty(int(options[0]))
        if not inverse_kinematics(options, design, pose, q):
            return False
        if not _within_limits(options, q):
            return False
        _chain(options, design, q, options[3], options[4], options[5], out, True)
        return True
    if not _within_limits(options, pose):
        return False
    _chain(options, design, pose, options[3], options[4], options[5], out, True)
    return True


@njit(cache=True)
def _within_limits(options, q):
    """Whether joint values ``q`` lie within the limits at the end of ``options`` (none: True)."""
    n = int(options[0])
    limits = _HEAD + _PER_JOINT * n + n
    if options.shape[0] < limits + 2 * n:
        return True
    for k in range(n):  # noqa: SIM110 (a loop: Numba compiles no generator into all())
        if not (options[limits + 2 * k] <= q[k] <= options[limits + 2 * k + 1]):
            return False
    return True


@njit(cache=True)
def batch_inverse_kinematics(options, designs, targets, q, valid):
    """:func:`inverse_kinematics` for each row of ``designs`` (shape (k, n_design)) and
    ``targets`` (shape (k, n_task)), into ``q`` (k, n_joints) and ``valid`` (k,)."""
    for i in range(targets.shape[0]):
        valid[i] = inverse_kinematics(options, designs[i], targets[i], q[i])


# -- URDF chains ---------------------------------------------------------------------------------
# UrdfChain.encoded_options: [n_records, m (the task's row count), reference point x y z, the
# task's rows (6 slots, as SerialChain's)], then per joint record [type (0 R, 1 P, 2 fixed, 3 a
# mimic joint's leader outside the chain: its limits only), origin x y z, the design column of each
# (-1: the constant), origin rotation (9, row-major), axis (3, in the joint frame), lower and upper
# limit, then the coordinate it follows (-1: fixed), the multiplier and offset of its value
# (multiplier * pose[coordinate] + offset) and the factor of its column in the coordinate's (an
# independent joint: its own coordinate, 1, 0, 1)].
_URDF_HEAD = 11
_URDF_RECORD = 25


@njit(cache=True)
def _urdf_translation(options, design, base, e):
    source = options[base + 4 + e]
    return options[base + 1 + e] if source < 0 else design[int(source)]


@njit(cache=True, inline="always")
def moved_by(px, py, pz, r00, r01, r02, r10, r11, r12, r20, r21, r22, x, y, z):
    """The point ``p + R (x, y, z)`` (``R`` row-major entries): a frame's point at local ``(x, y, z)``."""
    return (
        px + r00 * x + r01 * y + r02 * z,
        py + r10 * x + r11 * y + r12 * z,
        pz + r20 * x + r21 * y + r22 * z,
    )


@njit(cache=True, inline="always")
def turned_about(r00, r01, r02, r10, r11, r12, r20, r21, r22, ux, uy, uz, angle):
    """``R Rot(u, angle)`` (Rodrigues; ``u`` a unit axis, ``angle`` in radians), row-major."""
    c, s = math.cos(angle), math.sin(angle)
    t = 1.0 - c
    m00, m01, m02 = c + ux * ux * t, ux * uy * t - uz * s, ux * uz * t + uy * s
    m10, m11, m12 = uy * ux * t + uz * s, c + uy * uy * t, uy * uz * t - ux * s
    m20, m21, m22 = uz * ux * t - uy * s, uz * uy * t + ux * s, c + uz * uz * t
    return (
        r00 * m00 + r01 * m10 + r02 * m20, r00 * m01 + r01 * m11 + r02 * m21, r00 * m02 + r01 * m12 + r02 * m22,
        r10 * m00 + r11 * m10 + r12 * m20, r10 * m01 + r11 * m11 + r12 * m21, r10 * m02 + r11 * m12 + r12 * m22,
        r20 * m00 + r21 * m10 + r22 * m20, r20 * m01 + r21 * m11 + r22 * m21, r20 * m02 + r21 * m12 + r22 * m22,
    )  # fmt: skip


@njit(cache=True, inline="always")
def turned_by_origin(r00, r01, r02, r10, r11, r12, r20, r21, r22, options, o):
    """``R`` (row-major entries) times a URDF joint origin's fixed rotation, row-major at ``options[o:o + 9]``."""
    return (
        r00 * options[o] + r01 * options[o + 3] + r02 * options[o + 6],
        r00 * options[o + 1] + r01 * options[o + 4] + r02 * options[o + 7],
        r00 * options[o + 2] + r01 * options[o + 5] + r02 * options[o + 8],
        r10 * options[o] + r11 * options[o + 3] + r12 * options[o + 6],
        r10 * options[o + 1] + r11 * options[o + 4] + r12 * options[o + 7],
        r10 * options[o + 2] + r11 * options[o + 5] + r12 * options[o + 8],
        r20 * options[o] + r21 * options[o + 3] + r22 * options[o + 6],
        r20 * options[o + 1] + r21 * options[o + 4] + r22 * options[o + 7],
        r20 * options[o + 2] + r21 * options[o + 5] + r22 * options[o + 8],
    )


@njit(cache=True)
def urdf_chain(design, pose, options, out):
    """The task rows of the geometric Jacobian of a URDF chain at one design and joint pose.

    Parameters are those of :func:`serial_chain` (the pose: the coordinates' values, degrees for
    R; a mimic joint's follows its leader's); returns False where a joint value, a mimic joint's
    included, is outside its limits.
    """
    n = int(options[0])
    columns = out.shape[1]
    rows = _rows(options, 5)
    layout = _layout(rows, out.shape[0])
    # Mimic joints: every movable joint gets its own column, then added into its coordinate's.
    movable = 0
    coupled = False
    for k in range(n):
        base = _URDF_HEAD + _URDF_RECORD * k
        kind = options[base]
        if kind == 3.0 or (kind != 2.0 and (options[base + 21] != movable or options[base + 24] != 1.0)):
            coupled = True
        if kind == 0.0 or kind == 1.0:
            movable += 1
    if coupled:
        work = np.empty((6, movable))
        full = work if layout == 0 else np.empty((out.shape[0], movable))
    else:
        work = out if layout == 0 else np.empty((6, columns))
        full = out
    r00, r01, r02, r10, r11, r12, r20, r21, r22 = 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0
    px, py, pz = 0.0, 0.0, 0.0
    column = 0
    for k in range(n):
        base = _URDF_HEAD + _URDF_RECORD * k
        kind = options[base]
        if kind == 3.0:  # a leader outside the chain: its limits
            q = pose[int(options[base + 21])]
            if not (options[base + 19] <= q <= options[base + 20]):
                return False
            continue
        x = _urdf_translation(options, design, base, 0)
        y = _urdf_translation(options, design, base, 1)
        z = _urdf_translation(options, design, base, 2)
        px, py, pz = moved_by(px, py, pz, r00, r01, r02, r10, r11, r12, r20, r21, r22, x, y, z)
        r00, r01, r02, r10, r11, r12, r20, r21, r22 = turned_by_origin(
            r00, r01, r02, r10, r11, r12, r20, r21, r22, options, base + 7
        )
        if kind == 2.0:  # fixed: the transform only
            continue
        q = options[base + 22] * pose[int(options[base + 21])] + options[base + 23]
        if not (options[base + 19] <= q <= options[base + 20]):
            return False
        ux, uy, uz = options[base + 16], options[base + 17], options[base + 18]
        zx, zy, zz = (
            r00 * ux + r01 * uy + r02 * uz,
            r10 * ux + r11 * uy + r12 * uz,
            r20 * ux + r21 * uy + r22 * uz,
        )
        work[0, column], work[1, column], work[2, column] = px, py, pz
        work[3, column], work[4, column], work[5, column] = zx, zy, zz
        if kind == 0.0:  # R = R Rot(u, q) (Rodrigues)
            r00, r01, r02, r10, r11, r12, r20, r21, r22 = turned_about(
                r00, r01, r02, r10, r11, r12, r20, r21, r22, ux, uy, uz, math.radians(q)
            )
        else:  # prismatic: along the axis
            px, py, pz = px + q * zx, py + q * zy, pz + q * zz
        column += 1
    tx, ty, tz = options[2], options[3], options[4]
    cx, cy, cz = moved_by(px, py, pz, r00, r01, r02, r10, r11, r12, r20, r21, r22, tx, ty, tz)
    column = 0
    if coupled:
        for i in range(out.shape[0]):
            for j in range(columns):
                out[i, j] = 0.0
    for k in range(n):
        base = _URDF_HEAD + _URDF_RECORD * k
        kind = options[base]
        if kind == 2.0 or kind == 3.0:
            continue
        _column(work, column, kind == 0.0, cx, cy, cz, rows, layout, full)
        if coupled:  # (the chain rule: a mimic joint's column, times its multiplier, into its leader's)
            leader, factor = int(options[base + 21]), options[base + 24]
            for i in range(out.shape[0]):
                out[i, leader] += factor * full[i, column]
        column += 1
    return True
