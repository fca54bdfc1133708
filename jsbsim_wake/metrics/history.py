"""A full-rate history of the telemetry columns the run metrics need.

:class:`History` keeps, for every step and aircraft, a fixed set of
:class:`~jsbsim_wake.telemetry.AC` columns (plus any extra columns a
sweep asks for) in one preallocated array.  The per-step part is one compiled
copy (:func:`copy_columns`), kept apart so that it can move into a compiled
step loop as it is.  Everything else (norms, windows, the phase tables of
:mod:`jsbsim_wake.metrics.solo`) is computed once, at the end.

Memory: 8 bytes x columns x aircraft x steps; the default 20 columns of two
aircraft over 150 s at 120 Hz take 5.8 MB.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Iterable

import numpy as np
from numba import njit

from jsbsim_wake.compiled import entry_for
from jsbsim_wake.metrics.solo import Series
from jsbsim_wake.telemetry import AC

#: The columns every history holds.
BASE_COLUMNS: tuple[AC, ...] = (
    AC.T_S, AC.PHASE, AC.THRUST_N, AC.FUEL_FLOW_KG_S, AC.N_M, AC.E_M, AC.D_M,
    AC.REL_X_M, AC.REL_Y_M, AC.REL_Z_M, AC.CMD_X_M, AC.CMD_Y_M, AC.CMD_Z_M,
    AC.WIND_N_MPS, AC.WIND_E_MPS, AC.WIND_D_MPS, AC.P_EFF_RAD_S,
)


@njit(cache=True)
def copy_columns(rows, columns, out):
    """out[i, j] = rows[i, columns[j]]: rows (n_aircraft, len(AC)), out (n_aircraft, len(columns))."""
    for i in range(rows.shape[0]):
        for j in range(columns.shape[0]):
            out[i, j] = rows[i, columns[j]]


class History:
    """Per-step copies of selected telemetry columns, shape (steps, n_aircraft, n_columns)."""

    def __init__(self, n_aircraft: int, capacity_steps: int, extra_columns: Iterable[AC] = ()) -> None:
        cols = list(BASE_COLUMNS) + [AC(c) for c in extra_columns if AC(c) not in BASE_COLUMNS]
        self.columns: tuple[AC, ...] = tuple(dict.fromkeys(cols))
        self._index = {c: j for j, c in enumerate(self.columns)}
        self._columns = np.array([int(c) for c in self.columns], dtype=np.int64)
        self._data = np.full((max(1, int(capacity_steps)), n_aircraft, len(self.columns)), np.nan)
        self.n = 0
        self._copy = copy_columns        # the dispatcher, until prepare() gives the entry point

    def append(self, rows: np.ndarray) -> None:
        """Copy this step's telemetry rows ((n_aircraft, len(AC))); grows when full."""
        if self.n == self._data.shape[0]:
            self._data = np.concatenate((self._data, np.full_like(self._data, np.nan)))
        self._copy(rows, self._columns, self._data[self.n])
        self.n += 1

    def prepare(self, rows: np.ndarray) -> None:
        """Compile (or load) the copy kernel for these rows' type, copying nothing (before a loop);
        later appends call its entry point (:func:`~jsbsim_wake.compiled.entry_for`)."""
        self._copy = entry_for(copy_columns, rows, self._columns, self._data[0])

    @property
    def data(self) -> np.ndarray:
        """The filled part, (n, n_aircraft, n_columns)."""
        return self._data[: self.n]

    def column(self, i: int, column: AC) -> np.ndarray:
        """Aircraft i's values of ``column``, (n,)."""
        return self._data[: self.n, i, self._index[AC(column)]]

    def has(self, column: AC) -> bool:
        return AC(column) in self._index

    def vector(self, i: int, first: AC) -> np.ndarray:
        """Three consecutive columns starting at ``first``, (n, 3)."""
        return np.stack([self.column(i, AC(int(first) + k)) for k in range(3)], axis=-1)

    def series(self, i: int, solo: "History | None" = None) -> Series:
        """The metric columns of aircraft i (:class:`~jsbsim_wake.metrics.solo.Series`).

        solo: the history of the run's solo run (:mod:`jsbsim_wake.sim.solo`), whose
        thrust and fuel flow of aircraft i become the series' solo columns, step for
        step; None: no solo run (the constant reference applies).
        """
        err = self.vector(i, AC.REL_X_M) - self.vector(i, AC.CMD_X_M)
        out = Series(
            t_s=self.column(i, AC.T_S), phase=self.column(i, AC.PHASE),
            thrust_n=self.column(i, AC.THRUST_N), fuel_flow_kg_s=self.column(i, AC.FUEL_FLOW_KG_S),
            position_error_m=np.linalg.norm(err, axis=-1),
            wake_wind_mps=np.linalg.norm(self.vector(i, AC.WIND_N_MPS), axis=-1),
            p_eff_rad_s=self.column(i, AC.P_EFF_RAD_S))
        if solo is None:
            return out
        return out.with_solo(solo.column(i, AC.THRUST_N), solo.column(i, AC.FUEL_FLOW_KG_S))

    def min_separation_m(self) -> float:
        """Smallest c.m. distance of any two aircraft over the history, m (inf when none)."""
        best = math.inf
        for i, j in itertools.combinations(range(self._data.shape[1]), 2):
            d = np.linalg.norm(self.vector(i, AC.N_M) - self.vector(j, AC.N_M), axis=-1)
            d = d[np.isfinite(d)]
            if d.size:
                best = min(best, float(d.min()))
        return best
