"""Topic names, schema names, frames and the column layout of the run file.

This is the single description of what a run file holds; the encoder (writer
process) and the reader both use it, so a field is named once.

Frames
------
``world``   the 3-D scene frame: ENU at the virtual-leader origin (x east,
            y north, z up), chosen because Foxglove's 3-D panel draws its grid
            in the x-y plane with z up.  The NED data topics stay NED.
``<name>``  each aircraft's body frame, FRD (x forward, y right wing, z down),
            placed by a ``foxglove.FrameTransform`` world -> <name> on ``/tf``.

Scene
-----
``/scene``           the wake filaments (world frame), one ``SceneUpdate`` per step.
``/scene/aircraft``  the aircraft shapes: in each aircraft's own frame,
                     ``frame_locked`` (so ``/tf`` moves them) and lifetime 0
                     (they persist until replaced).  They never change, so
                     they are sent on the first recorded step of every
                     simulated second only.  A topic of their own, because a
                     viewer that seeks fetches the latest message of each
                     topic: the last aircraft message is then found however
                     many filament updates came after it (an entity replaces
                     one with the same id on the same topic only).

Rates
-----
The data topics (``/aircraft/<name>/state``, ``/wake``, ``/autopilot``) carry
every recorded row.  The *visual* topics (``/tf``, ``/scene``,
``/aircraft/<name>/fix``), which only draw the scene and the map, carry
every ``visual_every``-th recorded row (default 30 Hz; metadata
``visual_rate_hz``), counted from the first row, so a viewer gets a smooth
picture at a quarter of the bytes and encoding time of a 120 Hz run.
``/scene/aircraft`` stays at one message per block (1 Hz).
"""

from __future__ import annotations

from enum import Enum

from jsbsim_wake.telemetry import AC, PAIR

WORLD_FRAME = "world"
TF_TOPIC = "/tf"
SCENE_TOPIC = "/scene"
AIRCRAFT_SCENE_TOPIC = "/scene/aircraft"
EVENTS_TOPIC = "/events"

#: What the metadata key ``visual_topics`` says (the rate is ``visual_rate_hz``).
VISUAL_TOPICS_TEXT = ("/tf, /scene and /aircraft/<name>/fix at visual_rate_hz; /scene/aircraft once per second; "
                      "the data topics (state, wake, autopilot) at record_rate_hz")

#: MCAP metadata record names.
RUN_METADATA_NAME = "jsbsim_wake.run"
STATUS_METADATA_NAME = "jsbsim_wake.status"

#: Finish reason written by the writer process when its parent disappears.
LOST_PARENT_REASON = "writer lost its parent"


class AircraftTopic(Enum):
    """The per-aircraft topics, ``/aircraft/<name>/<value>``."""

    STATE = "state"
    WAKE = "wake"
    AUTOPILOT = "autopilot"
    FIX = "fix"


def aircraft_topic(name: str, kind: AircraftTopic) -> str:
    """Topic of one aircraft's stream, e.g. ``/aircraft/lead/state``."""
    return f"/aircraft/{name}/{kind.value}"


class SchemaName(Enum):
    """Schema names as written in the file (and file stems in jsbsim_wake/schemas)."""

    STATE = "jsbsim_wake.AircraftState"
    WAKE = "jsbsim_wake.AircraftWake"
    AUTOPILOT = "jsbsim_wake.AircraftAutopilot"
    FRAME_TRANSFORM = "foxglove.FrameTransform"
    LOCATION_FIX = "foxglove.LocationFix"
    SCENE_UPDATE = "foxglove.SceneUpdate"
    LOG = "foxglove.Log"


def field_name(column: AC | PAIR) -> str:
    """JSON field (and reader column) name of a telemetry column: its enum name, lower case."""
    return column.name.lower()


#: Telemetry columns carried by the state topic, in message order.
STATE_COLUMNS: tuple[AC, ...] = tuple(AC(i) for i in range(AC.T_S, AC.FUEL_FLOW_KG_S + 1))
#: Columns carried by the wake topic (after ``t_s``), in message order: the wake, then the shared
#: turbulence field (NaN when ``turbulence_field`` is not ``"shared"``).
WAKE_COLUMNS: tuple[AC, ...] = (tuple(AC(i) for i in range(AC.WIND_BX_MPS, AC.R_EFF_RAD_S + 1))
                                + tuple(AC(i) for i in range(AC.TURBULENCE_N_MPS, AC.TURBULENCE_R_RAD_S + 1)))
#: Columns carried by the autopilot topic (after ``t_s``; ``phase`` is an integer field).
AUTOPILOT_COLUMNS: tuple[AC, ...] = tuple(AC(i) for i in range(AC.CMD_X_M, AC.REL_Z_M + 1))
#: Per-generator fields inside a wake message's ``generators`` array.
GENERATOR_COLUMNS: tuple[PAIR, ...] = tuple(PAIR)

#: Reader column names of a generator field: ``<generator>.<field>``.
def generator_column(generator: str, column: PAIR) -> str:
    return f"{generator}.{field_name(column)}"
