"""The frames of layline.frames: known rotations, round trips, and what the replay and the track files need.

Conventions (DESIGN §4, formats-and-conventions.md §1.2 and §4.1): course x east, y north, z up; heading
compass, clockwise from north; heel + starboard side down. The replay (three.js, X3D) is Y-up with the
boat model's bow -Z, starboard +X, mast +Y; CZML wants body axes (x forward, y port, z up) to ECEF.
Independent oracles: rotation matrices written out here, scipy's Rotation, and the WGS84 geodetic to
ECEF formula (NIMA TR8350.2 §4.1) differentiated numerically.
"""

import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from layline.frames import (
    body_to_enu_matrix,
    continuous_quaternions,
    ecef_attitude_quaternion,
    enu_to_ecef_matrix,
    enu_to_yup,
    matrix_to_quaternion,
    quaternion_axis_angle,
    quaternion_rotate,
    yup_attitude_quaternion,
    yup_heading_heel,
)

BOW, STBD, MAST = np.array([0.0, 0.0, -1.0]), np.array([1.0, 0.0, 0.0]), np.array([0.0, 1.0, 0.0])
# the boat model's Y-up axes in body coordinates (x forward, y port, z up): bow -Z is forward, starboard
# +X is -y, mast +Y is +z; columns: the body coordinates of the model's X, Y, Z axes
MODEL_TO_BODY = np.array([[0.0, 0.0, -1.0], [-1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
ENU_TO_YUP = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, 0.0]])  # (x, y, z) -> (x, z, -y)


def _ry(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def _rz(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def _matrix(q):
    x, y, z, w = q
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


def _wgs84_ecef(lat_deg, lon_deg, h=0.0):
    a, f = 6378137.0, 1.0 / 298.257223563
    e2 = f * (2.0 - f)
    lat, lon = math.radians(lat_deg), math.radians(lon_deg)
    n = a / math.sqrt(1.0 - e2 * math.sin(lat) ** 2)
    r = (n + h) * math.cos(lat)
    return np.array([r * math.cos(lon), r * math.sin(lon), (n * (1 - e2) + h) * math.sin(lat)])


# --- the replay's Y-up attitude -------------------------------------------------------------------


def test_course_frame_to_yup():
    np.testing.assert_allclose(enu_to_yup(3.0, 4.0, 5.0), [3.0, 5.0, -4.0])
    np.testing.assert_allclose(enu_to_yup([1.0, 2.0], [0.0, 1.0]), [[1.0, 0.0, 0.0], [2.0, 0.0, -1.0]])


def test_heading_zero_points_the_bow_north():
    m = _matrix(yup_attitude_quaternion(0.0, 0.0))
    np.testing.assert_allclose(m @ BOW, enu_to_yup(0.0, 1.0), atol=1e-12)  # north
    np.testing.assert_allclose(m @ MAST, enu_to_yup(0.0, 0.0, 1.0), atol=1e-12)  # up


@pytest.mark.parametrize("heading_deg,east,north", [(90, 1, 0), (180, 0, -1), (270, -1, 0), (45, 0.5**0.5, 0.5**0.5)])
def test_heading_turns_the_bow_clockwise_from_north(heading_deg, east, north):
    m = _matrix(yup_attitude_quaternion(math.radians(heading_deg), 0.0))
    np.testing.assert_allclose(m @ BOW, enu_to_yup(east, north), atol=1e-12)
    # starboard is 90 degrees clockwise of the bow
    np.testing.assert_allclose(m @ STBD, enu_to_yup(north, -east), atol=1e-12)


@pytest.mark.parametrize("heading_deg", [0, 90, 200])
def test_positive_heel_drops_the_starboard_side_and_tilts_the_mast_to_starboard(heading_deg):
    h, phi = math.radians(heading_deg), math.radians(20)
    m = _matrix(yup_attitude_quaternion(h, phi))
    level = _matrix(yup_attitude_quaternion(h, 0.0))
    mast = m @ MAST
    assert (m @ STBD)[1] == pytest.approx(-math.sin(phi))  # the starboard beam goes down
    assert mast @ (level @ STBD) == pytest.approx(math.sin(phi))  # the mast leans to starboard
    assert mast[1] == pytest.approx(math.cos(phi))
    np.testing.assert_allclose(m @ BOW, level @ BOW, atol=1e-12)  # heel keeps the bow


def test_yup_quaternion_is_heading_about_y_then_heel_about_the_boats_own_axis():
    rng = np.random.default_rng(3)
    for h, phi in rng.uniform(-7, 7, (50, 2)):
        q = yup_attitude_quaternion(h, phi)
        assert np.linalg.norm(q) == pytest.approx(1.0)
        np.testing.assert_allclose(_matrix(q), _ry(-h) @ _rz(-phi), atol=1e-12)


def test_yup_round_trip_on_arrays():
    h = np.radians([0.0, 10.0, 359.5, 180.0, 271.0])
    phi = np.radians([0.0, -30.0, 12.0, 45.0, -5.0])
    q = yup_attitude_quaternion(h, phi)
    assert q.shape == (5, 4)
    h2, phi2 = yup_heading_heel(q)
    np.testing.assert_allclose(np.cos(h2 - h), 1.0, atol=1e-12)
    np.testing.assert_allclose(phi2, phi, atol=1e-12)
    assert np.all((h2 >= 0.0) & (h2 < 2.0 * np.pi))


def test_yup_attitude_is_the_body_to_enu_rotation_seen_in_yup_axes():
    """The replay and the track files describe one attitude: the page's quaternion equals the body-to-ENU
    rotation with the model's axes mapped into body axes and ENU mapped into Y-up."""
    rng = np.random.default_rng(11)
    h, phi = rng.uniform(-7, 7, (2, 200))
    through_enu = ENU_TO_YUP @ body_to_enu_matrix(h, phi) @ MODEL_TO_BODY
    q = yup_attitude_quaternion(h, phi)
    np.testing.assert_allclose(np.array([_matrix(v) for v in q]), through_enu, atol=1e-12)


# --- body, course and Earth -----------------------------------------------------------------------


def test_body_to_enu_known_rotations():
    # heading north: starboard is east; heading east: starboard is south
    r = body_to_enu_matrix(0.0, math.radians(10.0))
    np.testing.assert_allclose(r @ [1, 0, 0], [0, 1, 0], atol=1e-15)  # forward is north
    np.testing.assert_allclose(r @ [0, 0, 1], [math.sin(math.radians(10)), 0, math.cos(math.radians(10))], atol=1e-15)
    r = body_to_enu_matrix(math.radians(90.0), math.radians(10.0))
    np.testing.assert_allclose(r @ [1, 0, 0], [1, 0, 0], atol=1e-15)
    np.testing.assert_allclose(r @ [0, 0, 1], [0, -math.sin(math.radians(10)), math.cos(math.radians(10))], atol=1e-15)
    np.testing.assert_allclose(r @ [0, 1, 0], [0, math.cos(math.radians(10)), math.sin(math.radians(10))], atol=1e-15)


def test_ecef_attitude_at_lat0_lon0():
    # at lat 0, lon 0: east = +Y, north = +Z, up = +X
    q = ecef_attitude_quaternion(0.0, 0.0, 0.0, math.radians(30.0))
    np.testing.assert_allclose(quaternion_rotate(q, [1, 0, 0]), [0, 0, 1], atol=1e-12)
    np.testing.assert_allclose(quaternion_rotate(q, [0, 0, 1]), [math.cos(math.radians(30)), 0.5, 0], atol=1e-12)


@pytest.mark.parametrize("lat,lon", [(43.2, 5.3), (-33.9, 151.2), (60.0, -150.0), (0.0, 0.0)])
def test_enu_to_ecef_is_the_wgs84_local_frame(lat, lon):
    m = enu_to_ecef_matrix(math.radians(lat), math.radians(lon))
    eps = 1e-6
    east = _wgs84_ecef(lat, lon + eps) - _wgs84_ecef(lat, lon - eps)
    north = _wgs84_ecef(lat + eps, lon) - _wgs84_ecef(lat - eps, lon)
    up = _wgs84_ecef(lat, lon, 1.0) - _wgs84_ecef(lat, lon)
    for col, ref in zip(m.T, (east, north, up), strict=True):
        np.testing.assert_allclose(col, ref / np.linalg.norm(ref), atol=1e-6)
    np.testing.assert_allclose(m.T @ m, np.eye(3), atol=1e-15)


def test_ecef_attitude_points_the_bow_along_the_true_heading():
    rng = np.random.default_rng(5)
    lat, lon = rng.uniform(-70, 70, 50), rng.uniform(-180, 180, 50)
    h, phi = rng.uniform(0, 2 * np.pi, 50), rng.uniform(-0.6, 0.6, 50)
    q = ecef_attitude_quaternion(lat, lon, h, phi)
    enu = enu_to_ecef_matrix(np.radians(lat), np.radians(lon))
    bow = quaternion_rotate(q, [1.0, 0.0, 0.0])
    expected = np.einsum("nij,nj->ni", enu, np.column_stack([np.sin(h), np.cos(h), np.zeros_like(h)]))
    np.testing.assert_allclose(bow, expected, atol=1e-12)


# --- quaternions ----------------------------------------------------------------------------------


def test_matrix_to_quaternion_agrees_with_scipy():
    rots = Rotation.random(200, random_state=3)
    # rotations by nearly 180° about each axis exercise every branch of Shepperd's method
    edge = Rotation.from_rotvec(np.array([[math.pi - 1e-9, 0, 0], [0, math.pi, 0], [0, 0, math.pi], [1e-12, 0, 0]]))
    mats = np.concatenate([rots.as_matrix(), edge.as_matrix()])
    ours = matrix_to_quaternion(mats)
    ref = Rotation.from_matrix(mats).as_quat()  # [x, y, z, w]
    same = np.minimum(np.abs(ours - ref).max(axis=1), np.abs(ours + ref).max(axis=1))
    assert same.max() < 1e-9
    assert np.all(ours[:, 3] >= 0.0)
    v = np.array([0.3, -1.2, 2.0])
    np.testing.assert_allclose(quaternion_rotate(ours, v), mats @ v, atol=1e-12)
    np.testing.assert_allclose(np.array([_matrix(q) for q in ours]), mats, atol=1e-12)  # round trip


def test_axis_angle_round_trip():
    q = Rotation.random(100, random_state=7).as_quat()
    q[::2] *= -1.0  # either sign: the same rotation
    aa = quaternion_axis_angle(q)
    assert np.all((aa[:, 3] >= 0.0) & (aa[:, 3] <= math.pi))
    np.testing.assert_allclose(np.linalg.norm(aa[:, :3], axis=1), 1.0, atol=1e-12)
    back = Rotation.from_rotvec(aa[:, :3] * aa[:, 3:4]).as_matrix()
    np.testing.assert_allclose(back, Rotation.from_quat(q).as_matrix(), atol=1e-12)
    np.testing.assert_allclose(quaternion_axis_angle([0.0, 0.0, 0.0, 1.0]), [[0.0, 1.0, 0.0, 0.0]])


def test_continuous_quaternions_keep_the_rotations():
    q = Rotation.from_euler("z", np.linspace(0, 3 * np.pi, 40)[:, None]).as_quat()
    q[5:9] *= -1.0
    c = continuous_quaternions(q)
    assert np.all(np.sum(c[1:] * c[:-1], axis=1) > 0)
    np.testing.assert_allclose(Rotation.from_quat(c).as_matrix(), Rotation.from_quat(q).as_matrix(), atol=1e-12)
    assert not np.shares_memory(c, q)
