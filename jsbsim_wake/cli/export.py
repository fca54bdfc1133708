"""``jsbsim-wake export RUN.mcap --csv DIR | --parquet DIR``: one table per data topic."""

from __future__ import annotations

import argparse
import csv
import importlib.util
import json
from dataclasses import fields
from pathlib import Path

import numpy as np

from jsbsim_wake.errors import InputError
from jsbsim_wake.outputs import check_dir
from jsbsim_wake.metrics.solo import WindowStats
from jsbsim_wake.record.metrics import phase_tables, solo_text
from jsbsim_wake.record.reader import Run, load_run


def table_name(topic: str) -> str:
    """File stem of a topic's table: ``/aircraft/lead/state`` -> ``aircraft_lead_state``."""
    return topic.strip("/").replace("/", "_")


#: File stem of the per-phase table (change against solo, RMS position error, peak wake values).
PHASES_TABLE = "phases"


def phase_rows(run: Run) -> dict[str, list]:
    """The per-phase statistics of every aircraft (:func:`jsbsim_wake.record.metrics.phase_tables`)
    as columns: ``aircraft`` then the fields of :class:`~jsbsim_wake.metrics.solo.WindowStats`."""
    names = ["aircraft"] + [f.name for f in fields(WindowStats)]
    table: dict[str, list] = {n: [] for n in names}
    for aircraft, rows in phase_tables(run).items():
        for r in rows:
            table["aircraft"].append(aircraft)
            for n in names[1:]:
                table[n].append(getattr(r, n))
    return table


def _prepare(directory: Path) -> None:
    if directory.exists() and not directory.is_dir():
        raise InputError(f"{directory}: exists and is not a directory")
    try:
        directory.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError(f"{directory}: cannot create: {exc.strerror}") from None


def write_csv(run: Run, directory: Path) -> list[Path]:
    """One CSV per loaded topic plus ``metadata.json``; returns the files written."""
    _prepare(directory)
    written = []
    for topic, columns in run.columns.items():
        path = directory / f"{table_name(topic)}.csv"
        names = list(columns)
        with path.open("w", newline="") as stream:
            writer = csv.writer(stream)
            writer.writerow(names)
            rows = zip(*(columns[n].tolist() for n in names))
            writer.writerows(rows)
        written.append(path)
    path = directory / f"{PHASES_TABLE}.csv"
    table = phase_rows(run)
    with path.open("w", newline="") as stream:
        writer = csv.writer(stream)
        writer.writerow(list(table))
        writer.writerows(zip(*table.values()))
    written.append(path)
    written.append(_write_metadata(run, directory))
    return written


def write_parquet(run: Run, directory: Path) -> list[Path]:
    """One Parquet file per loaded topic plus ``metadata.json`` (needs pyarrow)."""
    if importlib.util.find_spec("pyarrow") is None:
        raise InputError("--parquet: pyarrow is not installed (pip install pyarrow), use --csv instead")
    import pyarrow as pa
    import pyarrow.parquet as pq

    _prepare(directory)
    written = []
    for topic, columns in run.columns.items():
        path = directory / f"{table_name(topic)}.parquet"
        pq.write_table(pa.table({n: _arrow_column(c) for n, c in columns.items()}), path)
        written.append(path)
    path = directory / f"{PHASES_TABLE}.parquet"
    pq.write_table(pa.table(phase_rows(run)), path)
    written.append(path)
    written.append(_write_metadata(run, directory))
    return written


def _arrow_column(values: np.ndarray) -> object:
    return values.tolist() if values.dtype == object else values


def _write_metadata(run: Run, directory: Path) -> Path:
    path = directory / "metadata.json"
    path.write_text(json.dumps({"complete": run.complete, "status": run.status, "counts": run.counts,
                                "solo_run": solo_text(run), "metadata": run.metadata}, indent=2) + "\n")
    return path


def run(args: argparse.Namespace) -> int:
    if args.csv is None and args.parquet is None:
        raise InputError("give --csv DIR and/or --parquet DIR")
    for option, directory in (("--parquet", args.parquet), ("--csv", args.csv)):
        if directory is not None:
            check_dir(directory, option)
    if args.parquet is not None and importlib.util.find_spec("pyarrow") is None:
        raise InputError("--parquet: pyarrow is not installed (pip install pyarrow), use --csv instead")
    loaded = load_run(args.file)
    written: list[Path] = []
    if args.parquet is not None:
        written += write_parquet(loaded, Path(args.parquet))
    if args.csv is not None:
        written += write_csv(loaded, Path(args.csv))
    for path in written:
        print(path)
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("export", help="export a recorded run as CSV or Parquet tables",
                       description="Write one table per data topic (state, wake, autopilot, events), "
                                   "phases (per aircraft and script phase: RMS position error, thrust "
                                   "and fuel-flow change against solo, peak wake values) and "
                                   "metadata.json.")
    p.add_argument("file", metavar="RUN.mcap")
    p.add_argument("--csv", metavar="DIR", help="write CSV files into DIR")
    p.add_argument("--parquet", metavar="DIR", help="write Parquet files into DIR (needs pyarrow)")
    p.set_defaults(func=run)
