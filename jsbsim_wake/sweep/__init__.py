"""Parameter sweeps and Monte Carlo studies, in parallel on Dask.

* :func:`load_sweep` / :func:`parse_sweep` read a sweep file (:mod:`.spec`)
  and build and validate every run;
* :func:`run_sweep` runs the unfinished ones serially, on a LocalCluster of
  worker processes, or on an existing cluster (:mod:`.executor`), and writes
  one table (Parquet and CSV, one row per run) into the output directory.

Modules: :mod:`.params` (what can vary), :mod:`.metrics` (what is measured
per dynamic run), :mod:`.static` (coupling-core-only points of the paper's
tunnel), :mod:`.models` (the model folders that travel with the tasks),
:mod:`.tasks` (the worker side), :mod:`.cluster` and :mod:`.probe` (checks
of the scheduler and the workers before anything is sent), :mod:`.table`
(journal, tables), :mod:`.plot` (heat maps).
"""

from jsbsim_wake.sweep.executor import ExecOptions, SweepResult, run_sweep
from jsbsim_wake.sweep.spec import SweepKind, SweepSpec, bundled_sweeps, load_sweep, parse_sweep
from jsbsim_wake.sweep.table import read_table

__all__ = ["ExecOptions", "SweepKind", "SweepResult", "SweepSpec", "bundled_sweeps", "load_sweep",
           "parse_sweep", "read_table", "run_sweep"]
