"""Test-session set-up: a warm numba cache, keyed by the package's sources.

Numba's on-disk cache is keyed by the source file of each compiled function
only (its path, size and modification time), so a kernel that inlines an
edited function from another module could be served stale.  The tests
therefore compile into a cache directory named by a SHA-256 of every source
of the package (``jsbsim_wake/**/*.py``: relative paths and contents) and of
the numba and Python versions: any edit anywhere in the package gives a
fresh, empty cache, and a repeated run on the same sources loads the kernels
the last one compiled.  The directory,
``$XDG_CACHE_HOME/jsbsim-wake-tests/numba-<sha256>`` (``~/.cache`` when
``XDG_CACHE_HOME`` is unset), becomes ``NUMBA_CACHE_DIR`` before anything
imports numba, so the subprocesses the tests start share it.  A
``NUMBA_CACHE_DIR`` set by the caller is used as it is.  Cache directories
not used for a week are removed.

The cold-cache path (the first-run notices and the compile) has one test of
its own, on an empty directory: ``tests/test_startup.py``, marked slow.
"""

from __future__ import annotations

import hashlib
import importlib.metadata
import os
import shutil
import sys
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "jsbsim_wake"
#: a cache directory untouched for this long is removed at the start of a session
STALE_S = 7 * 24 * 3600.0


def sources_key(package: Path = PACKAGE) -> str:
    """SHA-256 (hex) of the package's sources and the numba and Python versions."""
    h = hashlib.sha256()
    h.update(f"numba {importlib.metadata.version('numba')}; python {sys.version}\0".encode())
    for path in sorted(package.rglob("*.py")):
        h.update(path.relative_to(package).as_posix().encode() + b"\0")
        h.update(path.read_bytes() + b"\0")
    return h.hexdigest()


def _cache_root() -> Path:
    return Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "jsbsim-wake-tests"


def _warm_cache_dir() -> Path:
    root = _cache_root()
    mine = root / f"numba-{sources_key()}"
    mine.mkdir(parents=True, exist_ok=True)
    os.utime(mine)                                   # in use: not stale
    now = time.time()
    for old in root.glob("numba-*"):
        try:
            if old != mine and now - old.stat().st_mtime > STALE_S:
                shutil.rmtree(old, ignore_errors=True)
        except FileNotFoundError:                    # another session removed it first
            pass
    return mine


if "NUMBA_CACHE_DIR" not in os.environ:
    os.environ["NUMBA_CACHE_DIR"] = str(_warm_cache_dir())

sys.path.insert(0, str(Path(__file__).resolve().parent))


# ---------------------------------------------------------------- the slow set
# The README's test command deselects the tests marked slow (``-m "not slow"``);
# .ci/run runs them after it, so CI runs every test.  Slow are the tests that
# take more than about 4 s each on a quiet 2-core machine (measured with
# ``--durations``): end-to-end runs beyond one per feature, the clusters, the
# statistics over many seeds and the long holds.  The quick set keeps one
# end-to-end check of each feature (a recorded run and inspect, Ctrl-C, a killed
# writer, bad input, a live client, a ground station, a sweep's bad input).
# Listed here by node id so that the split is in one place; a listed id that its
# file no longer has is an error (a rename must not drop it from CI's slow run).

#: whole files in the slow set: a module-scoped cluster, ground-station fixture, 20-seed statistics, PPO
SLOW_FILES: frozenset[str] = frozenset({
    "tests/test_turbulence_statistics.py",
    "tests/test_sweep_cluster.py",
    "tests/test_mavlink_gcs_live.py",
    "tests/test_mavlink_gcs_status.py",     # a live run behind its module fixture; MAVProxy stays quick
    "tests/test_rl_recipe.py",              # the recipe's 3072-step PPO smoke run
})

#: single tests (or parameter cases) in the slow set
SLOW_TESTS: frozenset[str] = frozenset({
    'tests/test_encounter_scenarios.py::test_cruise_crossing_passes_through_a_vortex_and_is_felt',
    'tests/test_bench_cli.py::test_bench_json_is_strict_and_the_path_mode_block_measures_its_error',
    'tests/test_bench_scaling.py::test_the_cli_reports_the_v_formation_beside_the_echelons',
    'tests/test_bench_scaling.py::test_the_v_formation_evaluates_exactly_the_generators_ahead',
    'tests/test_controller_errors.py::test_a_controller_returning_bad_controls_is_named_and_the_record_kept[returns_too_much_throttle-controls.throttle: must be in [0, 1], got 1.5]',
    'tests/test_controller_errors.py::test_a_controller_that_raises_mid_run_stops_cleanly_and_shows_its_traceback_with_verbose',
    'tests/test_controller_errors.py::test_a_factory_that_fails_is_bad_input_before_anything_flies[not_a_controller-the factory returned int, not a controller]',
    'tests/test_controller_errors.py::test_a_factory_that_fails_is_bad_input_before_anything_flies[raising_factory-the factory raised RuntimeError: no gains for receiver]',
    'tests/test_controller_errors.py::test_the_summary_and_inspect_say_which_aircraft_user_code_flew',
    'tests/test_encounter_montecarlo.py::test_median_severity_falls_with_separation_and_grows_as_the_edr_falls',
    'tests/test_live_clients.py::test_a_client_that_never_reads_is_dropped_and_the_server_ends_with_the_run',
    'tests/test_live_clients.py::test_both_subprotocols_and_none_named_are_served_and_another_is_refused',
    'tests/test_live_clients.py::test_quiet_still_shows_the_address_with_the_chosen_port',
    'tests/test_live_foxglove.py::test_a_live_path_mode_run_serves_the_vortices_as_recorded',
    'tests/test_mean_wind.py::test_a_20_mps_headwind_takes_20_mps_off_the_ground_speed[path-cli]',
    'tests/test_mean_wind.py::test_a_20_mps_headwind_takes_20_mps_off_the_ground_speed[straight-cli]',
    'tests/test_mean_wind.py::test_ground_velocity_is_air_velocity_plus_the_wind[path-jsbsim-cli]',
    'tests/test_mean_wind.py::test_ground_velocity_is_air_velocity_plus_the_wind[path-shared-cli]',
    'tests/test_mean_wind.py::test_ground_velocity_is_air_velocity_plus_the_wind[straight-jsbsim-cli]',
    'tests/test_mean_wind.py::test_ground_velocity_is_air_velocity_plus_the_wind[straight-shared-cli]',
    'tests/test_paper_tunnel.py::test_script_end_to_end',
    'tests/test_readers_robust.py::test_a_recording_merged_with_foreign_channels_reads_as_the_run',
    'tests/test_readers_robust.py::test_a_run_topic_with_foreign_messages_is_one_line_exit_2',
    'tests/test_readers_robust.py::test_a_run_with_no_steps_gives_an_empty_summary_and_tables',
    'tests/test_readers_robust.py::test_an_mcap_that_is_not_a_run_and_a_png_are_one_line_exit_2',
    'tests/test_record_cli.py::test_the_side_view_is_along_the_track_of_an_eastbound_run',
    'tests/test_rl_envs.py::test_gymnasium_env_checker_passes',
    'tests/test_rl_envs.py::test_gymnasium_make_with_no_import_of_ours',
    'tests/test_run_cli.py::test_a_users_own_aircraft_folder',
    'tests/test_run_cli.py::test_divergence_stops_cleanly_and_keeps_the_record',
    'tests/test_run_outputs.py::test_a_live_run_streams_every_aircraft_to_a_ground_station',
    'tests/test_session.py::test_controller_named_by_the_scenario_flies_from_the_cli_and_the_api',
    'tests/test_session.py::test_session_with_builtin_controls_equals_run_bit_for_bit[echelon]',
    'tests/test_solo_run.py::test_the_recorded_run_gives_the_summary_s_numbers_with_their_error_everywhere',
    'tests/test_startup.py::test_a_run_leaves_scipy_linalg_unimported',
    'tests/test_startup.py::test_cold_cache_check_sees_the_cached_kernels',
    'tests/test_startup.py::test_numba_kernels_run_without_importing_scipy_linalg',
    'tests/test_string_stability.py::test_a_held_out_chain_with_a_side_step_holds_with_the_default',
    'tests/test_string_stability.py::test_blend_chain_in_the_wake_holds_120_s',
    'tests/test_sweep_run.py::test_local_cluster_of_two_workers_gives_the_serial_table',
    'tests/test_sweep_run.py::test_sweep_survives_a_killed_worker',
    'tests/test_turbulence_loop.py::test_shared_run_on_the_command_line_records_the_field',
    'tests/test_wake_transport.py::test_out_of_ground_effect_descent_is_w0_and_the_spacing_constant[no_ground]',

    # over ~3.5 s each on the slower VM of stop 28 (bare refuelling lockstep 60.6 us/step against 24.8 in
    # issue 22's measurement); each feature keeps a quicker end-to-end check in the quick set
    'tests/test_bench_cli.py::test_bench_sweep_limit_times_the_first_runs_and_reports_the_ceiling',
    'tests/test_run_cli.py::test_missing_scenario_file_unwritable_out_and_bad_options',
    'tests/test_encounter_montecarlo.py::test_bundled_pairwise_design_and_bad_type',
    'tests/test_rl_conventions.py::test_sb3_subprocess_vector_env_from_a_script',
    'tests/test_rl_conventions.py::test_sb3_env_checker_and_make_vec_env',
    'tests/test_readers_robust.py::test_a_cut_off_recording_is_read_up_to_the_cut_or_refused_in_one_line[0.5]',
    'tests/test_readers_robust.py::test_a_cut_off_recording_is_read_up_to_the_cut_or_refused_in_one_line[0.999]',
    'tests/test_readers_robust.py::test_a_cut_off_recording_is_read_up_to_the_cut_or_refused_in_one_line[0.15]',
    'tests/test_run_outputs.py::test_sigkill_during_a_run_keeps_all_but_the_last_second',
    'tests/test_path_chord_kernel.py::test_approach_encounter_behind_a_heavy[modified_hvm-2nm]',
    'tests/test_path_chord_kernel.py::test_approach_encounter_behind_a_heavy[modified_hvm-3nm]',
    'tests/test_path_chord_kernel.py::test_refuelling_contact_in_the_racetrack_turn[modified_hvm-180s]',
    'tests/test_path_chord_kernel.py::test_receiver_crossing_the_wake_mirror_symmetric_and_signed[modified_hvm]',
    'tests/test_turbulence_models.py::test_spanwise_difference_spectrum_against_direct_quadrature[dryden]',
    'tests/test_solo_run.py::test_a_scenario_controller_is_made_again_for_the_solo_run_and_the_caller_s_aircraft_flies_built_in',
    'tests/test_solo_run.py::test_a_file_written_before_solo_runs_still_loads_with_the_constant_reference',
    'tests/test_mavlink_transport.py::test_slow_tcp_gcs_drops_whole_packets_and_stream_stays_framed',
    'tests/test_string_stability.py::test_blend_chain_side_step_does_not_grow_down_the_string',
    'tests/test_record_cli.py::test_corrupt_file_is_one_line_exit_2[not an mcap file at all]',
    'tests/test_record_cli.py::test_corrupt_file_is_one_line_exit_2[content2]',
    'tests/test_rl_tasks.py::test_the_contact_task_flies_a_new_shared_field_each_episode',
    'tests/test_mavlink_replay.py::test_recorded_sysids_with_an_override_and_signing',
    'tests/test_path_wake.py::test_half_line_integrals_against_a_fine_reference[modified_hvm]',
    'tests/test_path_wake.py::test_half_line_integrals_against_a_fine_reference[kurylowich]',
})


def _whole_files_collected(config) -> bool:
    """Whether the run collects whole files (no node id or -k selection): only then can ids be checked."""
    return not config.getoption("keyword") and not any("::" in str(a) for a in config.args)


@pytest.hookimpl(tryfirst=True)          # before the -m selection deselects by marker
def pytest_collection_modifyitems(config, items) -> None:
    seen_files, seen_ids = set(), set()
    for item in items:
        path = item.nodeid.split("::", 1)[0]
        seen_files.add(path)
        if path in SLOW_FILES or item.nodeid in SLOW_TESTS:
            item.add_marker(pytest.mark.slow)
            seen_ids.add(item.nodeid)
    stale = sorted(i for i in SLOW_TESTS if i.split("::", 1)[0] in seen_files and i not in seen_ids)
    if stale and _whole_files_collected(config):
        raise pytest.UsageError("tests/conftest.py SLOW_TESTS names tests that do not exist: " + ", ".join(stale))
