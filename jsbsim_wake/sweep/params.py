"""Sweep parameters: paths into a scenario document, and named shortcuts.

A dynamic sweep varies a scenario by editing its TOML document (the parsed
mapping) before :func:`~jsbsim_wake.scenario.parse_scenario` validates it, so
every value a sweep sets is checked by the scenario's own rules.

Path grammar
------------
``segment(.segment)*`` where a segment is a key followed by any number of
``[i]`` list indices, for example ``coupling.vortex``,
``aircraft.wing.start``, ``aircraft.wing.script[2].to[1]``.  After
``aircraft`` the next segment is the aircraft's *name* (``aircraft.wing``);
``aircraft[1]`` selects by position (use it for names that contain a dot).
Every table and list element along the path must exist in the base
scenario, except the last key of a table (it may be added) and the optional
sections ``atmosphere`` and ``limits`` (created when absent).

Shortcuts (dynamic)
-------------------
``trailer_x_span``, ``trailer_y_span``, ``trailer_z_span``
    the one trailer's offset component (x behind, y right, z down, leader
    spans; the trailer must use ``unit = "span"``), set in its ``start`` and
    in the ``to`` of every script phase: the trailer holds there.
``trailer_x_m``, ``trailer_y_m``, ``trailer_z_m``
    the same for a trailer with ``unit = "m"``.
``vortex``, ``weighting``, ``rate_terms``, ``core_coefficient``
    ``coupling.<key>``.
``turbulence``, ``turbulence_severity``, ``turbulence_wind_20ft_mps``
    ``atmosphere.<key>``;  ``turbulence_seed`` is ``atmosphere.seed``.
``generator_type``, ``follower_type``
    a bundled model in its approach configuration (``jsbsim_wake.tuning.models.BUNDLED``:
    model, airspeed, flaps, gear, mass; README "Wake encounters"): the scenario's
    ``[encounter]`` generator (default its leader) or follower becomes that aircraft.
``duration_s`` (number > 0) and ``wake_coupling`` (true/false) are options of
the run rather than of the scenario.

Static parameters (``kind = "static"``) are listed in
:data:`STATIC_PARAMETERS`.
"""

from __future__ import annotations

import copy
import re
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

from jsbsim_wake.errors import InputError

_SEGMENT = re.compile(r"^([A-Za-z_][A-Za-z0-9_\-]*)((?:\[\d+\])*)$")
_INDEX = re.compile(r"\[(\d+)\]")
_OPTIONAL_SECTIONS = ("atmosphere", "limits")

#: run options that are not part of the scenario document
RUN_OPTIONS: tuple[str, ...] = ("duration_s", "wake_coupling")

#: parameters of a static (coupling-core only) sweep, with their meaning
STATIC_PARAMETERS: dict[str, str] = {
    "case": "row of Table 1 (1-6): vortex model, weighting and rate terms",
    "y_over_b": "trail to the right of the leader, spans",
    "z_over_b": "trail below the leader, spans",
    "x_over_b": "trail behind the leader, spans (paper: 2)",
    "vortex": "vortex model, overrides the case's",
    "weighting": "gradient weighting, overrides the case's",
    "rate_terms": "1 or 2, overrides the case's",
    "core_coefficient": "k in r_c = k sqrt(tau), m/s^0.5, overrides the case's",
    "rate_units": "per_degree or per_radian reading of the Appendix's rate derivatives",
}

_COUPLING_SHORTCUTS = ("vortex", "weighting", "rate_terms", "core_coefficient")
_ATMOSPHERE_SHORTCUTS = {"turbulence": "turbulence", "turbulence_severity": "turbulence_severity",
                         "turbulence_wind_20ft_mps": "turbulence_wind_20ft_mps",
                         "turbulence_seed": "seed"}
_TRAILER_SHORTCUT = re.compile(r"^trailer_([xyz])_(span|m)$")


@dataclass(frozen=True)
class Step:
    """One step along a path: a table key, a list index, or an aircraft by name."""

    key: str | int
    by_name: bool = False


def parse_path(text: str, where: str) -> tuple[Step, ...]:
    """Split ``text`` into steps; InputError naming ``where`` when malformed."""
    steps: list[Step] = []
    parts = text.split(".")
    i = 0
    while i < len(parts):
        m = _SEGMENT.match(parts[i])
        if not m:
            raise InputError(f"{where}: malformed parameter path {text!r} (segment {parts[i]!r})")
        steps.append(Step(m.group(1)))
        indices = [int(x) for x in _INDEX.findall(m.group(2))]
        if m.group(1) == "aircraft" and not indices and i + 1 < len(parts):
            # the next segment names the aircraft, possibly followed by indices
            i += 1
            nm = _SEGMENT.match(parts[i])
            if not nm:
                raise InputError(f"{where}: malformed aircraft name in {text!r}")
            steps.append(Step(nm.group(1), by_name=True))
            indices = [int(x) for x in _INDEX.findall(nm.group(2))]
        steps.extend(Step(k) for k in indices)
        i += 1
    return tuple(steps)


def _descend(node: Any, step: Step, where: str, create: bool) -> Any:
    if step.by_name:
        if not isinstance(node, list):
            raise InputError(f"{where}: 'aircraft' is not a list in the base scenario")
        for item in node:
            if isinstance(item, Mapping) and item.get("name") == step.key:
                return item
        names = [a.get("name") for a in node if isinstance(a, Mapping)]
        raise InputError(f"{where}: no aircraft named {step.key!r} in the base scenario "
                         f"(aircraft: {', '.join(map(str, names))})")
    if isinstance(step.key, int):
        if not isinstance(node, list):
            raise InputError(f"{where}: [{step.key}] indexes something that is not a list")
        if not 0 <= step.key < len(node):
            raise InputError(f"{where}: index [{step.key}] out of range (length {len(node)})")
        return node[step.key]
    if not isinstance(node, dict):
        raise InputError(f"{where}: {step.key!r} looks into something that is not a table")
    if step.key not in node:
        if create and step.key in _OPTIONAL_SECTIONS:
            node[step.key] = {}
        else:
            raise InputError(f"{where}: no {step.key!r} in the base scenario")
    return node[step.key]


def set_path(doc: dict[str, Any], steps: tuple[Step, ...], value: Any, where: str) -> None:
    """Set ``value`` at ``steps`` inside ``doc`` (in place)."""
    node: Any = doc
    for step in steps[:-1]:
        node = _descend(node, step, where, create=True)
    last = steps[-1]
    if last.by_name:
        raise InputError(f"{where}: a path cannot end at a whole aircraft")
    if isinstance(last.key, int):
        if not isinstance(node, list) or not 0 <= last.key < len(node):
            raise InputError(f"{where}: index [{last.key}] is not in a list of the base scenario")
        node[last.key] = copy.deepcopy(value)
    else:
        if not isinstance(node, dict):
            raise InputError(f"{where}: {last.key!r} looks into something that is not a table")
        node[last.key] = copy.deepcopy(value)


def _only_trailer(doc: dict[str, Any], where: str) -> dict[str, Any]:
    trailers = [a for a in doc.get("aircraft", []) if isinstance(a, dict) and a.get("role") == "trailer"]
    if len(trailers) != 1:
        raise InputError(f"{where}: the base scenario has {len(trailers)} trailers; "
                         "name one with aircraft.<name>.start instead")
    return trailers[0]


def _trailer_offset(axis: int, unit: str) -> Callable[[dict[str, Any], Any, str], None]:
    def apply(doc: dict[str, Any], value: Any, where: str) -> None:
        t = _only_trailer(doc, where)
        if t.get("unit", "span") != unit:
            raise InputError(f"{where}: trailer {t.get('name')!r} uses unit = {t.get('unit', 'span')!r}, "
                             f"not {unit!r}")
        for vec in [t.get("start"), *(ph.get("to") for ph in t.get("script", []) if isinstance(ph, dict))]:
            if isinstance(vec, list) and len(vec) == 3:
                vec[axis] = value
    return apply


def _table_key(section: str, key: str) -> Callable[[dict[str, Any], Any, str], None]:
    def apply(doc: dict[str, Any], value: Any, where: str) -> None:
        table = doc.setdefault(section, {})
        if not isinstance(table, dict):
            raise InputError(f"{where}: {section!r} is not a table in the base scenario")
        table[key] = value
    return apply


def _encounter_aircraft(doc: dict[str, Any], which: str, where: str) -> dict[str, Any]:
    encounter = doc.get("encounter")
    if not isinstance(encounter, dict) or "follower" not in encounter:
        raise InputError(f"{where}: the base scenario has no [encounter] follower")
    name = encounter.get(which) if which == "follower" else encounter.get("generator")
    aircraft = [a for a in doc.get("aircraft", []) if isinstance(a, dict)]
    if name is None:            # the generator defaults to the follower's leader
        follower = [a for a in aircraft if a.get("name") == encounter["follower"]]
        name = follower[0].get("leader") if follower else None
    for a in aircraft:
        if a.get("name") == name:
            return a
    raise InputError(f"{where}: no aircraft {name!r} (the [encounter] {which}) in the base scenario")


def _aircraft_type(which: str) -> Callable[[dict[str, Any], Any, str], None]:
    def apply(doc: dict[str, Any], value: Any, where: str) -> None:
        from jsbsim_wake.tuning.models import BUNDLED     # imported here: static sweeps do without it

        if value not in BUNDLED:
            raise InputError(f"{where}: {value!r} is not a bundled model with an approach configuration "
                             f"(one of {', '.join(sorted(BUNDLED))})")
        a = _encounter_aircraft(doc, which, where)
        condition = BUNDLED[value].approach
        cfg = condition.configuration
        a.update(model=value, airspeed_mps=round(condition.airspeed_mps, 6), flaps=cfg.flaps, gear=cfg.gear.value)
        if cfg.mass_kg is None:
            a.pop("mass_kg", None)
        else:
            a["mass_kg"] = cfg.mass_kg
        a.pop("gains", None)         # the model's own approach gains
    return apply


_TYPE_SHORTCUTS = {"generator_type": "generator", "follower_type": "follower"}


def shortcut(name: str) -> Callable[[dict[str, Any], Any, str], None] | None:
    """The editor of a named dynamic shortcut, or None when ``name`` is not one."""
    if name in _TYPE_SHORTCUTS:
        return _aircraft_type(_TYPE_SHORTCUTS[name])
    m = _TRAILER_SHORTCUT.match(name)
    if m:
        return _trailer_offset("xyz".index(m.group(1)), m.group(2))
    if name in _COUPLING_SHORTCUTS:
        return _table_key("coupling", name)
    if name in _ATMOSPHERE_SHORTCUTS:
        return _table_key("atmosphere", _ATMOSPHERE_SHORTCUTS[name])
    return None


def apply_parameter(doc: dict[str, Any], name: str, value: Any, where: str) -> None:
    """Apply one scenario parameter (shortcut or path) to ``doc`` in place."""
    editor = shortcut(name)
    if editor is not None:
        editor(doc, value, where)
    else:
        set_path(doc, parse_path(name, where), value, where)
