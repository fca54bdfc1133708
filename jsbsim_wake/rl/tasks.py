"""The learning tasks: a scenario, the stations its agents hold, and how each episode starts.

A :class:`Task` takes a bundled scenario (or any :class:`~jsbsim_wake.scenario.Scenario`),
replaces the script of each agent's trailer by one hold at its station, sets
the episode's length and atmosphere, and draws every episode's start: each
trailer begins at its station plus an offset drawn uniformly from the box
``+-start_spread`` (the trailer's unit, as the scenario's offsets), and is
trimmed there.  Every other aircraft flies the scenario as written.

Bundled (:data:`TASKS`, by name; the Gymnasium ids of :mod:`~.registration`):

======================  ==================================================================================
``station-keeping``     ``formation``: the paper's tailless UAV (span 0.88 m, 19.8 m/s) holds 2 b behind and
                        0.9 b out of its leader, in the upwash of the leader's tip vortex, whose rolling moment
                        throws a trimmed aircraft out in seconds; calm air; 30 s; start +-(0.25, 0.25, 0.1) b;
                        agent at 20 Hz (``jsbsim_wake/StationKeeping-v0``)
``refueling-contact``   ``refueling``: the F-16 receiver holds the contact position 28 m behind and 10 m below
                        the 737 tanker, in its downwash, in the shared turbulence field (severity 3, von
                        Karman, a field per episode); 30 s; start +-(3, 2, 2) m; agent at 10 Hz
                        (``jsbsim_wake/RefuelingContact-v0``)
``echelon``             ``echelon``: two UAV trailers (``wing1``, ``wing2``) each hold 2 b behind and 0.85 b
                        out of the aircraft ahead; calm air; 30 s (the PettingZoo environment's default)
======================  ==================================================================================

:meth:`Task.from_scenario` wraps any scenario as it is written (its own
script, start and duration): the environments' ``scenario=`` argument.
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace

import numpy as np

from jsbsim_wake.errors import InputError
from jsbsim_wake.physics.turbulence.milspec import Spectrum
from jsbsim_wake.physics.turbulence.shared import TurbulenceFieldMode
from jsbsim_wake.rl.reward import RewardWeights
from jsbsim_wake.rl.termination import EpisodeLimits
from jsbsim_wake.scenario import Role, Scenario, TrailerPhase, Turbulence, load_scenario

Vec3 = tuple[float, float, float]


@dataclass(frozen=True)
class Task:
    """A station-keeping task (see the module docstring).

    stations: trailer name -> its station (x behind, y right, z down from its
        leader, in the trailer's unit); empty: fly the scenario's scripts.
    start_spread: half-widths of the box of start offsets (trailer's unit).
    duration_s: episode length (None: the scenario's).
    turbulence_severity: the shared field's severity 1..7 for every episode
        (a field per episode, from the episode's seed); None: the scenario's
        atmosphere as written; 0: calm (no turbulence at all).
    turbulence_wind_20ft_mps: the field's wind at 20 ft, which sets its
        intensity below 1000 ft (MIL-F-8785C: sigma_w = 0.1 W20 there; 7.7 m/s,
        15 kt, is the handbook's light turbulence); above 2000 ft the severity
        alone does.
    authority_absolute, authority_residual: the default action authority per
        control column (aileron, elevator, rudder, throttle) of each mode.
    """

    name: str
    description: str
    scenario: str | Scenario
    stations: tuple[tuple[str, Vec3], ...] = ()
    start_spread: Vec3 = (0.0, 0.0, 0.0)
    duration_s: float | None = 30.0
    turbulence_severity: int | None = None
    turbulence_spectrum: Spectrum = Spectrum.VON_KARMAN
    turbulence_wind_20ft_mps: float = 0.0
    agent_hz: float = 20.0
    authority_absolute: tuple[float, float, float, float] = (0.3, 0.3, 0.3, 0.3)
    authority_residual: tuple[float, float, float, float] = (0.1, 0.1, 0.1, 0.1)
    reward: RewardWeights = field(default_factory=RewardWeights)
    limits: EpisodeLimits = field(default_factory=EpisodeLimits)

    def __post_init__(self) -> None:
        spread = tuple(self.start_spread)
        if len(spread) != 3 or not all(isinstance(c, (int, float)) and math.isfinite(c) and c >= 0
                                       for c in spread):
            raise InputError(f"start_spread: must be three finite numbers >= 0, got {self.start_spread!r}")
        if self.turbulence_severity is not None and (isinstance(self.turbulence_severity, bool)
                                                     or self.turbulence_severity not in range(8)):
            raise InputError(f"turbulence_severity: must be 0 (calm) or 1..7, got {self.turbulence_severity!r}")
        if self.duration_s is not None and not (isinstance(self.duration_s, (int, float))
                                                and math.isfinite(self.duration_s) and self.duration_s > 0):
            raise InputError(f"duration_s: must be a number > 0, got {self.duration_s!r}")

    @classmethod
    def from_scenario(cls, scenario: str | os.PathLike[str] | Scenario, **overrides) -> "Task":
        """A scenario as it is written: its scripts, starts, duration and atmosphere."""
        sc = scenario if isinstance(scenario, Scenario) else load_scenario(os.fspath(scenario))
        return cls(name=sc.name, description=sc.description, scenario=sc, duration_s=None, **overrides)

    @property
    def agents(self) -> tuple[str, ...]:
        """The trailers that hold a station (empty for a scripted task)."""
        return tuple(name for name, _ in self.stations)

    def build_scenario(self) -> Scenario:
        """The scenario every episode flies, but for the starts (see :meth:`draw_starts`)."""
        sc = self.scenario if isinstance(self.scenario, Scenario) else load_scenario(self.scenario)
        by_name = {a.name: a for a in sc.aircraft}
        stations = dict(self.stations)
        for name in stations:
            a = by_name.get(name)
            if a is None or a.role is not Role.TRAILER:
                raise InputError(f"task {self.name!r}: station for {name!r}, which is not a trailer of "
                                 f"scenario {sc.name!r}")
        aircraft = tuple(
            replace(a, start=tuple(stations[a.name]), trailer_script=(
                TrailerPhase("hold station", 0.0, tuple(stations[a.name])),))  # type: ignore[arg-type]
            if a.name in stations else a for a in sc.aircraft)
        atm = sc.atmosphere
        if self.turbulence_severity == 0:
            atm = replace(atm, turbulence_field=TurbulenceFieldMode.JSBSIM, turbulence=Turbulence.NONE,
                          turbulence_severity=0)
        elif self.turbulence_severity is not None:
            atm = replace(atm, turbulence_field=TurbulenceFieldMode.SHARED,
                          turbulence=Turbulence.NONE,
                          turbulence_severity=int(self.turbulence_severity),
                          turbulence_spectrum=self.turbulence_spectrum,
                          turbulence_wind_20ft_mps=float(self.turbulence_wind_20ft_mps))
            atm.shared_turbulence()
        return replace(sc, aircraft=aircraft, atmosphere=atm,
                       duration_s=sc.duration_s if self.duration_s is None else float(self.duration_s))

    def draw_starts(self, rng: np.random.Generator) -> dict[str, Vec3] | None:
        """This episode's start offsets (trailer -> offset), or None if every start is the scenario's."""
        if not self.stations or not any(self.start_spread):
            return None
        spread = np.asarray(self.start_spread, dtype=float)
        return {name: tuple((np.asarray(s, dtype=float) + rng.uniform(-spread, spread)).tolist())
                for name, s in self.stations}  # type: ignore[misc]

    def with_options(self, **changes) -> "Task":
        """A copy with these fields changed (the environments' keyword overrides)."""
        return replace(self, **changes)


STATION_KEEPING = Task(
    name="station-keeping",
    description="paper UAV 2 b behind and 0.9 b out of its leader, in its tip vortex's upwash; calm; 30 s",
    scenario="formation",
    stations=(("wing", (2.0, 0.9, 0.0)),),
    start_spread=(0.25, 0.25, 0.1),
    duration_s=30.0,
    turbulence_severity=0,
    turbulence_wind_20ft_mps=7.7,
    agent_hz=20.0,
    authority_absolute=(0.3, 0.3, 0.3, 0.3),
    authority_residual=(0.1, 0.1, 0.1, 0.1),
    reward=RewardWeights(position_scale_m=2.5, velocity_scale_mps=1.0),
    limits=EpisodeLimits(max_station_error_m=5.0),
)

REFUELING_CONTACT = Task(
    name="refueling-contact",
    description="F-16 at the contact position 28 m behind and 10 m below the 737, in its downwash, in "
                "shared turbulence (severity 3); 30 s",
    scenario="refueling",
    stations=(("receiver", (28.0, 0.0, 10.0)),),
    start_spread=(3.0, 2.0, 2.0),
    duration_s=30.0,
    turbulence_severity=3,
    agent_hz=10.0,
    authority_absolute=(0.5, 0.5, 0.5, 0.5),
    authority_residual=(0.2, 0.2, 0.2, 0.2),
    reward=RewardWeights(position_scale_m=4.0, velocity_scale_mps=1.0),
    limits=EpisodeLimits(max_station_error_m=10.0),
)

ECHELON = Task(
    name="echelon",
    description="two UAV trailers, each 2 b behind and 0.85 b out of the aircraft ahead; calm; 30 s",
    scenario="echelon",
    stations=(("wing1", (2.0, 0.85, 0.0)), ("wing2", (2.0, 0.85, 0.0))),
    start_spread=(0.25, 0.25, 0.1),
    duration_s=30.0,
    turbulence_severity=0,
    agent_hz=20.0,
    authority_absolute=(0.3, 0.3, 0.3, 0.3),
    authority_residual=(0.1, 0.1, 0.1, 0.1),
    reward=RewardWeights(position_scale_m=2.5, velocity_scale_mps=1.0),
    limits=EpisodeLimits(max_station_error_m=5.0),
)

#: the bundled tasks by name
TASKS: Mapping[str, Task] = {t.name: t for t in (STATION_KEEPING, REFUELING_CONTACT, ECHELON)}


def resolve_task(task: "str | Task | None", scenario: "str | os.PathLike[str] | Scenario | None",
                 default: str) -> Task:
    """The task an environment flies: ``task`` (a name or a Task), else ``scenario`` as written, else ``default``."""
    if task is not None and scenario is not None:
        raise InputError("task, scenario: give one (a task names its scenario; scenario= flies one as written)")
    if scenario is not None:
        return Task.from_scenario(scenario)
    if task is None:
        task = default
    if isinstance(task, Task):
        return task
    if isinstance(task, str):
        found = TASKS.get(task)
        if found is None:
            raise InputError(f"task: no task named {task!r} (tasks: {', '.join(TASKS)})")
        return found
    raise InputError(f"task: must be a task name or a Task, got {type(task).__name__}")


def task_names() -> Sequence[str]:
    return tuple(TASKS)
