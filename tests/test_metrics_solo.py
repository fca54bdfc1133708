"""The per-phase statistics and the full-rate history, on known answers."""

from __future__ import annotations

import math

import numpy as np
import pytest

from jsbsim_wake.metrics.history import History
from jsbsim_wake.metrics.solo import (WHOLE_RUN, Series, SoloReference, change_pct, format_table,
                                      phase_table, window_stats)
from jsbsim_wake.telemetry import AC

DT = 0.5


def _series() -> Series:
    t = np.arange(8) * DT
    return Series(t_s=t, phase=np.array([0, 0, 0, 1, 1, 1, 1, 2], float),
                  thrust_n=np.array([10, 10, 10, 9, 9, 9, 9, 11], float),
                  fuel_flow_kg_s=np.array([1, 1, 1, 0.5, 0.5, 0.5, np.nan, 1], float),
                  position_error_m=np.array([3, 4, 0, 1, 1, 1, 1, 0], float),
                  wake_wind_mps=np.array([0, 1, 2, 3, 2, 1, 0, 5], float),
                  p_eff_rad_s=np.array([0, -1, 0.5, -3, 2, 0, 0, 0], float))


def test_change_pct() -> None:
    assert change_pct(90.0, 100.0) == pytest.approx(-10.0)
    assert math.isnan(change_pct(1.0, 0.0)) and math.isnan(change_pct(math.nan, 1.0))


def test_phase_table_known_answers() -> None:
    solo = SoloReference(thrust_n=10.0, fuel_flow_kg_s=1.0)
    rows = phase_table(_series(), solo, ("hold", "move", "end"), DT)
    assert [r.label for r in rows] == ["hold", "move", "end"]
    hold, move, end = rows
    assert hold.position_rms_m == pytest.approx(math.sqrt((9 + 16 + 0) / 3))
    assert hold.thrust_change_pct == pytest.approx(0.0) and hold.duration_s == pytest.approx(1.5)
    assert move.thrust_change_pct == pytest.approx(-10.0)
    assert move.fuel_flow_change_pct == pytest.approx(-50.0)        # the NaN sample is left out
    assert move.peak_wind_mps == 3.0 and move.peak_p_eff_rad_s == 3.0 and move.start_s == 1.5
    assert end.thrust_change_pct == pytest.approx(10.0) and end.samples == 1


def test_leader_is_one_whole_run_window_and_no_reference_gives_nan() -> None:
    s = _series()
    leader = Series(**{**vars(s), "phase": np.full(8, -1.0)})
    (row,) = phase_table(leader, None, (), DT)
    assert row.label == WHOLE_RUN and row.samples == 8 and math.isnan(row.thrust_change_pct)
    mask = np.zeros(8, bool)
    empty = window_stats(s, mask, SoloReference(10.0), DT)
    assert empty.samples == 0 and math.isnan(empty.thrust_mean_n) and math.isnan(empty.start_s)
    lines = format_table({"lead": (row,)})
    assert lines[1].split()[:3] == ["lead", "(whole", "run)"] and lines[1].count(" - ") >= 2


def test_solo_reference_metadata_round_trip() -> None:
    ref = SoloReference(123.0, math.nan)
    assert ref.as_dict() == {"thrust_n": 123.0}
    assert SoloReference.from_dict(ref.as_dict()).thrust_n == 123.0
    assert SoloReference.from_dict({}) is None


def test_history_copies_columns_and_grows() -> None:
    h = History(2, capacity_steps=2, extra_columns=(AC.PHI_RAD, AC.THRUST_N))
    assert h.columns.count(AC.THRUST_N) == 1 and AC.PHI_RAD in h.columns
    rows = np.zeros((2, len(AC)))
    for k in range(5):
        rows[:, AC.T_S] = k * DT
        rows[0, AC.N_M:AC.D_M + 1] = (k, 0.0, 0.0)
        rows[1, AC.N_M:AC.D_M + 1] = (k + 3.0, 4.0, 0.0)           # 5 m apart
        rows[1, AC.REL_X_M:AC.REL_Z_M + 1] = (1.0, 2.0, 2.0)
        rows[1, AC.CMD_X_M:AC.CMD_Z_M + 1] = 0.0
        rows[1, AC.WIND_N_MPS:AC.WIND_D_MPS + 1] = (0.0, 3.0, -4.0)
        rows[:, AC.PHI_RAD] = 0.1 * k
        h.append(rows)
    assert h.n == 5 and h.data.shape == (5, 2, len(h.columns))
    assert np.allclose(h.column(1, AC.PHI_RAD), 0.1 * np.arange(5))
    s = h.series(1)
    assert np.allclose(s.position_error_m, 3.0) and np.allclose(s.wake_wind_mps, 5.0)
    assert h.min_separation_m() == pytest.approx(5.0)
