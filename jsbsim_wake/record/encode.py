"""Turns blocks of telemetry rows into MCAP messages, in the writer process (the exact, template path).

The data topics (state, wake, autopilot) are ROS 2 CDR messages built with
numpy (:mod:`~jsbsim_wake.record.encode_cdr`): exact float64, NaN included.
The Foxglove topics are JSON, built from precomputed ``%``-format templates
rather than ``json.dumps`` (no dict building), with fixed decimals (0.1 mm,
1e-10 deg or quaternion units), which is all a viewer needs; a transform, fix
or filament line whose inputs are not finite is left out, because JSON has
no NaN, and so is one beyond the fixed-decimal range (:func:`~jsbsim_wake.record.blockfmt.printable`:
4.5e11 m, only ever a diverged state), whose exact values the data topics keep.

This is the reference encoder: the recorder writes with the compiled encoder
(:mod:`~jsbsim_wake.record.encode_fast`), which is compiled from these
templates and tested equal to this one, message by message.

The scene is split by how it changes (see :mod:`jsbsim_wake.record.topics`):
the filament lines go on ``/scene`` every row, the aircraft shapes, which
never change, on ``/scene/aircraft`` with the first row of every block only
(a block is one simulated second), so about 40% of the bytes of a step are
not formatted and compressed again each step.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from typing import Mapping

import numpy as np

from jsbsim_wake.record.blockfmt import printable
from jsbsim_wake.record.encode_cdr import DataEncoder
from jsbsim_wake.record.frames import enu_from_ned, quat_enu_from_body
from jsbsim_wake.record.topics import (
    AIRCRAFT_SCENE_TOPIC,
    SCENE_TOPIC,
    TF_TOPIC,
    WORLD_FRAME,
    AircraftTopic,
    aircraft_topic,
)
from jsbsim_wake.telemetry import AC

#: Span used to draw an aircraft whose span the metadata does not give, m.
DEFAULT_SPAN_M = 10.0

_PALETTE: tuple[tuple[float, float, float], ...] = (
    (0.20, 0.45, 0.90), (0.90, 0.35, 0.20), (0.20, 0.70, 0.30),
    (0.75, 0.30, 0.75), (0.85, 0.70, 0.10), (0.30, 0.75, 0.80),
)
_ZERO_POSE = '{"position":{"x":0,"y":0,"z":0},"orientation":{"x":0,"y":0,"z":0,"w":1}}'
_EMPTY_PRIMITIVES = ("arrows", "cubes", "spheres", "cylinders", "lines", "triangles", "texts", "models")

Message = tuple[str, int, bytes]  #: (topic, log time ns, message bytes: CDR or JSON)


def _color(rgb: tuple[float, float, float], alpha: float = 1.0) -> str:
    return '{"r":%g,"g":%g,"b":%g,"a":%g}' % (*rgb, alpha)


def _cube(x_m: float, z_m: float, size_m: tuple[float, float, float], color: str) -> str:
    return ('{"pose":{"position":{"x":%g,"y":0,"z":%g},"orientation":{"x":0,"y":0,"z":0,"w":1}},'
            '"size":{"x":%g,"y":%g,"z":%g},"color":%s}' % (x_m, z_m, *size_m, color))


def _entity(frame_id: str, entity_id: str, frame_locked: bool, **primitives: str) -> str:
    """An entity template with a ``%s`` hole for its timestamp; ``primitives`` are JSON array texts."""
    parts = [f'"{key}":{primitives.get(key, "[]")}' for key in _EMPTY_PRIMITIVES]
    return ('{"timestamp":%%s,"frame_id":%s,"id":%s,"lifetime":{"sec":0,"nsec":0},"frame_locked":%s,'
            '"metadata":[],%s}' % (json.dumps(frame_id), json.dumps(entity_id),
                                   "true" if frame_locked else "false", ",".join(parts)))


@dataclass(frozen=True)
class RunLayout:
    """What the encoder needs to know about a run (sent by the parent at start)."""

    names: tuple[str, ...]
    leader_index: tuple[int, ...]
    start_time_ns: int
    spans_m: Mapping[str, float]
    phase_names: Mapping[str, tuple[str, ...]]
    #: The visual topics (/tf, /scene, fix) carry every this-many-th recorded row (topics module: Rates).
    visual_every: int = 1

    def visual_rows(self, row0: int, rows: int) -> np.ndarray:
        """(rows,) bool: which rows of a block whose first row is recorded row ``row0`` carry the visual topics."""
        return (row0 + np.arange(rows)) % self.visual_every == 0

    @property
    def n_aircraft(self) -> int:
        return len(self.names)

    def topics(self) -> list[tuple[str, str]]:
        """(topic, schema name value) of every channel, in a stable order."""
        from jsbsim_wake.record.topics import EVENTS_TOPIC, SchemaName

        out: list[tuple[str, str]] = []
        for i, name in enumerate(self.names):
            out.append((aircraft_topic(name, AircraftTopic.STATE), SchemaName.STATE.value))
            out.append((aircraft_topic(name, AircraftTopic.WAKE), SchemaName.WAKE.value))
            if self.leader_index[i] >= 0:
                out.append((aircraft_topic(name, AircraftTopic.AUTOPILOT), SchemaName.AUTOPILOT.value))
            out.append((aircraft_topic(name, AircraftTopic.FIX), SchemaName.LOCATION_FIX.value))
        out.append((TF_TOPIC, SchemaName.FRAME_TRANSFORM.value))
        out.append((AIRCRAFT_SCENE_TOPIC, SchemaName.SCENE_UPDATE.value))
        out.append((SCENE_TOPIC, SchemaName.SCENE_UPDATE.value))
        out.append((EVENTS_TOPIC, SchemaName.LOG.value))
        return out


class BlockEncoder:
    """Encodes blocks of rows; build once per run (templates are precomputed)."""

    def __init__(self, layout: RunLayout) -> None:
        self._layout = layout
        n = layout.n_aircraft
        self._data = DataEncoder(layout.names, layout.leader_index, layout.phase_names)
        self._topics = {
            kind: [aircraft_topic(name, kind) for name in layout.names] for kind in AircraftTopic
        }
        name_json = [json.dumps(name) for name in layout.names]
        self._tf_tmpl = [
            '{"timestamp":%%s,"parent_frame_id":"%s","child_frame_id":%s,'
            '"translation":{"x":%%.4f,"y":%%.4f,"z":%%.4f},'
            '"rotation":{"x":%%.10f,"y":%%.10f,"z":%%.10f,"w":%%.10f}}' % (WORLD_FRAME, nj)
            for nj in name_json
        ]
        colors = [_PALETTE[i % len(_PALETTE)] for i in range(n)]
        self._fix_tmpl = [
            '{"timestamp":%%s,"frame_id":%s,"latitude":%%.10f,"longitude":%%.10f,"altitude":%%.4f,'
            '"position_covariance":[0,0,0,0,0,0,0,0,0],"position_covariance_type":0,"color":%s}'
            % (name_json[i], _color(colors[i]))
            for i in range(n)
        ]
        self._aircraft_entity = [self._aircraft_shape(i, colors[i]) for i in range(n)]
        self._wake_entity = [
            _entity(WORLD_FRAME, f"{name}/wake", False, lines="%s") for name in layout.names
        ]
        self._wake_line = [
            '[{"type":2,"pose":%s,"thickness":2,"scale_invariant":true,"points":[%%s],"color":%s,'
            '"colors":[],"indices":[]}]' % (_ZERO_POSE, _color(colors[i], 0.8))
            for i in range(n)
        ]

    def _aircraft_shape(self, i: int, rgb: tuple[float, float, float]) -> str:
        """Entity template of aircraft ``i`` in its own FRD frame: fuselage, wing and fin boxes scaled by span."""
        name = self._layout.names[i]
        b = float(self._layout.spans_m.get(name, DEFAULT_SPAN_M))
        color = _color(rgb)
        cubes = "[%s]" % ",".join((
            _cube(0.0, 0.0, (0.8 * b, 0.08 * b, 0.08 * b), color),
            _cube(0.05 * b, 0.0, (0.15 * b, b, 0.02 * b), color),
            _cube(-0.35 * b, -0.08 * b, (0.1 * b, 0.01 * b, 0.15 * b), color),
        ))
        texts = ('[{"pose":{"position":{"x":0,"y":0,"z":%g},"orientation":{"x":0,"y":0,"z":0,"w":1}},'
                 '"billboard":true,"font_size":14,"scale_invariant":true,"color":%s,"text":%s}]'
                 % (-0.3 * b, _color((1.0, 1.0, 1.0)), json.dumps(name)))
        return _entity(name, name, True, cubes=cubes, texts=texts)

    def encode(self, aircraft: np.ndarray, pairs: np.ndarray, filaments_ned_m: np.ndarray,
               row0: int = 0) -> list[Message]:
        """Messages of a block, in time order; the first row also carries the aircraft shapes.

        ``aircraft`` (rows, n, len(AC)), ``pairs`` (rows, n, n, len(PAIR)),
        ``filaments_ned_m`` (rows, n, 2, 2, 3): rows of
        :class:`~jsbsim_wake.telemetry.Telemetry` arrays.  ``row0`` is
        the index of the block's first row in the run: the visual topics go
        with the rows :meth:`RunLayout.visual_rows` selects.
        """
        layout = self._layout
        n = layout.n_aircraft
        t_s = aircraft[:, 0, AC.T_S]
        log_ns = (np.rint(t_s * 1e9).astype(np.int64) + layout.start_time_ns).tolist()
        stamps = ['{"sec":%d,"nsec":%d}' % divmod(t, 1_000_000_000) for t in log_ns]
        pos_enu = enu_from_ned(aircraft[:, :, AC.N_M:AC.D_M + 1])
        quat = quat_enu_from_body(aircraft[:, :, AC.PHI_RAD], aircraft[:, :, AC.THETA_RAD], aircraft[:, :, AC.PSI_RAD])
        tf_vals = np.concatenate((pos_enu, quat), axis=-1)
        tf_ok = (printable(pos_enu, 4).all(axis=-1) & printable(quat, 10).all(axis=-1)).tolist()
        tf_vals = tf_vals.tolist()
        fix_vals = np.stack((np.degrees(aircraft[:, :, AC.LAT_RAD]), np.degrees(aircraft[:, :, AC.LON_RAD]),
                             aircraft[:, :, AC.ALT_M]), axis=-1)
        fix_ok = (printable(fix_vals[..., :2], 10).all(axis=-1) & printable(fix_vals[..., 2], 4)).tolist()
        fix_vals = fix_vals.tolist()
        fil_enu = enu_from_ned(filaments_ned_m.reshape(filaments_ned_m.shape[0], n, 4, 3))
        fil_ok = printable(fil_enu, 4).all(axis=(-1, -2)).tolist()
        fil_vals = fil_enu.reshape(fil_enu.shape[0], n, 12).tolist()
        phase = np.nan_to_num(aircraft[:, :, AC.PHASE], nan=-1.0).astype(np.int64).tolist()
        data = self._data.encode(aircraft, pairs, np.asarray(log_ns, dtype=np.int64))
        spans = {kind: [self._data.span(kind, i) if self._data.has(kind, i) else (0, 0) for i in range(n)]
                 for kind in (AircraftTopic.STATE, AircraftTopic.WAKE, AircraftTopic.AUTOPILOT)}
        point = '{"x":%.4f,"y":%.4f,"z":%.4f}'
        four_points = ",".join([point] * 4)
        visual = layout.visual_rows(row0, len(log_ns)).tolist()

        out: list[Message] = []
        append = out.append
        for r in range(len(log_ns)):
            stamp = stamps[r]
            t_ns = log_ns[r]
            vis = visual[r]
            for i in range(n):
                for kind in (AircraftTopic.STATE, AircraftTopic.WAKE):
                    start, end = spans[kind][i]
                    append((self._topics[kind][i], t_ns, data[r, start:end].tobytes()))
                if self._data.has(AircraftTopic.AUTOPILOT, i):
                    start, end = spans[AircraftTopic.AUTOPILOT][i]
                    tails, unknown = self._data.phase_tails(i)
                    k = phase[r][i]
                    append((self._topics[AircraftTopic.AUTOPILOT][i], t_ns,
                            data[r, start:end].tobytes() + (tails[k] if 0 <= k < len(tails) else unknown)))
                if vis and fix_ok[r][i]:
                    append((self._topics[AircraftTopic.FIX][i], t_ns,
                            (self._fix_tmpl[i] % (stamp, *fix_vals[r][i])).encode()))
            for i in range(n):
                if vis and tf_ok[r][i]:
                    append((TF_TOPIC, t_ns, (self._tf_tmpl[i] % (stamp, *tf_vals[r][i])).encode()))
            if r == 0:
                entities = [self._aircraft_entity[i] % stamp for i in range(n)]
                append((AIRCRAFT_SCENE_TOPIC, t_ns,
                        ('{"deletions":[],"entities":[%s]}' % ",".join(entities)).encode()))
            if not vis:
                continue
            entities = []
            for i in range(n):
                lines = self._wake_line[i] % (four_points % tuple(fil_vals[r][i])) if fil_ok[r][i] else "[]"
                entities.append(self._wake_entity[i] % (stamp, lines))
            append((SCENE_TOPIC, t_ns, ('{"deletions":[],"entities":[%s]}' % ",".join(entities)).encode()))
        return out
