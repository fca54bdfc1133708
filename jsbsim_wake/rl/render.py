"""``render_mode="rgb_array"``: a small picture of the formation, drawn with numpy alone.

:func:`render_frame` gives an (H, 3 H, 3) uint8 RGB image (H = 200 by
default) of three panels, all in the formation leader's heading frame
(x behind, y right, z down, metres; the frame of the scenario's offsets):

1. **top view**: y to the right, x down the picture (flight is up); the
   whole formation, with every leader's two tip-vortex filaments (cyan,
   straight back from its effective tips at +-b'/2, b' = pi/4 b, the
   filaments of the paper's model).
2. **side view**, seen from the right: x to the right (flight is to the
   left), z down.
3. **station view**, from behind the first agent's station, zoomed to
   +-1.2 spans of the agent: y to the right, z down; the station (green
   cross), the agent (orange, its wing drawn at its roll angle), its track
   over the last two seconds, the error (red line), the vortex cores of the
   leaders at the station's distance behind them (cyan circles of the core
   radius' order, b / 20), and a bar at the right edge for the along-track
   error x (up: ahead of the station).

Aircraft are drawn as a fuselage and a wing line of their span (the top
view turns them by their heading off the frame's, the side view pitches
them; leaders white, agents orange, other trailers grey).  No text, no
fonts, no other dependency: a frame costs well under a millisecond.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from jsbsim_wake.telemetry import AC

BACKGROUND = (18, 22, 34)
GRID = (40, 46, 64)
LEADER = (235, 235, 235)
AGENT = (255, 150, 40)
OTHER = (150, 150, 150)
STATION = (60, 220, 100)
ERROR = (240, 60, 60)
VORTEX = (70, 200, 230)
TRACK = (150, 90, 30)

#: seconds of the agent's track drawn in the station view
TRACK_S = 2.0


def _line(img: np.ndarray, p0: tuple[float, float], p1: tuple[float, float], colour) -> None:
    """Draw a 1-pixel line from p0 to p1 (column, row floats), clipped to the image."""
    h, w = img.shape[:2]
    (c0, r0), (c1, r1) = p0, p1
    if not all(math.isfinite(v) for v in (c0, r0, c1, r1)):
        return
    n = int(min(max(abs(c1 - c0), abs(r1 - r0)), 4 * (h + w))) + 1
    t = np.linspace(0.0, 1.0, n + 1)
    cols = np.rint(c0 + (c1 - c0) * t).astype(np.int64)
    rows = np.rint(r0 + (r1 - r0) * t).astype(np.int64)
    keep = (cols >= 0) & (cols < w) & (rows >= 0) & (rows < h)
    img[rows[keep], cols[keep]] = colour


def _disc(img: np.ndarray, centre: tuple[float, float], radius: float, colour, ring: bool = False) -> None:
    h, w = img.shape[:2]
    c, r = centre
    if not (math.isfinite(c) and math.isfinite(r)):
        return
    rad = max(radius, 0.8)
    r0, r1 = max(int(r - rad - 1), 0), min(int(r + rad + 2), h)
    c0, c1 = max(int(c - rad - 1), 0), min(int(c + rad + 2), w)
    if r0 >= r1 or c0 >= c1:
        return
    rr, cc = np.mgrid[r0:r1, c0:c1]
    d2 = (rr - r) ** 2 + (cc - c) ** 2
    mask = d2 <= rad * rad
    if ring:
        mask &= d2 >= (rad - 1.2) ** 2
    img[r0:r1, c0:c1][mask] = colour


def _cross(img: np.ndarray, centre: tuple[float, float], size: float, colour) -> None:
    c, r = centre
    _line(img, (c - size, r), (c + size, r), colour)
    _line(img, (c, r - size), (c, r + size), colour)


class _View:
    """Metres of two frame axes -> pixel (column, row) of one square panel."""

    def __init__(self, size: int, centre_h: float, centre_v: float, half_m: float) -> None:
        self.size, self.ch, self.cv = size, centre_h, centre_v
        self.px_per_m = (size / 2 - 4) / max(half_m, 1e-6)

    def __call__(self, h_m: float, v_m: float) -> tuple[float, float]:
        return (self.size / 2 + (h_m - self.ch) * self.px_per_m, self.size / 2 + (v_m - self.cv) * self.px_per_m)

    def grid(self, img: np.ndarray, step_m: float) -> None:
        n = int(self.size / (step_m * self.px_per_m)) + 2
        for k in range(-n, n + 1):
            col = self.size / 2 + (k * step_m - (self.ch % step_m)) * self.px_per_m
            row = self.size / 2 + (k * step_m - (self.cv % step_m)) * self.px_per_m
            if 0 <= col < self.size:
                img[:, int(col)] = GRID
            if 0 <= row < self.size:
                img[int(row), :] = GRID


def _nice_step(half_m: float) -> float:
    """A grid spacing of 1, 2 or 5 x 10^k metres giving about four lines a half-panel."""
    raw = half_m / 4
    k = 10 ** math.floor(math.log10(raw))
    return next(m * k for m in (1, 2, 5, 10) if m * k >= raw)


def frame_positions(rows: np.ndarray, lead: int) -> np.ndarray:
    """Every aircraft's c.m. in the formation leader's heading frame (x behind, y right, z down), (n, 3) m."""
    psi = rows[lead, AC.PSI_RAD]
    c, s = math.cos(psi), math.sin(psi)
    d = rows[:, AC.N_M:AC.D_M + 1] - rows[lead, AC.N_M:AC.D_M + 1]
    return np.stack([-(d[:, 0] * c + d[:, 1] * s), -d[:, 0] * s + d[:, 1] * c, d[:, 2]], axis=1)


def station_positions(rows: np.ndarray, lead: int, agents: Sequence[int], leaders: Sequence[int],
                      pos: np.ndarray) -> np.ndarray:
    """Each agent's commanded station in the formation leader's frame, (k, 3) m."""
    psi0 = rows[lead, AC.PSI_RAD]
    out = np.zeros((len(agents), 3))
    for j, (i, L) in enumerate(zip(agents, leaders)):
        x, y, z = rows[i, AC.CMD_X_M], rows[i, AC.CMD_Y_M], rows[i, AC.CMD_Z_M]
        # the command is in the agent's leader's heading frame: turn it into the formation leader's
        dpsi = rows[L, AC.PSI_RAD] - psi0
        c, s = math.cos(dpsi), math.sin(dpsi)
        out[j] = pos[L] + (c * x + s * y, -s * x + c * y, z)
    return out


def render_frame(rows: np.ndarray, lead: int, leader_of: Sequence[int], agents: Sequence[int],
                 leaders: Sequence[int], spans_m: Sequence[float], track_m: np.ndarray | None = None,
                 size: int = 200) -> np.ndarray:
    """The picture (size, 3 size, 3) uint8 of the module docstring.

    rows: the telemetry (n, len(AC)); lead: the formation leader's row;
    leader_of: each aircraft's leader row (-1 for a leader); agents, leaders:
    the agents' rows and their leaders' rows; spans_m: every aircraft's span;
    track_m: the first agent's recent positions relative to its station
    (m, 3), frame axes, oldest first.
    """
    n = rows.shape[0]
    img = np.empty((size, 3 * size, 3), dtype=np.uint8)
    img[:] = BACKGROUND
    pos = frame_positions(rows, lead)
    stations = station_positions(rows, lead, agents, leaders, pos)
    psi0 = rows[lead, AC.PSI_RAD]
    agent_set = set(int(a) for a in agents)
    colour = [LEADER if leader_of[i] < 0 else (AGENT if i in agent_set else OTHER) for i in range(n)]
    gen = [i for i in range(n) if any(leader_of[k] == i for k in range(n))]   # wake generators drawn

    # panels 1 and 2: the whole formation
    pts = np.vstack([pos, stations])
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    centre = (lo + hi) / 2
    half = max(float(np.max(hi - lo)) / 2 * 1.25 + max(spans_m), 2.0 * max(spans_m))
    top = _View(size, centre[1], centre[0], half)
    side = _View(size, centre[0], centre[2], half)
    panel_top = img[:, :size]
    panel_side = img[:, size:2 * size]
    step = _nice_step(half)
    top.grid(panel_top, step)
    side.grid(panel_side, step)
    far = 3.0 * half
    for g in gen:
        b_eff = math.pi / 4 * spans_m[g]
        dpsi = rows[g, AC.PSI_RAD] - psi0
        c, s = math.cos(dpsi), math.sin(dpsi)
        for side_sign in (-1.0, 1.0):
            # tip (y = +-b'/2 in the generator's own frame) and a point far behind it
            tip = pos[g] + (s * side_sign * b_eff / 2, c * side_sign * b_eff / 2, 0.0)
            back = tip + (c * far, -s * far, 0.0)
            _line(panel_top, top(tip[1], tip[0]), top(back[1], back[0]), VORTEX)
            _line(panel_side, side(tip[0], tip[2]), side(back[0], back[2]), VORTEX)
    for j in range(len(agents)):
        st = stations[j]
        _cross(panel_top, top(st[1], st[0]), 4, STATION)
        _cross(panel_side, side(st[0], st[2]), 4, STATION)
    for i in range(n):
        p, b = pos[i], spans_m[i]
        dpsi = rows[i, AC.PSI_RAD] - psi0
        c, s = math.cos(dpsi), math.sin(dpsi)
        phi, theta = rows[i, AC.PHI_RAD], rows[i, AC.THETA_RAD]
        # (x, y) of points ahead (f) and right (r) of the c.m.: x = -f cos + r sin, y = f sin + r cos
        nose = (-c * 0.6 * b, s * 0.6 * b)
        tail = (c * 0.4 * b, -s * 0.4 * b)
        wing = (s * b / 2 * math.cos(phi), c * b / 2 * math.cos(phi))
        _line(panel_top, top(p[1] + tail[1], p[0] + tail[0]), top(p[1] + nose[1], p[0] + nose[0]), colour[i])
        _line(panel_top, top(p[1] - wing[1], p[0] - wing[0]), top(p[1] + wing[1], p[0] + wing[0]), colour[i])
        ct, stt = math.cos(theta), math.sin(theta)
        _line(panel_side, side(p[0] + 0.4 * b * ct, p[2] + 0.4 * b * stt),
              side(p[0] - 0.6 * b * ct, p[2] - 0.6 * b * stt), colour[i])
        _line(panel_side, side(p[0], p[2] - b / 2 * math.sin(phi)), side(p[0], p[2] + b / 2 * math.sin(phi)),
              colour[i])

    # panel 3: the first agent's station, from behind
    panel = img[:, 2 * size:]
    a0 = int(agents[0])
    b = spans_m[a0]
    zoom_half = 1.2 * b
    st = stations[0]
    view = _View(size, st[1], st[2], zoom_half)
    view.grid(panel, _nice_step(zoom_half))
    for g in gen:
        b_eff = math.pi / 4 * spans_m[g]
        dpsi = rows[g, AC.PSI_RAD] - psi0
        c, s = math.cos(dpsi), math.sin(dpsi)
        for side_sign in (-1.0, 1.0):
            core = pos[g] + (s * side_sign * b_eff / 2, c * side_sign * b_eff / 2, 0.0)
            _disc(panel, view(core[1], core[2]), spans_m[g] / 20 * view.px_per_m, VORTEX, ring=True)
    if track_m is not None and len(track_m):
        pts_px = [view(st[1] + t[1], st[2] + t[2]) for t in track_m]
        for p0, p1 in zip(pts_px[:-1], pts_px[1:]):
            _line(panel, p0, p1, TRACK)
    _cross(panel, view(st[1], st[2]), 6, STATION)
    p = pos[a0]
    _line(panel, view(st[1], st[2]), view(p[1], p[2]), ERROR)
    phi = rows[a0, AC.PHI_RAD]
    wy, wz = b / 2 * math.cos(phi), b / 2 * math.sin(phi)
    _line(panel, view(p[1] - wy, p[2] - wz), view(p[1] + wy, p[2] + wz), AGENT)
    _disc(panel, view(p[1], p[2]), 2.5, AGENT)
    # along-track error bar: up is ahead of the station (x < 0), full height = +-zoom_half
    ex = p[0] - st[0]
    mid = size / 2
    end = mid + max(-mid + 2, min(mid - 2, ex * view.px_per_m))
    for col in (size - 6, size - 5, size - 4):
        _line(panel, (col, mid), (col, end), ERROR)
    _line(panel, (size - 9, mid), (size - 1, mid), STATION)
    return img
