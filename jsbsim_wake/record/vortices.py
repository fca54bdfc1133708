"""The ``/aircraft/<generator>/vortices`` topic: each generator's vortex centrelines over sampled ages.

One message per generator at least once per simulated second (the first
recorded step of each second), schema ``jsbsim_wake.WakeVortices``, encoded
like the other data topics (CDR under a ros2msg definition,
:mod:`~jsbsim_wake.record.cdr`): a timestamp, then float64 sequences of one
length, one entry per sampled age (:data:`VORTEX_FIELDS`): the tips now
(age 0), then the history's nodes about every :data:`SAMPLE_SPACING_S` of age
to the oldest kept.  Positions in the run's NED frame (the virtual leader's
origin), m; circulations are the strengths of the two vortices (both >= 0;
the right one turns counterclockwise seen from behind, the left one
clockwise); the core radius is the one the receivers' field uses at that age
(the scenario's vortex model).

The scene: :func:`scene_update` draws each centreline on ``/scene/vortices``
as a line strip coloured by Gamma / Gamma0 of the message (blue at 0 to red
at Gamma0).  Between the sampling (:func:`sample_vortices`, the simulation
side, once per second in Python: never in the step) and the sinks the
message travels as JSON (:data:`~jsbsim_wake.record.protocol.Frame.VORTICES`).
"""

from __future__ import annotations

import json
import math
import struct
from collections.abc import Mapping

import numpy as np

from jsbsim_wake.physics.vortex import core_parameters
from jsbsim_wake.record.cdr import ENCAPSULATION, TIME_TYPE, _dependency
from jsbsim_wake.record.schemas import schema_dict
from jsbsim_wake.record.topics import WORLD_FRAME, SchemaName
from jsbsim_wake.telemetry import AC

#: the sequences of a message, in order
VORTEX_FIELDS: tuple[str, ...] = ("age_s", "left_n_m", "left_e_m", "left_d_m", "right_n_m", "right_e_m",
                                  "right_d_m", "gamma_left_m2_s", "gamma_right_m2_s", "core_radius_m")
#: age spacing of the samples, s (every node when they are farther apart)
SAMPLE_SPACING_S = 1.0
VORTICES_TOPIC_KIND = "vortices"
SCENE_VORTICES_TOPIC = "/scene/vortices"
ROS2_VORTICES_TYPE = "jsbsim_wake/msg/WakeVortices"

_HEAD = struct.Struct("<iI")
_U32 = struct.Struct("<I")


def vortices_topic(name: str) -> str:
    """``/aircraft/<name>/vortices``."""
    return f"/aircraft/{name}/{VORTICES_TOPIC_KIND}"


# ----------------------------------------------------------------------------- sampling

def sample_vortices(sim) -> dict[str, dict[str, list[float]]]:
    """Every generator's centrelines now (path mode; {} in straight mode), by aircraft name.

    ``sim``: the :class:`~jsbsim_wake.sim.engine.CoSimulation` after a sensed step.
    """
    h = sim.history
    if sim.path_config is None or h is None:
        return {}
    run, tel = sim.parts.run, sim.telemetry
    model = sim.parts.receivers.model
    R, o = run.R_ned0_from_ecef, run.origin_ecef_m
    out: dict[str, dict[str, list[float]]] = {}
    for k, v in enumerate(sim.vehicles):
        t = float(tel.aircraft[k, AC.T_S])
        n = int(h.count[k])
        idx = (int(h.head[k]) - np.arange(n)) % h.capacity
        ages = t - h.t_emit[k, idx]
        take: list[int] = []           # the nodes about every SAMPLE_SPACING_S of age after the tips
        next_age = SAMPLE_SPACING_S
        for j in range(n):
            if ages[j] >= next_age - 1e-9 or j == n - 1:
                take.append(j)
                next_age = ages[j] + SAMPLE_SPACING_S
        sel = idx[take]
        lag = (t - h.t_moved[k, sel])[:, None, None]
        pos = (h.pos_w[k, sel] + h.vel_w[k, sel] * lag - o) @ R.T     # (m, 2, 3) NED0, as the receivers use them
        tips = tel.filaments_ned_m[k, :, 0]                  # (2, 3) the tips now
        gamma_now = float(tel.aircraft[k, AC.GAMMA_M2_S])
        age = np.concatenate(([0.0], ages[take]))
        gam = np.concatenate(([gamma_now], h.gamma[k, sel]))
        g0 = np.concatenate(([gamma_now], h.gamma0[k, sel]))
        right = np.concatenate((tips[None, 0], pos[:, 0]))
        left = np.concatenate((tips[None, 1], pos[:, 1]))
        rc = [core_parameters(model.model_code, model.core_coefficient, model.viscosity_m2_s, float(a),
                              float(g))[1] for a, g in zip(age, g0)]
        out[v.name] = {"age_s": age.tolist(),
                       "left_n_m": left[:, 0].tolist(), "left_e_m": left[:, 1].tolist(),
                       "left_d_m": left[:, 2].tolist(),
                       "right_n_m": right[:, 0].tolist(), "right_e_m": right[:, 1].tolist(),
                       "right_d_m": right[:, 2].tolist(),
                       "gamma_left_m2_s": np.abs(gam).tolist(), "gamma_right_m2_s": np.abs(gam).tolist(),
                       "core_radius_m": [float(r) for r in rc]}
    return out


def payload(t_s: float, vortices: Mapping[str, Mapping[str, list[float]]]) -> bytes:
    """The JSON that carries one sampling to the sinks."""
    return json.dumps({"t_s": float(t_s), "generators": vortices}).encode()


# ----------------------------------------------------------------------------- CDR

def encode(log_ns: int, fields: Mapping[str, list[float]]) -> bytes:
    """One ``WakeVortices`` message in CDR (XCDR1, little endian; :mod:`~jsbsim_wake.record.cdr`)."""
    parts = [ENCAPSULATION, _HEAD.pack(*divmod(int(log_ns), 1_000_000_000))]
    position = _HEAD.size
    for name in VORTEX_FIELDS:
        values = np.asarray(fields[name], dtype="<f8")
        pad = -position % 4
        parts.append(b"\0" * pad + _U32.pack(values.size))
        position += pad + 4
        if values.size:
            pad = -position % 8
            parts.append(b"\0" * pad + values.tobytes())
            position += pad + 8 * values.size
    return b"".join(parts)


def decode(data: bytes) -> tuple[float, dict[str, np.ndarray]]:
    """(stamp in s, sequences) of one CDR ``WakeVortices`` message."""
    body = memoryview(data)[len(ENCAPSULATION):]
    sec, nsec = _HEAD.unpack_from(body, 0)
    position = _HEAD.size
    fields = {}
    for name in VORTEX_FIELDS:
        position += -position % 4
        (count,) = _U32.unpack_from(body, position)
        position += 4
        if count:
            position += -position % 8
        fields[name] = np.frombuffer(body, dtype="<f8", count=count, offset=position).copy()
        position += 8 * count
    return sec + nsec * 1e-9, fields


def schema_text() -> bytes:
    """The ros2msg definition of ``WakeVortices`` (field comments from its JSON Schema)."""
    document = schema_dict(SchemaName.VORTICES)
    props = document["properties"]
    lines = [f"# {ROS2_VORTICES_TYPE}: {document['description']}",
             f"{TIME_TYPE} timestamp  # {props['timestamp']['description']}"]
    lines += [f"float64[] {name}  # {props[name]['description']}" for name in VORTEX_FIELDS]
    lines += _dependency(TIME_TYPE, ["int32 sec", "uint32 nanosec"])
    return ("\n".join(lines) + "\n").encode()


# ----------------------------------------------------------------------------- scene

def _colour(fraction: float) -> dict[str, float]:
    f = 0.0 if not math.isfinite(fraction) else min(max(fraction, 0.0), 1.0)
    return {"r": f, "g": 0.2 * (1.0 - abs(2.0 * f - 1.0)), "b": 1.0 - f, "a": 0.9}


def scene_update(log_ns: int, vortices: Mapping[str, Mapping[str, list[float]]]) -> bytes:
    """A ``foxglove.SceneUpdate`` (JSON) of every generator's two centrelines, coloured by Gamma/Gamma0,
    in the world frame (ENU at the run's origin: x east, y north, z up)."""
    sec, nsec = divmod(int(log_ns), 1_000_000_000)
    stamp = {"sec": sec, "nsec": nsec}
    entities = []
    for name, f in vortices.items():
        g0 = f["gamma_right_m2_s"][0] if f["gamma_right_m2_s"] else float("nan")
        lines = []
        for side in ("left", "right"):
            pts = [{"x": e, "y": n, "z": -d} for n, e, d in zip(f[f"{side}_n_m"], f[f"{side}_e_m"],
                                                                f[f"{side}_d_m"])]
            colours = [_colour(g / g0 if g0 else float("nan")) for g in f[f"gamma_{side}_m2_s"]]
            lines.append({"type": 0, "pose": {"position": {"x": 0, "y": 0, "z": 0},
                                              "orientation": {"x": 0, "y": 0, "z": 0, "w": 1}},
                          "thickness": 3.0, "scale_invariant": True, "points": pts,
                          "color": {"r": 1, "g": 1, "b": 1, "a": 1}, "colors": colours, "indices": []})
        entities.append({"timestamp": stamp, "frame_id": WORLD_FRAME, "id": f"vortices/{name}",
                         "lifetime": {"sec": 0, "nsec": 0}, "frame_locked": False, "metadata": [],
                         "arrows": [], "cubes": [], "spheres": [], "cylinders": [], "lines": lines,
                         "triangles": [], "texts": [], "models": []})
    return json.dumps({"deletions": [], "entities": entities}).encode()
