"""Sweep files: frozen dataclasses from TOML, validated (every run) on load.

A sweep file names what to vary and what to measure::

    name = "formation-map"
    description = "..."
    kind = "dynamic"              # "dynamic" (JSBSim runs, default) or "static" (coupling core only)
    scenario = "formation"        # dynamic: bundled scenario name, or a path relative to this file
    keep = "metrics"              # "metrics" (default) or "mcap" (also each run's recording)
    record_rate_hz = 20.0         # mcap only: decimate the recordings (default: every step)
    solo = "auto"                 # dynamic: when a run flies its solo run (jsbsim_wake.sim.solo):
                                  # "auto" (default) in turbulence when a change-against-solo metric
                                  # or keep = "mcap" needs it; "flown" always; "constant" never
    batch = 1                     # runs per parallel task (default 1 dynamic, 250 static)

    [set]                         # parameters applied to every run, before the varied ones
    duration_s = 60.0
    "aircraft.wing.script" = [{ name = "hold", at_s = 0.0, to = [2.0, 1.0, 0.0] }]

    [grid]                        # a cartesian product (first key varies slowest);
    trailer_y_span = [0.5, 1.0]   # [[grid]] several times: the union of the products;
                                  # a value list may be { linspace = [lo, hi, n] }
    trailer_z_span = [-0.1, 0.0]
    # or  [[cases]]  one table per run
    # or  [random]   count = 100, seed = 1, [random.draw] name = { uniform = [lo, hi] }
    #                | { normal = [mean, sd] } | { integers = [lo, hi] } (lo <= n < hi)
    #                | { choice = [a, b, ...] }
    #                | { loguniform = [lo, hi] } (0 < lo <= hi: ln x uniform, for scales
    #                  spanning decades such as the eddy dissipation rate)
    # or  [grid] with [random]: the random draws at every grid point (the same draws at each)

    [[metrics]]                   # dynamic: see jsbsim_wake.sweep.metrics
    kind = "thrust_change_pct"
    aircraft = "wing"             # default: the scenario's only trailer
    phase = "hold"                # optional; after_s / before_s optional (s)
    name = "thrust_pct"           # column name (default: the kind)

    [[plots]]                     # heat maps (PNG) of a metric over two parameters
    x = "trailer_y_span"
    y = "trailer_z_span"
    value = "thrust_pct"

Parameters are the names of :mod:`jsbsim_wake.sweep.params` (paths into the
scenario, shortcuts, run options) for dynamic sweeps, and
:data:`~jsbsim_wake.sweep.params.STATIC_PARAMETERS` for static ones (the
``[static]`` table then gives the base point).  Static sweeps take
``metrics = ["dCl", ...]`` (a subset of
:data:`~jsbsim_wake.sweep.static.STATIC_METRICS`, default all).

Unknown keys, wrong values and paths that do not exist in the base scenario
are :class:`~jsbsim_wake.errors.InputError` naming the key.  Every run's
scenario is built and validated when the file is loaded, before anything runs.
"""

from __future__ import annotations

import copy
import hashlib
import itertools
import json
import math
import tomllib
from dataclasses import dataclass
from enum import Enum
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from jsbsim_wake import validation as v
from jsbsim_wake.errors import InputError
from jsbsim_wake.scenario import load_scenario, parse_scenario
from jsbsim_wake.sim.solo import SoloMode
from jsbsim_wake.sweep.metrics import MetricKind, MetricSpec, metric_columns, telemetry_column
from jsbsim_wake.sweep.params import STATIC_PARAMETERS, apply_parameter
from jsbsim_wake.sweep.static import DEFAULT_STATIC_BASE, STATIC_METRICS, static_point
from jsbsim_wake.tomlfile import bundled, read_named_toml

if TYPE_CHECKING:   # the models module imports jsbsim; static sweeps do without it
    from jsbsim_wake.sweep.models import ModelFiles

#: bump when the meaning of a row changes, so that old journals are not reused
FORMAT_VERSION = 1
DEFAULT_STATIC_BATCH = 250

_TOP = ("name", "description", "kind", "scenario", "keep", "record_rate_hz", "batch", "solo", "set",
        "static", "grid", "cases", "random", "metrics", "plots")
_METRIC = ("name", "kind", "aircraft", "phase", "after_s", "before_s", "threshold_m", "column")
_PLOT = ("x", "y", "value", "file", "title")
_RANDOM = ("count", "seed", "draw")
_DISTRIBUTIONS = ("uniform", "loguniform", "normal", "integers", "choice")
#: columns every results table has besides parameters and metrics
RESERVED_COLUMNS = ("run", "key", "status", "reason", "error", "sim_time_s", "wall_time_s", "mcap")


class SweepKind(str, Enum):
    DYNAMIC = "dynamic"     #: JSBSim runs of a scenario
    STATIC = "static"       #: the paper's tunnel pair through the coupling core


class Keep(str, Enum):
    METRICS = "metrics"     #: the table only
    MCAP = "mcap"           #: the table and each run's recording (OUT/runs/<key>.mcap)


@dataclass(frozen=True)
class PlotSpec:
    """A heat map of ``value`` (a metric column) over parameters ``x`` and ``y``."""

    x: str
    y: str
    value: str
    file: str
    title: str


@dataclass(frozen=True)
class RunSpec:
    """One run of the design.

    params: the varied parameters, JSON values, in declaration order.
    payload: what the worker needs (a dynamic run's scenario document and
    options, or a static point); not part of the key beyond ``params``.
    """

    index: int
    key: str
    params: tuple[tuple[str, Any], ...]
    payload: Any

    def param_dict(self) -> dict[str, Any]:
        return dict(self.params)


@dataclass(frozen=True)
class DynamicRun:
    """The worker's input for one dynamic run.

    ``scenario_doc`` keeps ``aircraft_dir`` as written (for the recording);
    the worker runs on ``models`` instead (:mod:`jsbsim_wake.sweep.models`).
    """

    scenario_doc: dict[str, Any]
    scenario_name: str
    duration_s: float | None
    wake_coupling: bool
    models: ModelFiles | None = None     #: the user's / project's model folders the run needs
    #: RunOptions.solo of the run (the sweep's ``solo``, resolved against its metrics)
    solo: SoloMode = SoloMode.AUTO


@dataclass(frozen=True)
class SweepSpec:
    name: str
    description: str
    kind: SweepKind
    scenario: str | None            #: as written in the file (dynamic)
    keep: Keep
    record_rate_hz: float | None
    batch: int
    parameters: tuple[str, ...]     #: varied parameter names, table order
    metrics: tuple[MetricSpec, ...]  #: dynamic
    static_metrics: tuple[str, ...]  #: static
    plots: tuple[PlotSpec, ...]
    runs: tuple[RunSpec, ...]
    fingerprint: str
    source_text: str = ""
    source_path: str = ""

    @property
    def metric_names(self) -> tuple[str, ...]:
        """The metric columns of the results table (a change against solo has a ``<name>_pm`` column too)."""
        if self.kind is SweepKind.STATIC:
            return self.static_metrics
        return tuple(c for m in self.metrics for c in metric_columns(m))


# ------------------------------------------------------------------------ helpers

def _canonical(obj: Any) -> str:
    return json.dumps(obj, sort_keys=True, separators=(",", ":"), default=str)


def _sha(text: str) -> str:
    return hashlib.sha256(text.encode()).hexdigest()


def run_key(fingerprint: str, params: dict[str, Any], models: str | None = None) -> str:
    """Stable hash of one run: the sweep's fingerprint, the run's parameters and the
    digest of the model files it carries (an edited model is not a finished run)."""
    doc: dict[str, Any] = {"fingerprint": fingerprint, "params": params}
    if models is not None:
        doc["models"] = models
    return _sha(_canonical(doc))[:20]


def _json_value(value: Any, where: str) -> Any:
    """TOML values as JSON values (datetimes are not parameters)."""
    if isinstance(value, (bool, int, float, str)):
        if isinstance(value, float) and not math.isfinite(value):
            raise InputError(f"{where}: must be finite, got {value!r}")
        return value
    if isinstance(value, list):
        return [_json_value(x, f"{where}[{i}]") for i, x in enumerate(value)]
    if isinstance(value, dict):
        return {k: _json_value(x, v.join(where, k)) for k, x in value.items()}
    raise InputError(f"{where}: not a parameter value ({type(value).__name__})")


# ------------------------------------------------------------------------ design

def _grid(obj: Any, path: str) -> list[list[tuple[str, Any, str]]]:
    tables = obj if isinstance(obj, list) else [obj]
    runs: list[list[tuple[str, Any, str]]] = []
    for t, table in enumerate(tables):
        tpath = path if not isinstance(obj, list) else f"{path}[{t}]"
        g = v.mapping(table, tpath)
        if not g:
            raise InputError(f"{tpath}: a grid needs at least one parameter")
        axes = []
        for name, values in g.items():
            p = v.join(tpath, name)
            if isinstance(values, dict):
                values = _linspace(values, p)
            if not isinstance(values, list) or not values:
                raise InputError(f"{p}: must be a non-empty list of values or {{ linspace = [lo, hi, n] }}")
            axes.append([(name, _json_value(x, f"{p}[{i}]"), f"{p}[{i}]") for i, x in enumerate(values)])
        runs.extend(list(combo) for combo in itertools.product(*axes))
    return runs


def _linspace(obj: dict[str, Any], path: str) -> list[float]:
    """``{ linspace = [lo, hi, n] }``: n evenly spaced values from lo to hi inclusive."""
    v.check_keys(obj, path, ("linspace",))
    args = v.get(obj, "linspace", path)
    p = v.join(path, "linspace")
    if not isinstance(args, list) or len(args) != 3:
        raise InputError(f"{p}: must be [lo, hi, n]")
    lo, hi = v.number(args[0], f"{p}[0]"), v.number(args[1], f"{p}[1]")
    n = v.integer(args[2], f"{p}[2]", minimum=1)
    # rounded so that the parameters (and hence the run keys) read cleanly
    return [round(float(x), 12) for x in np.linspace(lo, hi, n)]


def _cases(obj: Any, path: str) -> list[list[tuple[str, Any, str]]]:
    if not isinstance(obj, list) or not obj:
        raise InputError(f"{path}: must be a non-empty list of tables ([[cases]])")
    runs = []
    for i, case in enumerate(obj):
        p = f"{path}[{i}]"
        c = v.mapping(case, p)
        runs.append([(name, _json_value(x, v.join(p, name)), v.join(p, name)) for name, x in c.items()])
    return runs


def _draws(spec: Any, where: str, rng: np.random.Generator, count: int) -> list[Any]:
    d = v.mapping(spec, where)
    v.check_keys(d, where, _DISTRIBUTIONS)
    if len(d) != 1:
        raise InputError(f"{where}: give exactly one of {', '.join(_DISTRIBUTIONS)}")
    (dist, args), = d.items()
    p = v.join(where, dist)
    if dist == "choice":
        if not isinstance(args, list) or not args:
            raise InputError(f"{p}: must be a non-empty list of values")
        options = [_json_value(x, f"{p}[{i}]") for i, x in enumerate(args)]
        return [options[int(j)] for j in rng.integers(0, len(options), count)]
    if dist == "integers":
        if not isinstance(args, list) or len(args) != 2:
            raise InputError(f"{p}: must be [lo, hi] with lo <= n < hi")
        lo, hi = (v.integer(x, f"{p}[{i}]") for i, x in enumerate(args))
        if hi <= lo:
            raise InputError(f"{p}: needs lo < hi, got {args!r}")
        return [int(x) for x in rng.integers(lo, hi, count)]
    a, b = v.vector(args, p, 2)
    if dist == "uniform":
        if b < a:
            raise InputError(f"{p}: needs lo <= hi, got {args!r}")
        return [float(x) for x in rng.uniform(a, b, count)]
    if dist == "loguniform":
        if not a > 0.0:
            raise InputError(f"{p}[0]: must be > 0, got {args[0]!r}")
        if b < a:
            raise InputError(f"{p}: needs lo <= hi, got {args!r}")
        # ln x uniform on [ln lo, ln hi]; rounded so that the parameters (and the run keys) read cleanly
        x = np.clip(np.exp(rng.uniform(math.log(a), math.log(b), count)), a, b)
        return [float(f"{xi:.12g}") for xi in x]
    if b < 0:
        raise InputError(f"{p}[1]: standard deviation must be >= 0, got {b!r}")
    return [float(x) for x in rng.normal(a, b, count)]


def _random(obj: Any, path: str) -> list[list[tuple[str, Any, str]]]:
    r = v.mapping(obj, path)
    v.check_keys(r, path, _RANDOM)
    count = v.integer(v.get(r, "count", path), v.join(path, "count"), minimum=1)
    seed = v.integer(v.get(r, "seed", path), v.join(path, "seed"), minimum=0)
    draw = v.mapping(v.get(r, "draw", path), v.join(path, "draw"))
    if not draw:
        raise InputError(f"{v.join(path, 'draw')}: at least one parameter is required")
    columns = []
    for j, (name, spec) in enumerate(draw.items()):
        # one stream per parameter, so adding a parameter does not change the others' draws
        rng = np.random.default_rng([seed, j])
        p = v.join(v.join(path, "draw"), name)
        columns.append([(name, x, p) for x in _draws(spec, p, rng, count)])
    return [list(row) for row in zip(*columns)]


def _design(d: dict[str, Any]) -> list[list[tuple[str, Any, str]]]:
    given = [k for k in ("grid", "cases", "random") if k in d]
    if given == ["grid", "random"]:
        # the same draws at every grid point (common random numbers: two grid points differ by
        # their grid values alone, not by their draws); grid points vary slowest
        draws = _random(d["random"], "random")
        return [point + draw for point in _grid(d["grid"], "grid") for draw in draws]
    if len(given) != 1:
        raise InputError("design: give exactly one of [grid], [[cases]] and [random], or [grid] with [random]"
                         + (f" (got {', '.join(given)})" if given else ""))
    key = given[0]
    return {"grid": _grid, "cases": _cases, "random": _random}[key](d[key], key)


# ------------------------------------------------------------------------ dynamic

def _base_document(ref: str, sweep_dir: Path | None) -> tuple[dict[str, Any], str, str]:
    """The base scenario's TOML document, name and file ("" for a bundled one).

    Validated by the scenario loader; the file is what a relative
    ``aircraft_dir`` resolves against, in ``sweep`` exactly as in ``run``.
    """
    from jsbsim_wake.scenario import bundled_scenarios
    if ref in bundled_scenarios():
        sc = load_scenario(ref)
        return tomllib.loads(sc.source_text), sc.name, ""
    path = Path(ref)
    if not path.is_absolute() and sweep_dir is not None and (sweep_dir / path).exists():
        path = sweep_dir / path
    try:
        sc = load_scenario(str(path))
    except InputError as exc:
        raise InputError(f"scenario: {exc}") from None
    return tomllib.loads(sc.source_text), sc.name, str(path.resolve())


def _apply_dynamic(doc: dict[str, Any], options: dict[str, Any], name: str, value: Any,
                   where: str) -> None:
    if name == "duration_s":
        options[name] = v.number(value, where, exclusive_minimum=0.0, maximum=86400.0)
    elif name == "wake_coupling":
        options[name] = v.boolean(value, where)
    else:
        apply_parameter(doc, name, value, where)


def _check_scenario(doc: dict[str, Any], name: str, where: str, source_path: str = ""):
    try:
        return parse_scenario(doc, name=name, source_path=source_path)
    except InputError as exc:
        raise InputError(f"{where}: {exc}") from None


def _dynamic_metrics(items: Any, scenario) -> tuple[MetricSpec, ...]:
    from jsbsim_wake.scenario import Role
    if not isinstance(items, list) or not items:
        raise InputError("metrics: a dynamic sweep needs at least one [[metrics]] table")
    trailers = [a for a in scenario.aircraft if a.role is Role.TRAILER]
    by_name = {a.name: a for a in scenario.aircraft}
    out: list[MetricSpec] = []
    for i, item in enumerate(items):
        p = f"metrics[{i}]"
        m = v.mapping(item, p)
        v.check_keys(m, p, _METRIC)
        kind = v.enum(v.get(m, "kind", p), v.join(p, "kind"), MetricKind)
        if "aircraft" in m:
            aircraft = v.string(m["aircraft"], v.join(p, "aircraft"))
            if aircraft not in by_name:
                raise InputError(f"{v.join(p, 'aircraft')}: no aircraft named {aircraft!r} "
                                 f"(aircraft: {', '.join(by_name)})")
        elif len(trailers) == 1:
            aircraft = trailers[0].name
        else:
            raise InputError(f"{v.join(p, 'aircraft')}: required (the scenario has "
                             f"{len(trailers)} trailers)")
        cfg = by_name[aircraft]
        if (kind.needs_trailer or "phase" in m) and cfg.role is not Role.TRAILER:
            raise InputError(f"{p}: {aircraft!r} is not a trailer (kind {kind.value!r}"
                             f"{' with a phase' if 'phase' in m else ''} needs one)")
        phase = None
        if "phase" in m:
            phase = v.string(m["phase"], v.join(p, "phase"))
            names = ["start", *(ph.name for ph in cfg.trailer_script)]
            if phase not in names:
                raise InputError(f"{v.join(p, 'phase')}: {aircraft!r} has no phase {phase!r} "
                                 f"(phases: {', '.join(map(repr, names))})")
        threshold = None
        if kind.needs_threshold:
            threshold = v.number(v.get(m, "threshold_m", p), v.join(p, "threshold_m"), minimum=0.0)
        elif "threshold_m" in m:
            raise InputError(f"{v.join(p, 'threshold_m')}: only for fraction_outside and exceeds")
        column = None
        if kind.needs_column:
            text = v.string(v.get(m, "column", p), v.join(p, "column"))
            column = telemetry_column(text)
            if column is None:
                raise InputError(f"{v.join(p, 'column')}: unknown telemetry column {text!r}")
        elif "column" in m:
            raise InputError(f"{v.join(p, 'column')}: only for the statistic kinds (mean, max_abs, ...)")
        after = v.number(m.get("after_s", 0.0), v.join(p, "after_s"), minimum=0.0)
        before = v.number(m["before_s"], v.join(p, "before_s"), exclusive_minimum=after) \
            if "before_s" in m else math.inf
        name = v.string(m.get("name", kind.value), v.join(p, "name"))
        out.append(MetricSpec(name, kind, aircraft, phase, after, before, threshold, column))
    return tuple(out)


def _static_metrics(items: Any) -> tuple[str, ...]:
    if items is None:
        return STATIC_METRICS
    if not isinstance(items, list) or not items:
        raise InputError("metrics: a static sweep takes a non-empty list of names "
                         f"({', '.join(STATIC_METRICS)})")
    for i, name in enumerate(items):
        if name not in STATIC_METRICS:
            raise InputError(f"metrics[{i}]: unknown static metric {name!r} "
                             f"(expected one of: {', '.join(STATIC_METRICS)})")
    return tuple(items)


def _plots(items: Any, parameters: tuple[str, ...], metrics: tuple[str, ...]) -> tuple[PlotSpec, ...]:
    if items is None:
        return ()
    if not isinstance(items, list):
        raise InputError("plots: must be a list of tables ([[plots]])")
    out = []
    for i, item in enumerate(items):
        p = f"plots[{i}]"
        m = v.mapping(item, p)
        v.check_keys(m, p, _PLOT)
        x, y = (v.string(v.get(m, k, p), v.join(p, k)) for k in ("x", "y"))
        for k, name in (("x", x), ("y", y)):
            if name not in parameters:
                raise InputError(f"{v.join(p, k)}: {name!r} is not a varied parameter "
                                 f"(parameters: {', '.join(parameters)})")
        value = v.string(v.get(m, "value", p), v.join(p, "value"))
        if value not in metrics:
            raise InputError(f"{v.join(p, 'value')}: {value!r} is not a metric "
                             f"(metrics: {', '.join(metrics)})")
        file = v.string(m.get("file", f"{value}.png"), v.join(p, "file"))
        if Path(file).name != file or not file.endswith(".png"):
            raise InputError(f"{v.join(p, 'file')}: must be a plain file name ending in .png, got {file!r}")
        out.append(PlotSpec(x, y, value, file, v.string(m.get("title", value), v.join(p, "title"))))
    return tuple(out)


# ------------------------------------------------------------------------ parse / load

def parse_sweep(doc: Any, *, name: str, source_text: str = "", source_path: str = "",
                sweep_dir: Path | None = None) -> SweepSpec:
    """Validate a sweep document (the parsed TOML) and build every run."""
    d = v.mapping(doc, "")
    v.check_keys(d, "", _TOP)
    kind = v.enum(d.get("kind", "dynamic"), "kind", SweepKind)
    keep = v.enum(d.get("keep", "metrics"), "keep", Keep)
    rate = d.get("record_rate_hz")
    if rate is not None:
        if keep is not Keep.MCAP:
            raise InputError('record_rate_hz: only with keep = "mcap"')
        rate = v.number(rate, "record_rate_hz", exclusive_minimum=0.0)
    batch = v.integer(d.get("batch", DEFAULT_STATIC_BATCH if kind is SweepKind.STATIC else 1),
                      "batch", minimum=1)
    fixed = v.mapping(d.get("set", {}), "set")
    design = _design(d)
    parameters = tuple(dict.fromkeys(n for run in design for n, _, _ in run))

    if kind is SweepKind.STATIC:
        if "scenario" in d:
            raise InputError("scenario: not used by a static sweep")
        if keep is Keep.MCAP:
            raise InputError('keep: a static sweep has no recordings (use "metrics")')
        if "solo" in d:
            raise InputError("solo: only for a dynamic sweep (a static one has no runs to fly solo)")
        base = dict(DEFAULT_STATIC_BASE)
        static_table = v.mapping(d.get("static", {}), "static")
        for section, table in (("static", static_table), ("set", fixed)):
            for key, value in table.items():
                if key not in STATIC_PARAMETERS:
                    raise InputError(f"{v.join(section, key)}: unknown static parameter "
                                     f"(expected one of: {', '.join(STATIC_PARAMETERS)})")
                base[key] = _json_value(value, v.join(section, key))
        static_point(base, "static")
        metrics: tuple[MetricSpec, ...] = ()
        static_metrics = _static_metrics(d.get("metrics"))
        fingerprint = _sha(_canonical({"v": FORMAT_VERSION, "kind": kind.value, "base": base,
                                       "metrics": static_metrics}))
        runs = []
        for i, run in enumerate(design):
            values = dict(base)
            for pname, value, where in run:
                if pname not in STATIC_PARAMETERS:
                    raise InputError(f"{where}: unknown static parameter {pname!r} "
                                     f"(expected one of: {', '.join(STATIC_PARAMETERS)})")
                values[pname] = value
            point = static_point(values, f"run {i}")
            params = {pname: value for pname, value, _ in run}
            runs.append(RunSpec(i, run_key(fingerprint, params), tuple(params.items()), point))
    else:
        if "static" in d:
            raise InputError("static: only for kind = \"static\"")
        ref = v.string(v.get(d, "scenario", ""), "scenario")
        from jsbsim_wake.sweep.models import ModelCollector
        base_doc, scenario_name, scenario_path = _base_document(ref, sweep_dir)
        collector = ModelCollector()
        base_options: dict[str, Any] = {"duration_s": None, "wake_coupling": True}
        for key, value in fixed.items():
            _apply_dynamic(base_doc, base_options, key, _json_value(value, v.join("set", key)),
                           v.join("set", key))
        base_scenario = _check_scenario(base_doc, scenario_name, "set", scenario_path)
        metrics = _dynamic_metrics(d.get("metrics"), base_scenario)
        static_metrics = ()
        solo = _solo_mode(v.enum(d.get("solo", SoloMode.AUTO.value), "solo", SoloMode), metrics, keep)
        fingerprint = _sha(_canonical({"v": FORMAT_VERSION, "kind": kind.value, "base": base_doc,
                                       "options": base_options, "keep": keep.value,
                                       "record_rate_hz": rate, "solo": solo.value,
                                       "metrics": [_metric_json(m) for m in metrics]}))
        # each (parameter, value) alone first, so that an error names its place in the file
        checked: set[tuple[str, str]] = set()
        runs = []
        for i, run in enumerate(design):
            doc, options = copy.deepcopy(base_doc), dict(base_options)
            for pname, value, where in run:
                token = (pname, _canonical(value))
                if token not in checked:
                    alone, alone_options = copy.deepcopy(base_doc), dict(base_options)
                    _apply_dynamic(alone, alone_options, pname, value, where)
                    _check_scenario(alone, scenario_name, where, scenario_path)
                    checked.add(token)
                _apply_dynamic(doc, options, pname, value, where)
            scenario = _check_scenario(doc, scenario_name, f"run {i}", scenario_path)
            try:
                models = collector.collect(scenario)
            except InputError as exc:
                raise InputError(f"run {i}: {exc}") from None
            params = {pname: value for pname, value, _ in run}
            payload = DynamicRun(doc, scenario_name, options["duration_s"], options["wake_coupling"],
                                 models, solo)
            key = run_key(fingerprint, params, None if models is None else models.digest)
            runs.append(RunSpec(i, key, tuple(params.items()), payload))

    metric_names = (tuple((i, n) for i, n in enumerate(static_metrics)) if kind is SweepKind.STATIC
                     else tuple((i, c) for i, m in enumerate(metrics) for c in metric_columns(m)))
    columns = [*RESERVED_COLUMNS, *parameters]
    for i, mname in metric_names:
        if mname in columns:
            raise InputError(f"metrics[{i}].name: column {mname!r} is already used; "
                             "give each metric a distinct name")
        columns.append(mname)
    metric_names = tuple(n for _, n in metric_names)
    for pname in parameters:
        if pname in RESERVED_COLUMNS:
            raise InputError(f"{pname}: reserved column name")
    plots = _plots(d.get("plots"), parameters, metric_names)
    return SweepSpec(
        name=v.string(d.get("name", name), "name"),
        description=v.string(d.get("description", ""), "description"),
        kind=kind, scenario=d.get("scenario"), keep=keep, record_rate_hz=rate, batch=batch,
        parameters=parameters, metrics=metrics, static_metrics=static_metrics, plots=plots,
        runs=tuple(runs), fingerprint=fingerprint, source_text=source_text,
        source_path=source_path)


def _solo_mode(mode: SoloMode, metrics: tuple[MetricSpec, ...], keep: Keep) -> SoloMode:
    """The runs' ``RunOptions.solo``: "auto" flies the solo run (in turbulence) only for what reads it,
    a change-against-solo metric or a kept recording (``inspect`` reports against solo); it costs
    as much as the run."""
    if mode is SoloMode.AUTO and keep is not Keep.MCAP and not any(m.kind.against_solo for m in metrics):
        return SoloMode.CONSTANT
    return mode


def _metric_json(m: MetricSpec) -> dict[str, Any]:
    return {"name": m.name, "kind": m.kind.value, "aircraft": m.aircraft, "phase": m.phase,
            "after_s": m.after_s, "before_s": None if math.isinf(m.before_s) else m.before_s,
            "threshold_m": m.threshold_m, "column": None if m.column is None else m.column.name}


def bundled_sweeps() -> dict[str, Any]:
    """Name -> resource of every bundled sweep file."""
    return bundled("sweeps")


def load_sweep(name_or_path: str) -> SweepSpec:
    """Load a bundled sweep by name, or a sweep TOML file by path."""
    src = read_named_toml(name_or_path, "sweeps", "sweep")
    try:
        return parse_sweep(src.doc, name=src.stem, source_text=src.text, source_path=str(name_or_path),
                           sweep_dir=None if src.path is None else src.path.parent)
    except InputError as exc:
        raise InputError(f"{src.label}: {exc}") from None
