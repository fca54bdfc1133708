"""Compiled sampling of the shared field, and its gusts and rotary gusts on each aircraft.

Sampling a point: the field is frozen and advected with the mean wind W, so
the air at p (NED from the VL origin, m) at time t has the velocity the
stored field has at the air-frame point ``q = p - W t``.  Each level adds
the box of its tile (or, in a blend zone, the two or four boxes of the tiles
that meet there, with weights whose squares sum to one), yawed and offset as
that tile draws them (:mod:`~jsbsim_wake.physics.turbulence.design`,
"Tiles"), interpolated trilinearly (wrapped by index) and rotated back to
NED.  Any position and any time are valid; no straight leg runs through the
same air twice.

On one aircraft (:func:`turbulence_step`):

* the translational gusts are the field at the c.m., NED (m/s): the point
  values that MIL-HDBK-1797's gust model applies, and that JSBSim's own
  turbulence models apply (their averaging transfer function is 1);
* the rotary gusts p, q, r (body, rad/s) are the handbook's transfer
  functions of the field's body-axis w and v at the c.m. and of the spanwise
  difference of w between the wing tips
  (:mod:`~jsbsim_wake.physics.turbulence.rotary`): the q and r filters
  ``-(s/V)/(1 + 4bs/(pi V)) w`` and ``(s/V)/(1 + 3bs/(pi V)) v`` by Tustin's
  rule with the current true airspeed, and p by the fitted filter F_p of
  :class:`~jsbsim_wake.physics.turbulence.rotary.PFilter`.

The rates are the air's rates, p_aero = p - p_eff (README, Conventions: the same rule as
JSBSim's turbulence rates and the wake's).
"""

from __future__ import annotations

import math
from enum import IntEnum
from typing import NamedTuple

import numpy as np
import numpy.typing as npt
from numba import njit

from jsbsim_wake.physics.turbulence.design import LEVEL
from jsbsim_wake.physics.turbulence.prefetch import prefetch_cell


class TurbulenceOut(IntEnum):
    """Columns of the per-aircraft result of :func:`turbulence_step`."""

    N_MPS = 0       #: gust at the c.m., north, m/s
    E_MPS = 1       #: east, m/s
    D_MPS = 2       #: down, m/s
    P_RAD_S = 3     #: air roll rate p_eff, body, rad/s
    Q_RAD_S = 4     #: pitch
    R_RAD_S = 5     #: yaw


TURBULENCE_OUT_SIZE = len(TurbulenceOut)


class STATE(IntEnum):
    """Columns of the per-aircraft state of :func:`turbulence_step`: the filters and the last position."""

    STARTED = 0         #: 0 until the first step has set the state
    W_PREV_MPS = 1      #: body-axis w at the c.m., previous step
    V_PREV_MPS = 2      #: body-axis v at the c.m., previous step
    Q_PREV_RAD_S = 3    #: q_eff, previous step
    R_PREV_RAD_S = 4    #: r_eff, previous step


N_STATE = len(STATE)
#: The wing tips sample the coarsest levels down to the first whose spacing is at
#: most the span over this: the spanwise difference then holds 74-94 % of its
#: spectrum at f = V/b (the p filter is designed for the levels it sees), and
#: the finer levels' tip samples, each a cache miss of its own in a step loop,
#: are saved.
TIP_CELLS_PER_SPAN = 20.0


class PSECTION(IntEnum):
    """Coefficients of one first-order section of the p filter: ``y = B0 x + B1 x' - A1 y'``."""

    B0 = 0
    B1 = 1
    A1 = 2


class PSTATE(IntEnum):
    """State of one section of the p filter."""

    X_PREV = 0
    Y_PREV = 1


_M1 = np.uint64(0xBF58476D1CE4E5B9)
_M2 = np.uint64(0x94D049BB133111EB)
_GOLDEN = np.uint64(0x9E3779B97F4A7C15)
_ODD = np.uint64(0xD6E8FEB86659FD93)
_S30 = np.uint64(30)
_S27 = np.uint64(27)
_S31 = np.uint64(31)
_S11 = np.uint64(11)
_TWO_M53 = 2.0 ** -53
#: Yaws a tile can draw: YAW_STEPS equal steps of the circle (cos, sin), so that no tile pays for a
#: trigonometric function (a step of 0.35 deg; the draws are uniform over them).
YAW_STEPS = 1024
YAW_TABLE = np.array([[math.cos(2.0 * math.pi * k / YAW_STEPS), math.sin(2.0 * math.pi * k / YAW_STEPS)]
                      for k in range(YAW_STEPS)])
_YAW_MASK = np.uint64(YAW_STEPS - 1)
#: Slots per level of the tile cache (a power of two).
TILE_CACHE_SLOTS = 64


class TILE(IntEnum):
    """Columns of a tile-cache slot: which tile it holds and that tile's draws."""

    VALID = 0
    IX = 1
    IY = 2
    COS_YAW = 3
    SIN_YAW = 4
    OFFSET_X_M = 5
    OFFSET_Y_M = 6
    OFFSET_Z_M = 7


N_TILE_COLUMNS = len(TILE)


class PLAN(IntEnum):
    """Columns of one planned trilinear sample of :func:`sample_three` (one per point, level and tile)."""

    POINT = 0       #: which of the three points
    LEVEL = 1
    WEIGHT = 2      #: the tile's blend weight
    COS_YAW = 3
    SIN_YAW = 4
    X_CELL = 5      #: box coordinates, in cells
    Y_CELL = 6
    Z_CELL = 7


N_PLAN_COLUMNS = len(PLAN)
#: Most tiles a point meets in one level (a corner of four).
TILES_PER_LEVEL = 4


def tip_level_count(spacing_m, span_m: float) -> int:
    """How many of the coarsest levels (spacings ``spacing_m``, coarsest first) the wing tips of an
    aircraft of span ``span_m`` sample: down to the first whose spacing is at most b / TIP_CELLS_PER_SPAN,
    or all."""
    for i, dx in enumerate(spacing_m):
        if dx <= span_m / TIP_CELLS_PER_SPAN:
            return i + 1
    return len(spacing_m)


def new_step_work(n_levels: int) -> np.ndarray:
    """Scratch of :func:`turbulence_step` for a field of ``n_levels`` levels."""
    return np.zeros((3 * n_levels * TILES_PER_LEVEL + 8, N_PLAN_COLUMNS))


def new_tile_cache(n_levels: int) -> np.ndarray:
    """An empty tile cache, (n_levels, TILE_CACHE_SLOTS, N_TILE_COLUMNS) float64.

    The cache only keeps the draws of recently used tiles (a direct-mapped table
    per level): the field's values do not depend on it.
    """
    return np.zeros((n_levels, TILE_CACHE_SLOTS, N_TILE_COLUMNS))


@njit(cache=True)
def _mix64(z):
    """SplitMix64's finaliser (Steele, Lea & Flood 2014): a bijective hash of a uint64."""
    z = (z ^ (z >> _S30)) * _M1
    z = (z ^ (z >> _S27)) * _M2
    return z ^ (z >> _S31)


@njit(cache=True)
def tile_draws(key, ix, iy, out):
    """Draws of tile (ix, iy) of a level with ``key`` (uint64) into (4,) ``out``:
    the yaw step (an integer in [0, YAW_STEPS)) and three uniforms in [0, 1) for the offsets."""
    h = _mix64(key ^ _mix64(np.uint64(ix) * _GOLDEN + np.uint64(iy) * _ODD))
    h = _mix64(h + _GOLDEN)
    out[0] = float(h & _YAW_MASK)
    for j in range(1, 4):
        h = _mix64(h + _GOLDEN)
        out[j] = float(h >> _S11) * _TWO_M53


@njit(cache=True)
def _tile_slot(tile_cache, lvl, key, ix, iy, period_m, draws):
    """The slot of level ``lvl``'s tile cache that holds tile (ix, iy), filled from its draws if it did not.

    Indexes the cache directly (no array views: in a compiled loop a view costs reference counting).
    """
    slot = ((ix * 40503) ^ (iy * 30809)) & (TILE_CACHE_SLOTS - 1)
    if (tile_cache[lvl, slot, TILE.VALID] == 0.0 or tile_cache[lvl, slot, TILE.IX] != ix
            or tile_cache[lvl, slot, TILE.IY] != iy):
        tile_draws(key, ix, iy, draws)
        k = int(draws[0])
        tile_cache[lvl, slot, TILE.VALID] = 1.0
        tile_cache[lvl, slot, TILE.IX] = ix
        tile_cache[lvl, slot, TILE.IY] = iy
        tile_cache[lvl, slot, TILE.COS_YAW] = YAW_TABLE[k, 0]
        tile_cache[lvl, slot, TILE.SIN_YAW] = YAW_TABLE[k, 1]
        tile_cache[lvl, slot, TILE.OFFSET_X_M] = period_m * draws[1]
        tile_cache[lvl, slot, TILE.OFFSET_Y_M] = period_m * draws[2]
        tile_cache[lvl, slot, TILE.OFFSET_Z_M] = period_m * draws[3]
    return slot


@njit(cache=True)
def _ramp(t):
    """Smootherstep 6t^5 - 15t^4 + 10t^3 of t clipped to [0, 1]: 0 to 1 with zero first and second
    derivatives at the ends."""
    t = min(max(t, 0.0), 1.0)
    return min(t * t * t * (t * (6.0 * t - 15.0) + 10.0), 1.0)


@njit(cache=True)
def blend_weights(x_m, tile_m, blend_m):
    """Tiles along one axis at ``x_m``: (first tile index, count 1 or 2, its weight, the next one's).

    Inside a tile the weight is 1; in the zone of width ``blend_m`` about an
    edge, the lower tile has sqrt(1 - S(t)) and the upper sqrt(S(t)), S the
    smootherstep of t from 0 to 1 across the zone: the squares sum to one, and
    the weights have continuous first derivatives (S ~ 10 t^3 at the ends).
    """
    i = math.floor(x_m / tile_m)
    f = x_m - i * tile_m
    h = 0.5 * blend_m
    if f < h:
        r = _ramp((f + h) / blend_m)
        return int(i) - 1, 2, math.sqrt(1.0 - r), math.sqrt(r)
    if f > tile_m - h:
        r = _ramp((f - (tile_m - h)) / blend_m)
        return int(i), 2, math.sqrt(1.0 - r), math.sqrt(r)
    return int(i), 1, 1.0, 0.0


@njit(cache=True)
def _trilinear(values, lvl, x, y, z):
    """Trilinear value (three floats) of level ``lvl``'s periodic box at cell coordinates x, y, z.

    ``values`` is in the layout of :func:`~jsbsim_wake.physics.turbulence.field.pack_box`.
    """
    mask = values.shape[3] - 1     # n is a power of two: & wraps negative indices too
    fx0 = math.floor(x)
    fy0 = math.floor(y)
    fz0 = math.floor(z)
    tx = x - fx0
    ty = y - fy0
    tz = z - fz0
    i0 = int(fx0) & mask
    j0 = int(fy0) & mask
    k0 = int(fz0) & mask
    i1 = (i0 + 1) & mask
    j1 = (j0 + 1) & mask
    k1 = (k0 + 1) & mask
    a0 = i0 >> 1
    a1 = i1 >> 1
    b0 = j0 >> 1
    b1 = j1 >> 1
    p0 = i0 & 1
    p1 = i1 & 1
    q0 = j0 & 1
    q1 = j1 & 1
    w00 = (1.0 - tx) * (1.0 - ty)
    w01 = (1.0 - tx) * ty
    w10 = tx * (1.0 - ty)
    w11 = tx * ty
    lo0 = (w00 * values[lvl, a0, b0, k0, p0, q0, 0] + w01 * values[lvl, a0, b1, k0, p0, q1, 0]
           + w10 * values[lvl, a1, b0, k0, p1, q0, 0] + w11 * values[lvl, a1, b1, k0, p1, q1, 0])
    hi0 = (w00 * values[lvl, a0, b0, k1, p0, q0, 0] + w01 * values[lvl, a0, b1, k1, p0, q1, 0]
           + w10 * values[lvl, a1, b0, k1, p1, q0, 0] + w11 * values[lvl, a1, b1, k1, p1, q1, 0])
    lo1 = (w00 * values[lvl, a0, b0, k0, p0, q0, 1] + w01 * values[lvl, a0, b1, k0, p0, q1, 1]
           + w10 * values[lvl, a1, b0, k0, p1, q0, 1] + w11 * values[lvl, a1, b1, k0, p1, q1, 1])
    hi1 = (w00 * values[lvl, a0, b0, k1, p0, q0, 1] + w01 * values[lvl, a0, b1, k1, p0, q1, 1]
           + w10 * values[lvl, a1, b0, k1, p1, q0, 1] + w11 * values[lvl, a1, b1, k1, p1, q1, 1])
    lo2 = (w00 * values[lvl, a0, b0, k0, p0, q0, 2] + w01 * values[lvl, a0, b1, k0, p0, q1, 2]
           + w10 * values[lvl, a1, b0, k0, p1, q0, 2] + w11 * values[lvl, a1, b1, k0, p1, q1, 2])
    hi2 = (w00 * values[lvl, a0, b0, k1, p0, q0, 2] + w01 * values[lvl, a0, b1, k1, p0, q1, 2]
           + w10 * values[lvl, a1, b0, k1, p1, q0, 2] + w11 * values[lvl, a1, b1, k1, p1, q1, 2])
    return lo0 + tz * (hi0 - lo0), lo1 + tz * (hi1 - lo1), lo2 + tz * (hi2 - lo2)


@njit(cache=True)
def sample_air(values, levels, tile_keys, tile_cache, x_m, y_m, z_m, out_ned_mps, scratch, n_levels=-1):
    """Velocity of the frozen field at the air-frame point (x, y, z), NED, m/s, into (3,) ``out_ned_mps``.

    values (n_levels, N, N, N, 3) float32, levels (n_levels, N_LEVEL_COLUMNS)
    (:class:`~jsbsim_wake.physics.turbulence.design.LEVEL`), tile_keys (n_levels,) uint64,
    tile_cache from :func:`new_tile_cache` (updated); scratch (4,) (no allocation per call);
    n_levels: the coarsest this many levels only (-1: all).
    """
    out_ned_mps[0] = 0.0
    out_ned_mps[1] = 0.0
    out_ned_mps[2] = 0.0
    top = values.shape[0] if n_levels < 0 else n_levels
    for lvl in range(top):
        inv = levels[lvl, LEVEL.INV_SPACING]
        period = levels[lvl, LEVEL.PERIOD_M]
        tile_m = levels[lvl, LEVEL.TILE_M]
        blend_m = levels[lvl, LEVEL.BLEND_M]
        if tile_m <= 0.0:
            # an untiled level: its box lies over the air as it is (validation against known fields)
            v0, v1, v2 = _trilinear(values, lvl, x_m * inv, y_m * inv, z_m * inv)
            out_ned_mps[0] += v0
            out_ned_mps[1] += v1
            out_ned_mps[2] += v2
            continue
        ix0, nx, wx0, wx1 = blend_weights(x_m - levels[lvl, LEVEL.TILE_ORIGIN_X_M], tile_m, blend_m)
        iy0, ny, wy0, wy1 = blend_weights(y_m - levels[lvl, LEVEL.TILE_ORIGIN_Y_M], tile_m, blend_m)
        for a in range(nx):
            wa = wx0 if a == 0 else wx1
            for b in range(ny):
                w = wa * (wy0 if b == 0 else wy1)
                slot = _tile_slot(tile_cache, lvl, tile_keys[lvl], ix0 + a, iy0 + b, period, scratch)
                c = tile_cache[lvl, slot, TILE.COS_YAW]
                s = tile_cache[lvl, slot, TILE.SIN_YAW]
                # R_box_from_air is this yaw; the offset places the tile's window in the box
                bx = c * x_m + s * y_m + tile_cache[lvl, slot, TILE.OFFSET_X_M]
                by = -s * x_m + c * y_m + tile_cache[lvl, slot, TILE.OFFSET_Y_M]
                bz = z_m + tile_cache[lvl, slot, TILE.OFFSET_Z_M]
                v0, v1, v2 = _trilinear(values, lvl, bx * inv, by * inv, bz * inv)
                out_ned_mps[0] += w * (c * v0 - s * v1)
                out_ned_mps[1] += w * (s * v0 + c * v1)
                out_ned_mps[2] += w * v2


@njit(cache=True)
def _prefetch_corners(values, lvl, x_cell, y_cell, z_cell):
    """Prefetch the 2 x 2 column blocks that a trilinear sample at these cell coordinates reads."""
    mask = values.shape[3] - 1
    i0 = int(math.floor(x_cell)) & mask
    j0 = int(math.floor(y_cell)) & mask
    k0 = int(math.floor(z_cell)) & mask
    prefetch_cell(values, lvl, i0 >> 1, j0 >> 1, k0)
    if i0 & 1:
        prefetch_cell(values, lvl, ((i0 + 1) & mask) >> 1, j0 >> 1, k0)
    if j0 & 1:
        prefetch_cell(values, lvl, i0 >> 1, ((j0 + 1) & mask) >> 1, k0)
        if i0 & 1:
            prefetch_cell(values, lvl, ((i0 + 1) & mask) >> 1, ((j0 + 1) & mask) >> 1, k0)


@njit(cache=True)
def sample_three(values, levels, tile_keys, tile_cache, points_air_m, n_levels, out_ned_mps, plan, draws):
    """The field at three air-frame points at once, in two passes, NED, m/s.

    points_air_m (3, 3); n_levels (3,): the coarsest levels each point samples (-1: all);
    out_ned_mps (3, 3); plan (3 * n_levels * TILES_PER_LEVEL, N_PLAN_COLUMNS) and draws (4,):
    scratch.  The same values as three calls of :func:`sample_air`, summed in the same order.

    Why two passes: in a step loop nearly every sample of the finer levels is a
    cache miss, and one point's samples depend on one another only through the
    sum.  The first pass finds every tile and cell and asks for their cache
    lines; the second interpolates, by then from lines in flight or arrived.
    """
    n = 0
    for p in range(3):
        x_m = points_air_m[p, 0]
        y_m = points_air_m[p, 1]
        z_m = points_air_m[p, 2]
        top = values.shape[0] if n_levels[p] < 0 else int(n_levels[p])
        for lvl in range(top):
            inv = levels[lvl, LEVEL.INV_SPACING]
            tile_m = levels[lvl, LEVEL.TILE_M]
            if tile_m <= 0.0:
                plan[n, PLAN.POINT] = p
                plan[n, PLAN.LEVEL] = lvl
                plan[n, PLAN.WEIGHT] = 1.0
                plan[n, PLAN.COS_YAW] = 1.0
                plan[n, PLAN.SIN_YAW] = 0.0
                plan[n, PLAN.X_CELL] = x_m * inv
                plan[n, PLAN.Y_CELL] = y_m * inv
                plan[n, PLAN.Z_CELL] = z_m * inv
                n += 1
                continue
            period = levels[lvl, LEVEL.PERIOD_M]
            blend_m = levels[lvl, LEVEL.BLEND_M]
            ix0, nx, wx0, wx1 = blend_weights(x_m - levels[lvl, LEVEL.TILE_ORIGIN_X_M], tile_m, blend_m)
            iy0, ny, wy0, wy1 = blend_weights(y_m - levels[lvl, LEVEL.TILE_ORIGIN_Y_M], tile_m, blend_m)
            for a in range(nx):
                wa = wx0 if a == 0 else wx1
                for b in range(ny):
                    slot = _tile_slot(tile_cache, lvl, tile_keys[lvl], ix0 + a, iy0 + b, period, draws)
                    c = tile_cache[lvl, slot, TILE.COS_YAW]
                    s = tile_cache[lvl, slot, TILE.SIN_YAW]
                    xc = (c * x_m + s * y_m + tile_cache[lvl, slot, TILE.OFFSET_X_M]) * inv
                    yc = (-s * x_m + c * y_m + tile_cache[lvl, slot, TILE.OFFSET_Y_M]) * inv
                    zc = (z_m + tile_cache[lvl, slot, TILE.OFFSET_Z_M]) * inv
                    _prefetch_corners(values, lvl, xc, yc, zc)
                    plan[n, PLAN.POINT] = p
                    plan[n, PLAN.LEVEL] = lvl
                    plan[n, PLAN.WEIGHT] = wa * (wy0 if b == 0 else wy1)
                    plan[n, PLAN.COS_YAW] = c
                    plan[n, PLAN.SIN_YAW] = s
                    plan[n, PLAN.X_CELL] = xc
                    plan[n, PLAN.Y_CELL] = yc
                    plan[n, PLAN.Z_CELL] = zc
                    n += 1
    for p in range(3):
        out_ned_mps[p, 0] = 0.0
        out_ned_mps[p, 1] = 0.0
        out_ned_mps[p, 2] = 0.0
    for e in range(n):
        p = int(plan[e, PLAN.POINT])
        v0, v1, v2 = _trilinear(values, int(plan[e, PLAN.LEVEL]), plan[e, PLAN.X_CELL], plan[e, PLAN.Y_CELL],
                                plan[e, PLAN.Z_CELL])
        w = plan[e, PLAN.WEIGHT]
        c = plan[e, PLAN.COS_YAW]
        s = plan[e, PLAN.SIN_YAW]
        out_ned_mps[p, 0] += w * (c * v0 - s * v1)
        out_ned_mps[p, 1] += w * (s * v0 + c * v1)
        out_ned_mps[p, 2] += w * v2


@njit(cache=True)
def sample_points(values, levels, tile_keys, tile_cache, wind_ned_mps, t_s, points_ned_m, out_ned_mps):
    """Field velocity at points (m, 3) NED (m, from the VL origin) at time t_s; writes (m, 3) NED, m/s."""
    v = np.empty(3)
    scratch = np.empty(4)
    for p in range(points_ned_m.shape[0]):
        sample_air(values, levels, tile_keys, tile_cache, points_ned_m[p, 0] - wind_ned_mps[0] * t_s,
                   points_ned_m[p, 1] - wind_ned_mps[1] * t_s, points_ned_m[p, 2] - wind_ned_mps[2] * t_s, v,
                   scratch)
        for j in range(3):
            out_ned_mps[p, j] = v[j]


class Field(NamedTuple):
    """The sampled field as the kernels take it.

    values, levels, tile_keys, wind_ned_mps: the
    :class:`~jsbsim_wake.physics.turbulence.field.TurbulenceField`'s arrays (float32
    (n_levels, N/2, N/2, N, 2, 2, 3) m/s; (n_levels, N_LEVEL_COLUMNS); (n_levels,) uint64;
    (3,) m/s NED); tile_cache: its :func:`new_tile_cache`, updated by every step.
    """

    values: npt.NDArray[np.float32]
    levels: npt.NDArray[np.float64]
    tile_keys: npt.NDArray[np.uint64]
    tile_cache: npt.NDArray[np.float64]
    wind_ned_mps: npt.NDArray[np.float64]


class Rotary(NamedTuple):
    """The aircraft that fly through a field, their rotary-gust filters and their state (n aircraft).

    span_m (n,): b, m; tip_levels (n,) int64: the number of coarsest levels the tips sample
    (:func:`tip_level_count`); p_gain (n,), p_sections (n, S, 3) (columns :class:`PSECTION`):
    the p filters; p_state (n, S, 2) (columns :class:`PSTATE`), state (n, N_STATE)
    (:class:`STATE`): the filters' state, updated (an aircraft with ``state[i, STARTED] == 0``
    starts in steady state); work: scratch from :func:`new_step_work` (no allocation per step).
    """

    span_m: npt.NDArray[np.float64]
    tip_levels: npt.NDArray[np.int64]
    p_gain: npt.NDArray[np.float64]
    p_sections: npt.NDArray[np.float64]
    p_state: npt.NDArray[np.float64]
    state: npt.NDArray[np.float64]
    work: npt.NDArray[np.float64]


@njit(cache=True)
def turbulence_step(field, rotary, t_s, dt_s, positions_ned_m, R_b_from_ned, airspeed_mps, out):
    """Gusts and rotary gusts of every aircraft at ``t_s`` (one call per step, in step order).

    field: :class:`Field`; rotary: :class:`Rotary` (its state updated);
    t_s: time since the field was frozen, s; dt_s: the step (the filters' rate);
    positions_ned_m (n, 3): c.m., NED from the VL origin, m;
    R_b_from_ned (n, 3, 3): body from that NED frame;
    airspeed_mps (n,): true airspeed V (Taylor's hypothesis and the handbook's filters);
    out (n, 6): columns :class:`TurbulenceOut`.
    """
    values, levels, tile_keys, tile_cache, wind_ned_mps = field
    span_m, tip_levels, p_gain, p_sections, p_state, state, work = rotary
    n_plan = 3 * values.shape[0] * TILES_PER_LEVEL
    plan = work[:n_plan]
    pts = work[n_plan:n_plan + 3, :3]
    vel = work[n_plan + 3:n_plan + 6, :3]
    scratch = work[n_plan + 6, :4]
    tops = work[n_plan + 7, :3]
    c_t = 2.0 / dt_s
    for a in range(positions_ned_m.shape[0]):
        R = R_b_from_ned[a]
        x = positions_ned_m[a, 0] - wind_ned_mps[0] * t_s
        y = positions_ned_m[a, 1] - wind_ned_mps[1] * t_s
        z = positions_ned_m[a, 2] - wind_ned_mps[2] * t_s
        # the c.m. and the wing tips on the body y axis, (0, +-b/2, 0): R[1] is body y in NED
        half = 0.5 * span_m[a]
        dyx = half * R[1, 0]
        dyy = half * R[1, 1]
        dyz = half * R[1, 2]
        pts[0, 0] = x
        pts[0, 1] = y
        pts[0, 2] = z
        pts[1, 0] = x + dyx
        pts[1, 1] = y + dyy
        pts[1, 2] = z + dyz
        pts[2, 0] = x - dyx
        pts[2, 1] = y - dyy
        pts[2, 2] = z - dyz
        tops[0] = -1.0
        tops[1] = tip_levels[a]
        tops[2] = tip_levels[a]
        sample_three(values, levels, tile_keys, tile_cache, pts, tops, vel, plan, scratch)
        out[a, TurbulenceOut.N_MPS] = vel[0, 0]
        out[a, TurbulenceOut.E_MPS] = vel[0, 1]
        out[a, TurbulenceOut.D_MPS] = vel[0, 2]
        v_b = R[1, 0] * vel[0, 0] + R[1, 1] * vel[0, 1] + R[1, 2] * vel[0, 2]
        w_b = R[2, 0] * vel[0, 0] + R[2, 1] * vel[0, 1] + R[2, 2] * vel[0, 2]
        w_right = R[2, 0] * vel[1, 0] + R[2, 1] * vel[1, 1] + R[2, 2] * vel[1, 2]
        w_left = R[2, 0] * vel[2, 0] + R[2, 1] * vel[2, 1] + R[2, 2] * vel[2, 2]
        d_slope = (w_right - w_left) / span_m[a]
        st = state[a]
        sections = p_sections[a]
        ps = p_state[a]
        if st[STATE.STARTED] == 0.0:
            st[STATE.STARTED] = 1.0
            st[STATE.W_PREV_MPS] = w_b
            st[STATE.V_PREV_MPS] = v_b
            st[STATE.Q_PREV_RAD_S] = 0.0
            st[STATE.R_PREV_RAD_S] = 0.0
            for j in range(sections.shape[0]):     # every section has unit DC gain
                ps[j, PSTATE.X_PREV] = d_slope
                ps[j, PSTATE.Y_PREV] = d_slope
        speed = airspeed_mps[a]
        if speed > 1.0:
            tau_q = 4.0 * span_m[a] / (math.pi * speed)
            tau_r = 3.0 * span_m[a] / (math.pi * speed)
            q = ((-c_t / speed) * (w_b - st[STATE.W_PREV_MPS])
                 - (1.0 - tau_q * c_t) * st[STATE.Q_PREV_RAD_S]) / (1.0 + tau_q * c_t)
            r = ((c_t / speed) * (v_b - st[STATE.V_PREV_MPS])
                 - (1.0 - tau_r * c_t) * st[STATE.R_PREV_RAD_S]) / (1.0 + tau_r * c_t)
        else:
            q = 0.0
            r = 0.0
        st[STATE.W_PREV_MPS] = w_b
        st[STATE.V_PREV_MPS] = v_b
        st[STATE.Q_PREV_RAD_S] = q
        st[STATE.R_PREV_RAD_S] = r
        xin = d_slope
        for j in range(sections.shape[0]):
            yj = (sections[j, PSECTION.B0] * xin + sections[j, PSECTION.B1] * ps[j, PSTATE.X_PREV]
                  - sections[j, PSECTION.A1] * ps[j, PSTATE.Y_PREV])
            ps[j, PSTATE.X_PREV] = xin
            ps[j, PSTATE.Y_PREV] = yj
            xin = yj
        out[a, TurbulenceOut.P_RAD_S] = p_gain[a] * xin
        out[a, TurbulenceOut.Q_RAD_S] = q
        out[a, TurbulenceOut.R_RAD_S] = r
