"""Wakes that follow the flown path: history, descent, decay and induced field.

The paper's filaments (Dogan et al. 2005) are straight, infinite and frozen to
the generator's current velocity.  Here each generator instead lays its
tip-vortex pair down along the path its effective tips actually flew, and the
pair then evolves:

* **history** - every ``sample_interval_s`` a *node* (right and left tip
  position) is stored in a ring buffer of ``history_s``; the newest stretch,
  from the newest node to the tips now, is the *live* segment.  Positions are
  in a *world* frame that is Cartesian and fixed: the co-simulation uses ECEF
  (exact for runs of any length: no tangent-plane drift), tests use a flat
  NED frame.
* **transport** - rigid motion (the short wake): each node drifts with the
  ambient wind and descends under the pair's mutual induction at
  ``w = Gamma(age) / (2 pi b')`` along ``x_w x (right - left)`` normalised
  (down in level flight; tilted with the bank at emission, so a banked pair
  moves normal to its own plane).  Pair motion (the long-lived wake,
  :class:`~.config.VortexMotion`): each vortex on its own with the mean wind
  at its own height, the other's induction and the ground's images
  (:mod:`.transport`, :mod:`.history`).
* **decay** - the circulation of a node is ``Gamma0 * f(t*)``, ``t* = age/t0``,
  ``t0 = b'/w0 = 2 pi b'^2 / Gamma0`` (Gamma0, b': at emission).  ``f`` is the
  two-phase form of the P2P model (Holzaepfel, "Probabilistic two-phase wake
  vortex decay and transport model", J. Aircraft 40(2), 2003, 323-331)::

      f = A - exp(-R*^2 / (4 nu1* t*))                                t* <  T2*
      f = A - exp(-R*^2 / (4 nu1* t*)) - exp(-R*^2 / (4 nu2* (t* - T2*)))   t* >= T2*

  clipped to [0, 1]: phase 1 is slow diffusive decay, phase 2 (from T2*) the
  rapid decay.  Holzaepfel fits A = 1.1 to the 5-15 m averaged circulation;
  applied to the whole filament we take A = 1 so that f(0) = 1.  The numeric
  defaults of :class:`DecayParameters` are representative of weak turbulence,
  not a transcription of a fitted case: set them (T2* above all, which the
  P2P model ties to the ambient eddy dissipation rate and stratification) for
  the atmosphere at hand.  ``none`` keeps Gamma = Gamma0.
* **induced velocity** - Biot-Savart of each straight segment A->B,
  regularised with the core of the scenario's vortex model so that an
  infinitely long segment reproduces exactly that model's 2-D profile
  ``V_theta = Gamma/(2 pi h) g(h)`` (:mod:`~jsbsim_wake.physics.vortex`)::

      u = Gamma/(4 pi) * g(h)/h^2 * (r1 x r2)/|r0|^2 * r0.(r1/|r1| - r2/|r2|)

  with r1 = P - A, r2 = P - B, r0 = B - A and h = |r1 x r2|/|r0| the distance
  to the segment's line: rational family ``g/h^2 = 1/(h^2 + c)`` (hvm c = 0,
  burnham c = r_c^2), Gaussian family ``g/h^2 = (1 - exp(-h^2/c))/h^2``.
  The core follows the core law at the vortex age where the wake passes
  nearest the receiver's c.m. (the paper's convention, Sec. IV: the points
  of one receiver share one age); each segment keeps its own decayed Gamma.
* **near field** (:class:`NearField`) - by default the vortex lines close
  through the generator's *bound vortex* (left tip -> right tip, current
  Gamma): a lifting line, as Helmholtz asks.  This wake *starts* at the
  generator, so 2-5 spans behind it induces 1-7 % less than the paper's
  infinite filaments (the end effect, (1 + cos theta)/2 per filament).
  ``paper`` instead continues each filament from its tip straight ahead to
  infinity along the current flight direction: in steady straight flight
  path mode then reproduces straight mode (within 0.3 %, tested).
* **averaging** - the paper's six half-lines, weightings and rate terms
  unchanged (:func:`~jsbsim_wake.physics.averaging.combine`); the integrals
  I0 = int W ds and I1 = int s W ds are Gauss-Legendre, adaptive per
  (segment, half-line): a piece is accepted when the distance between the
  segment and the piece, sqrt(d^2 + c), is at least half the piece's length,
  with 2, 3, 5 or 8 points as that ratio falls (>= 8, 3, 1.2, 0.5: the
  Bernstein-ellipse bound rho^-2n of a pole at that distance is below 1e-6
  in each tier), otherwise bisected.
* **cost** - stretches of the wake are merged into chords no longer than
  ``merge_ratio`` times their distance to the receiver (Gamma
  length-averaged; exact on straight stretches, in a turn the chord's sag
  is at most d/(8R) of its distance), chords farther than
  ``cull_distance_m`` are dropped, and chords beyond ``FAR_RATIO`` half-line
  lengths take the 2-point rule on all six lines at once.  Each chord is
  integrated on all six lines by one kernel (:func:`chord_line_integrals`:
  the cross product r1 x r2 is linear along a line, so it is set up once per
  line and a point costs two norms, one division and the core's exponential).
  The vortex age at the receiver is searched only in the chords whose native
  segments can come nearest (a merged chord's segments lie in the ellipsoid of
  foci its ends and major axis their length), which finds the same segment as
  searching all of them.
* **accuracy** (tests/test_path_chord_kernel.py, against the brute-force
  reference of :func:`jsbsim_wake.bench.path.reference_outputs`): in contact in
  the racetrack's turn (3 s and 180 s of history), 2 and 3 NM behind a heavy on
  approach (180 s, pair motion, ground, weather decay), in a core and crossing
  the wake, every output is within 1e-4 m/s (wind), 2e-5 1/s (gradients) and
  1e-5 rad/s (rates) plus 3e-4 of its group's largest value; on the bench's
  racetrack contact (3 s and 180 s) and approach states the wind is within
  2e-5 m/s and the rates within 1.1e-6 rad/s (3 s: 1.1e-6 m/s, 3.2e-7 rad/s).

Sense of rotation as in the README, Conventions: the right-tip vortex turns counterclockwise
seen from behind; its vortex line runs aft along the right filament, forward
along the left one, and left -> right along the bound vortex.

Modules, one concept each: :mod:`.config` (options and decay law),
:mod:`.history` (nodes and their transport), :mod:`.segment` (the segment
Biot-Savart kernel and its quadrature), :mod:`.merge` (one wake on one
receiver: merging and culling), :mod:`.evaluate` (effective wind and rates).
Their public names are importable from here.
"""

from jsbsim_wake.physics.path_wake.config import (DECAY_CODE, NEAR_FIELD_CODE, DecayLaw, DecayParameters,
                                                  NearField, PathWakeConfig, Transport, WakeOptions,
                                                  decay_factor, initial_descent_speed_mps, reference_time_s)
from jsbsim_wake.physics.path_wake.evaluate import effective_path_wake, gather_vertices, path_evaluate, to_body
from jsbsim_wake.physics.path_wake.config import VortexMotion
from jsbsim_wake.physics.path_wake.history import (Ambient, NodeFrame, Nodes, Vertices, WakeHistory,
                                                   descent_distance_m, history_advance, history_advance_pair,
                                                   history_capacity, history_emit, history_seed_pair,
                                                   history_seed_straight, node_onset_star, still_air)
from jsbsim_wake.physics.path_wake.merge import FAR_RATIO, wake_line_integrals
from jsbsim_wake.physics.path_wake.segment import (ACCEPT_RATIO, MAX_PIECES, SEMI_INFINITE_PROXY_M,
                                                   chord_line_integrals, segment_distance_m,
                                                   segment_line_integrals)

__all__ = [
    "ACCEPT_RATIO", "DECAY_CODE", "FAR_RATIO", "MAX_PIECES", "NEAR_FIELD_CODE", "SEMI_INFINITE_PROXY_M",
    "Ambient", "DecayLaw", "DecayParameters", "NearField", "NodeFrame", "Nodes", "PathWakeConfig", "Transport",
    "Vertices", "VortexMotion", "WakeHistory", "WakeOptions",
    "chord_line_integrals", "decay_factor", "descent_distance_m", "effective_path_wake",
    "gather_vertices", "history_advance", "history_advance_pair", "history_capacity", "history_emit",
    "history_seed_pair", "history_seed_straight", "node_onset_star", "still_air",
    "initial_descent_speed_mps", "path_evaluate", "reference_time_s", "segment_distance_m",
    "segment_line_integrals", "to_body", "wake_line_integrals",
]
