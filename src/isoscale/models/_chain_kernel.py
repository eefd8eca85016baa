"""The compiled per-pair Jacobian of :class:`~isoscale.models.serial_chain.SerialChain`.

The chain travels as the flat array of :meth:`SerialChain.encoded_options`:
``[n, convention (0 dh, 1 mdh), task (0 spatial, 1 position, 2 planar), point x y z]``
and then, per joint, ``[type (0 R, 1 P), a, alpha, d, theta, and the design
column of each of the four (-1: the constant)]``, angles in radians. The kernel
keeps every frame in scalars (no allocation per pair): a first pass finds the
task point, a second builds the columns.
"""

import math

from numba import njit

_HEAD = 6
_PER_JOINT = 9


@njit(cache=True, inline="always")
def _entry(options, design, base, e):
    """Entry ``e`` (0 a, 1 alpha, 2 d, 3 theta) of the joint at ``base``; a design angle is in degrees."""
    source = options[base + 5 + e]
    if source < 0:
        return options[base + 1 + e]
    value = design[int(source)]
    return math.radians(value) if e == 1 or e == 3 else value


@njit(cache=True, inline="always")
def _step(options, design, pose, k, modified, r, p):
    """Advance the frame ``(r, p)`` (9 + 3 scalars) over joint ``k``: the new frame, its axis and origin."""
    base = _HEAD + _PER_JOINT * k
    a = _entry(options, design, base, 0)
    alpha = _entry(options, design, base, 1)
    d = _entry(options, design, base, 2)
    theta = _entry(options, design, base, 3)
    if options[base] == 0.0:
        theta += math.radians(pose[k])
    else:
        d += pose[k]
    r00, r01, r02, r10, r11, r12, r20, r21, r22 = r
    px, py, pz = p
    ca, sa, ct, st = math.cos(alpha), math.sin(alpha), math.cos(theta), math.sin(theta)
    if modified:
        # Tx(a), Rx(alpha): the joint axis is the new z; then Rz(theta), Tz(d).
        px, py, pz = px + a * r00, py + a * r10, pz + a * r20
        r01, r02 = r01 * ca + r02 * sa, -r01 * sa + r02 * ca
        r11, r12 = r11 * ca + r12 * sa, -r11 * sa + r12 * ca
        r21, r22 = r21 * ca + r22 * sa, -r21 * sa + r22 * ca
        axis = (r02, r12, r22)
        origin = (px, py, pz)
        r00, r01 = r00 * ct + r01 * st, -r00 * st + r01 * ct
        r10, r11 = r10 * ct + r11 * st, -r10 * st + r11 * ct
        r20, r21 = r20 * ct + r21 * st, -r20 * st + r21 * ct
        px, py, pz = px + d * r02, py + d * r12, pz + d * r22
    else:
        # The joint acts along the current z; then Rz(theta), Tz(d), Tx(a), Rx(alpha).
        axis = (r02, r12, r22)
        origin = (px, py, pz)
        px, py, pz = px + d * r02, py + d * r12, pz + d * r22
        r00, r01 = r00 * ct + r01 * st, -r00 * st + r01 * ct
        r10, r11 = r10 * ct + r11 * st, -r10 * st + r11 * ct
        r20, r21 = r20 * ct + r21 * st, -r20 * st + r21 * ct
        px, py, pz = px + a * r00, py + a * r10, pz + a * r20
        r01, r02 = r01 * ca + r02 * sa, -r01 * sa + r02 * ca
        r11, r12 = r11 * ca + r12 * sa, -r11 * sa + r12 * ca
        r21, r22 = r21 * ca + r22 * sa, -r21 * sa + r22 * ca
    return (r00, r01, r02, r10, r11, r12, r20, r21, r22), (px, py, pz), axis, origin


@njit(cache=True)
def serial_chain(design, pose, options, out):
    """The task rows of the geometric Jacobian of a serial chain at one design and joint pose.

    Parameters
    ----------
    design : ndarray, shape (n_design,)
    pose : ndarray, shape (n_joints,)
        Joint values: degrees for R, lengths for P.
    options : ndarray
        :meth:`SerialChain.encoded_options`.
    out : ndarray, shape (n_task, n_joints)

    Returns
    -------
    bool
        True: every joint pose is valid.
    """
    n = int(options[0])
    modified = options[1] == 1.0
    task = int(options[2])
    identity = (1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0)
    r, p = identity, (0.0, 0.0, 0.0)
    for k in range(n):
        r, p, axis, origin = _step(options, design, pose, k, modified, r, p)
    # The task point: p + R point.
    tx, ty, tz = options[3], options[4], options[5]
    cx = p[0] + r[0] * tx + r[1] * ty + r[2] * tz
    cy = p[1] + r[3] * tx + r[4] * ty + r[5] * tz
    cz = p[2] + r[6] * tx + r[7] * ty + r[8] * tz
    r, p = identity, (0.0, 0.0, 0.0)
    for k in range(n):
        r, p, axis, origin = _step(options, design, pose, k, modified, r, p)
        zx, zy, zz = axis
        if options[_HEAD + _PER_JOINT * k] == 0.0:  # revolute: (z x (c - o), z)
            ux, uy, uz = cx - origin[0], cy - origin[1], cz - origin[2]
            vx, vy, vz = zy * uz - zz * uy, zz * ux - zx * uz, zx * uy - zy * ux
            wx, wy, wz = zx, zy, zz
        else:  # prismatic: (z, 0)
            vx, vy, vz = zx, zy, zz
            wx, wy, wz = 0.0, 0.0, 0.0
        out[0, k], out[1, k] = vx, vy
        if task == 0:
            out[2, k], out[3, k], out[4, k], out[5, k] = vz, wx, wy, wz
        elif task == 1:
            out[2, k] = vz
        else:
            out[2, k] = wz
    return True
