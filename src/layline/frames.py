"""Rotations and quaternions between the frames layline's files and pictures use: course, boat, Y-up, Earth.

Layer 0 (pure numpy). Every function works elementwise on arrays (leading axes broadcast) and says
which frame it maps from and to. The frames, all right-handed:

* **course (ENU)**: x east, y north, z up, metres round the course origin (DESIGN §4). Headings
  are compass angles, clockwise from north; heel is + with the starboard side down.
* **boat body**: x forward (bow), y to port, z up the mast. The frame CesiumJS gives a model that
  moves along its velocity; + heel is a positive rotation about +x (the mast leans to starboard).
* **boat model, Y-up**: the axes of the boat drawn by three.js and X3D: bow -Z, starboard +X,
  mast +Y (at zero heading and heel they are north, east and up).
* **Y-up world** (three.js, X3D): X east, Y up, Z south; a course point ``(x, y, z)`` is drawn at
  ``(x, z, -y)``.
* **ECEF**: Earth-centred, Earth-fixed (WGS84): X towards latitude 0 longitude 0, Y towards
  longitude 90° E, Z towards the North Pole.

Quaternions are unit ``[x, y, z, w]`` (scalar last, the order of three.js and CZML) and rotate a
vector ``v`` as ``q v q*``: a quaternion "from A to B" turns a vector's A coordinates into its B
coordinates. ``q`` and ``-q`` are the same rotation.
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "body_to_enu_matrix",
    "continuous_quaternions",
    "ecef_attitude_quaternion",
    "enu_to_ecef_matrix",
    "enu_to_yup",
    "matrix_to_quaternion",
    "quaternion_axis_angle",
    "quaternion_rotate",
    "yup_attitude_quaternion",
    "yup_heading_heel",
]


# --- quaternions ---------------------------------------------------------------------------------


def quaternion_rotate(q, v) -> np.ndarray:
    """Rotate vectors ``v`` (..., 3) by unit quaternions ``q`` (..., 4), ``[x, y, z, w]``: ``q v q*``.

    The result is in the frame ``q`` rotates into (e.g. ENU for a body-to-ENU quaternion); ``v`` and
    ``q`` broadcast against each other.
    """
    q = np.asarray(q, float)
    u, w = q[..., :3], q[..., 3:4]
    v = np.asarray(v, float)
    t = 2.0 * np.cross(u, v)
    return v + w * t + np.cross(u, t)


def matrix_to_quaternion(r) -> np.ndarray:
    """Unit quaternions (..., 4), ``[x, y, z, w]`` with ``w >= 0``, of rotation matrices (..., 3, 3).

    The quaternion rotates as the matrix does (``quaternion_rotate(q, v) == r @ v``): from the frame
    of the matrix's columns' coordinates to the frame they are expressed in. Shepperd's method: the
    largest of the four candidate components comes from the trace term, the other three from the
    off-diagonal sums, so no division by a small number occurs.
    """
    r = np.asarray(r, float)
    m00, m11, m22 = r[..., 0, 0], r[..., 1, 1], r[..., 2, 2]
    cand = np.stack([1 + m00 - m11 - m22, 1 - m00 + m11 - m22, 1 - m00 - m11 + m22, 1 + m00 + m11 + m22], -1)
    k = np.argmax(cand, axis=-1)
    s = 2.0 * np.sqrt(np.take_along_axis(cand, k[..., None], -1)[..., 0])  # = 4 |component k|
    d21, d02, d10 = r[..., 2, 1] - r[..., 1, 2], r[..., 0, 2] - r[..., 2, 0], r[..., 1, 0] - r[..., 0, 1]
    s21, s02, s10 = r[..., 2, 1] + r[..., 1, 2], r[..., 0, 2] + r[..., 2, 0], r[..., 1, 0] + r[..., 0, 1]
    q = np.zeros(r.shape[:-2] + (4,))
    options = (
        (0.25 * s, s10 / s, s02 / s, d21 / s),  # x largest
        (s10 / s, 0.25 * s, s21 / s, d02 / s),  # y largest
        (s02 / s, s21 / s, 0.25 * s, d10 / s),  # z largest
        (d21 / s, d02 / s, d10 / s, 0.25 * s),  # w largest
    )
    for idx, comps in enumerate(options):
        sel = k == idx
        for c in range(4):
            q[..., c] = np.where(sel, comps[c], q[..., c])
    q = np.where(q[..., 3:4] < 0, -q, q)  # w >= 0
    return q / np.linalg.norm(q, axis=-1, keepdims=True)


def quaternion_axis_angle(q) -> np.ndarray:
    """Rotations ``[ax, ay, az, angle]`` (n, 4) of quaternions ``[x, y, z, w]`` (n, 4) or (4,).

    The same rotation, in the same frames, as a unit axis and an angle in [0, pi] [rad] (X3D's
    SFRotation): the sign of ``q`` is chosen with ``w >= 0``. A rotation by zero has the axis +Y.
    """
    q = np.atleast_2d(np.asarray(q, float))
    q = q * np.where(q[:, 3:4] < 0, -1.0, 1.0)  # w >= 0: angle in [0, pi]
    s = np.linalg.norm(q[:, :3], axis=1)
    angle = 2.0 * np.arctan2(s, q[:, 3])
    axis = np.where(s[:, None] > 1e-12, q[:, :3] / np.maximum(s, 1e-300)[:, None], [0.0, 1.0, 0.0])
    return np.column_stack([axis, angle])


def continuous_quaternions(q) -> np.ndarray:
    """A sequence of quaternions (n, 4) with signs flipped so that consecutive ones have a positive
    dot product: the same rotations (``q`` = ``-q``), interpolated the short way round."""
    q = np.array(q, dtype=float)
    for i in range(1, len(q)):
        if np.dot(q[i], q[i - 1]) < 0:
            q[i] = -q[i]
    return q


# --- the course frame, the boat and the Earth ----------------------------------------------------


def body_to_enu_matrix(heading_rad, heel_rad) -> np.ndarray:
    """Rotation (..., 3, 3) from boat body axes (x forward, y port, z up the mast) to course ENU.

    ``R @ v_body = v_enu``. The boat first heels about its own x axis (+ heel = starboard side
    down, the mast leans to starboard), then turns to its compass heading (clockwise from north):
    ``R = Rz(pi/2 - heading) Rx(heel)``.
    """
    psi, phi = np.broadcast_arrays(np.asarray(heading_rad, float), np.asarray(heel_rad, float))
    yaw = np.pi / 2.0 - psi  # counter-clockwise from east, about up
    cy, sy = np.cos(yaw), np.sin(yaw)
    cr, sr = np.cos(phi), np.sin(phi)
    zero, one = np.zeros_like(cy), np.ones_like(cy)
    rz = np.stack(
        [np.stack([cy, -sy, zero], -1), np.stack([sy, cy, zero], -1), np.stack([zero, zero, one], -1)], -2
    )
    rx = np.stack(
        [np.stack([one, zero, zero], -1), np.stack([zero, cr, -sr], -1), np.stack([zero, sr, cr], -1)], -2
    )
    return rz @ rx


def enu_to_ecef_matrix(lat_rad, lon_rad) -> np.ndarray:
    """Rotation (..., 3, 3) from local ENU at a geodetic latitude and longitude [rad] to ECEF.

    ``R @ v_enu = v_ecef``; the columns are the local east, north and up unit vectors in ECEF.
    """
    lat = np.asarray(lat_rad, float)
    lon = np.asarray(lon_rad, float)
    sl, cl = np.sin(lat), np.cos(lat)
    so, co = np.sin(lon), np.cos(lon)
    zero = np.zeros_like(lat)
    east = np.stack([-so, co, zero], axis=-1)
    north = np.stack([-sl * co, -sl * so, cl], axis=-1)
    up = np.stack([cl * co, cl * so, sl], axis=-1)
    return np.stack([east, north, up], axis=-1)


def ecef_attitude_quaternion(lat_deg, lon_deg, heading_rad, heel_rad) -> np.ndarray:
    """Quaternions (..., 4) from boat body axes (x forward, y port, z up) to ECEF, per sample.

    ``heading_rad`` is a true bearing (clockwise from true north) at ``lat_deg``, ``lon_deg``
    [deg]: the body-to-ENU rotation (:func:`body_to_enu_matrix`) followed by ENU-to-ECEF there.
    CZML's Earth-fixed ``unitQuaternion``.
    """
    r = enu_to_ecef_matrix(np.radians(lat_deg), np.radians(lon_deg)) @ body_to_enu_matrix(heading_rad, heel_rad)
    return matrix_to_quaternion(r)


# --- the Y-up world of three.js and X3D ----------------------------------------------------------


def enu_to_yup(x, y, z=0.0) -> np.ndarray:
    """Course points (x east, y north, z up) in Y-up world axes (X east, Y up, Z south): ``(x, z, -y)``.

    Shape ``(..., 3)``; the page and the X3D scene place everything this way.
    """
    return np.stack(np.broadcast_arrays(np.asarray(x, float), np.asarray(z, float), -np.asarray(y, float)), -1)


def yup_attitude_quaternion(heading_rad, heel_rad) -> np.ndarray:
    """Quaternions (..., 4) from the boat model's axes (bow -Z, starboard +X, mast +Y) to the Y-up world.

    ``q = qY(-heading) qZ(-heel)``: the heading (compass, clockwise from north) is a rotation about
    +Y (up) by ``-heading``; the heel (+ = starboard side down) is then a roll about the boat's own
    fore-aft axis. At zero heading and heel the bow points north (-Z), starboard east (+X), the mast
    up (+Y); heading 90° puts the bow east, positive heel tilts the mast to starboard. The same
    attitude as :func:`body_to_enu_matrix` seen through :func:`enu_to_yup` (tested).
    ``web/src/orientation.js`` computes the same numbers for the replay page.
    """
    a = -0.5 * np.asarray(heading_rad, dtype=float)
    b = -0.5 * np.asarray(heel_rad, dtype=float)
    s1, c1, s2, c2 = np.sin(a), np.cos(a), np.sin(b), np.cos(b)
    return np.stack(np.broadcast_arrays(s1 * s2, s1 * c2, c1 * s2, c1 * c2), -1)


def yup_heading_heel(q) -> tuple[np.ndarray, np.ndarray]:
    """Heading [rad, 0..2 pi) and heel [rad] of a boat whose model-to-Y-up attitude is ``q``.

    The inverse of :func:`yup_attitude_quaternion`: the heading is the compass bearing of the bow
    projected on the horizontal, the heel the angle the starboard beam dips below the horizontal
    (exact when the boat does not pitch, as here).
    """
    bow = quaternion_rotate(q, (0.0, 0.0, -1.0))
    stbd = quaternion_rotate(q, (1.0, 0.0, 0.0))
    heading = np.mod(np.arctan2(bow[..., 0], -bow[..., 2]), 2.0 * np.pi)
    heel = np.arcsin(np.clip(-stbd[..., 1], -1.0, 1.0))
    return heading, heel
