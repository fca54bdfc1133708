"""Frames and geodesy against closed-form answers."""

from __future__ import annotations

import math

import numpy as np
import pytest

from jsbsim_wake.physics.frames import R_b_from_ned, R_w_from_b, euler_from_R_b_from_ned
from jsbsim_wake.physics.geodesy import R_ned_from_ecef, ecef_from_geodetic, geodetic_from_ecef
from jsbsim_wake.physics.geometry import Geometry, effective_tips_b, sample_segments_b

DEG = math.pi / 180


def test_R_b_from_ned_elementary_rotations():
    # heading 90 deg: north is the body's left (-y), east is forward
    R = R_b_from_ned(0.0, 0.0, 90 * DEG)
    np.testing.assert_allclose(R @ [0, 1, 0], [1, 0, 0], atol=1e-15)
    np.testing.assert_allclose(R @ [1, 0, 0], [0, -1, 0], atol=1e-15)
    # nose up 10 deg: gravity (down) has a negative body-x component
    R = R_b_from_ned(0.0, 10 * DEG, 0.0)
    assert (R @ [0, 0, 1])[0] == pytest.approx(-math.sin(10 * DEG))
    # right wing down 20 deg: down has a positive body-y component
    R = R_b_from_ned(20 * DEG, 0.0, 0.0)
    assert (R @ [0, 0, 1])[1] == pytest.approx(math.sin(20 * DEG))


@pytest.mark.parametrize("angles", [(0.1, -0.3, 2.0), (-1.2, 0.7, -2.9), (0.0, 1.5, 0.3)])
def test_rotations_are_orthonormal_and_invertible(angles):
    R = R_b_from_ned(*angles)
    np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-14)
    assert np.linalg.det(R) == pytest.approx(1.0)
    np.testing.assert_allclose(euler_from_R_b_from_ned(R), angles, atol=1e-12)


def test_wind_axis_is_the_air_relative_velocity():
    alpha, beta = 7 * DEG, -3 * DEG
    Rwb = R_w_from_b(alpha, beta)
    v_b = Rwb.T @ [1.0, 0, 0]
    assert math.atan2(v_b[2], v_b[0]) == pytest.approx(alpha)
    assert math.asin(v_b[1]) == pytest.approx(beta)
    np.testing.assert_allclose(Rwb @ Rwb.T, np.eye(3), atol=1e-15)


def test_geodesy_round_trip_and_local_ned():
    lat, lon, h = 0.6, -1.9, 7620.0
    r = ecef_from_geodetic(lat, lon, h)
    np.testing.assert_allclose(geodetic_from_ecef(r), (lat, lon, h), atol=1e-9)
    # moving 100 m north along the local NED axis changes latitude by ~100 / (M + h)
    R = R_ned_from_ecef(lat, lon)
    r2 = r + R.T @ [100.0, 0, 0]
    lat2, lon2, h2 = geodetic_from_ecef(r2)
    a, e2 = 6378137.0, 0.00669437999014
    M = a * (1 - e2) / (1 - e2 * math.sin(lat) ** 2) ** 1.5
    assert (lat2 - lat) * (M + h) == pytest.approx(100.0, rel=1e-5)
    assert abs(lon2 - lon) < 1e-12 and abs(h2 - h) < 1e-3
    # local "down" is the negative ellipsoid normal: raising h by 1 m moves along -R[2]
    np.testing.assert_allclose(ecef_from_geodetic(lat, lon, h + 1.0) - r, -R[2], atol=1e-8)


def test_effective_tips_eq5_and_segments_fig7():
    geo = Geometry(span_m=2.0, mean_chord_m=0.3, sweep_rad=30 * DEG, dihedral_rad=10 * DEG,
                   x_ac_m=0.1, z_ac_m=0.05, body_aft_m=0.4, body_fwd_m=1.2, body_half_height_m=0.1)
    tips = effective_tips_b(geo)
    half = math.pi / 4
    np.testing.assert_allclose(tips[0], [0.1 - half * math.cos(10 * DEG) * math.sin(30 * DEG),
                                         half * math.cos(10 * DEG) * math.cos(30 * DEG),
                                         0.05 - half * math.sin(10 * DEG)])
    np.testing.assert_allclose(tips[1], tips[0] * [1, -1, 1])
    segs = sample_segments_b(geo)
    np.testing.assert_allclose(segs[1, 1], [0.1 - math.cos(10 * DEG) * 0.5, math.cos(10 * DEG) * math.cos(30 * DEG),
                                            0.05 - math.sin(10 * DEG)])
    np.testing.assert_allclose(segs[2, 1], [-0.4, 0, 0])
    np.testing.assert_allclose(segs[4, 1], [0, 0, -0.1])


def test_quaternion_of_the_attitude_matches_the_rotation_matrix() -> None:
    """q rotates body vectors into NED: q v q* == R_b_from_ned.T v (independent of the Euler formulas)."""
    from jsbsim_wake.physics.frames import R_b_from_ned, quat_ned_from_body

    rng = np.random.default_rng(11)
    for phi, theta, psi in rng.uniform(-3.0, 3.0, size=(20, 3)):
        w, x, y, z = quat_ned_from_body(phi, theta, psi)
        assert w * w + x * x + y * y + z * z == pytest.approx(1.0, abs=1e-12)
        # rotation matrix of a unit quaternion (Hamilton), written out
        Rq = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                       [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                       [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])
        assert np.allclose(Rq, R_b_from_ned(phi, theta, psi).T, atol=1e-12)
    # elementwise on arrays, NaN for non-finite angles
    q = quat_ned_from_body(np.zeros(3), np.zeros(3), np.array([0.0, np.pi, np.inf]))
    assert q[0][0] == 1.0 and abs(q[3][1]) == pytest.approx(1.0) and np.isnan(q[0][2])
