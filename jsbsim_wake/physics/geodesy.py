"""WGS-84 geodesy: geodetic <-> ECEF, and the local NED rotation.

Relative positions of aircraft kilometres apart are taken as ECEF differences
rotated into a local NED frame; no flat-earth degree arithmetic.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

WGS84_A_M = 6378137.0
WGS84_F = 1.0 / 298.257223563
WGS84_E2 = WGS84_F * (2.0 - WGS84_F)


class GeodeticPoint(NamedTuple):
    """A point on or above the WGS-84 ellipsoid: geodetic latitude, longitude (rad), geodetic height (m)."""

    lat_rad: float
    lon_rad: float
    alt_m: float


@njit(cache=True)
def ecef_from_geodetic(lat_rad: float, lon_rad: float, h_m: float) -> np.ndarray:
    """ECEF position (m), shape (3,), of a point at geodetic latitude, longitude
    and height above the WGS-84 ellipsoid."""
    slat, clat = math.sin(lat_rad), math.cos(lat_rad)
    n = WGS84_A_M / math.sqrt(1.0 - WGS84_E2 * slat * slat)
    out = np.empty(3)
    out[0] = (n + h_m) * clat * math.cos(lon_rad)
    out[1] = (n + h_m) * clat * math.sin(lon_rad)
    out[2] = (n * (1.0 - WGS84_E2) + h_m) * slat
    return out


@njit(cache=True)
def R_ned_from_ecef(lat_rad: float, lon_rad: float) -> np.ndarray:
    """Rotation ECEF -> local NED at geodetic latitude and longitude, (3, 3)."""
    R = np.empty((3, 3))
    R_ned_from_ecef_into(lat_rad, lon_rad, R)
    return R


@njit(cache=True)
def R_ned_from_ecef_into(lat_rad: float, lon_rad: float, R: np.ndarray) -> None:
    """:func:`R_ned_from_ecef` into ``R`` (3, 3), without allocating."""
    slat, clat = math.sin(lat_rad), math.cos(lat_rad)
    slon, clon = math.sin(lon_rad), math.cos(lon_rad)
    R[0, 0] = -slat * clon
    R[0, 1] = -slat * slon
    R[0, 2] = clat
    R[1, 0] = -slon
    R[1, 1] = clon
    R[1, 2] = 0.0
    R[2, 0] = -clat * clon
    R[2, 1] = -clat * slon
    R[2, 2] = -slat


def geodetic_from_ecef(r_ecef_m: np.ndarray) -> tuple[float, float, float]:
    """Geodetic (lat_rad, lon_rad, h_m) of an ECEF point (Bowring iteration)."""
    x, y, z = (float(c) for c in r_ecef_m)
    lon = math.atan2(y, x)
    p = math.hypot(x, y)
    lat = math.atan2(z, p * (1.0 - WGS84_E2))
    h = 0.0
    for _ in range(8):
        slat = math.sin(lat)
        n = WGS84_A_M / math.sqrt(1.0 - WGS84_E2 * slat * slat)
        h = p / math.cos(lat) - n
        lat = math.atan2(z, p * (1.0 - WGS84_E2 * n / (n + h)))
    return lat, lon, h
