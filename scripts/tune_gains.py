"""Find the gains of the bundled JSBSim models from their own responses and write the gain files.

    python scripts/tune_gains.py [MODEL ...] [--out DIR] [--check-only]

For each model (default: every one in ``jsbsim_wake.tuning.models.BUNDLED``)
and each of its configurations, approach (``<model>_approach.toml``: flaps and
gear out, also flown on departures) and cruise (``<model>.toml``, clean):

1. trim it through the project's own trim path and identify its roll, pitch,
   yaw, thrust and flight-path responses (:mod:`jsbsim_wake.tuning.identify`);
2. design every loop from them (:mod:`jsbsim_wake.tuning.design`);
3. measure the load-factor feed-forwards in a steady 25 deg banked turn flown
   with those loops, and design again with them;
4. check the result in closed loop (:mod:`jsbsim_wake.tuning.check`): heading,
   altitude and speed steps (level flight in the same configuration), and for
   the approach file a capture of the glide path from 150 m right and 30 m
   above and a departure climb-out from 100 m right;
5. write the file (``--out``, default the package's ``control/gains``) with
   the identified model and the checks' figures as its header.

``--check-only`` loads the shipped files and runs step 4 (no writing).
Deterministic: the same JSBSim gives the same files.  Run time about 20 s
per model on one core.
"""

from __future__ import annotations

import argparse
import math
import sys
from dataclasses import replace
from pathlib import Path

from jsbsim_wake.control.gains import gains_dir, load_gains
from jsbsim_wake.control.guidance_layout import GuidanceMode
from jsbsim_wake.tuning.check import leader_response, measure_turn_feedforwards, path_response
from jsbsim_wake.tuning.design import design
from jsbsim_wake.tuning.gainfile import write_gain_file
from jsbsim_wake.tuning.identify import Identification, identify
from jsbsim_wake.tuning.models import BUNDLED, ModelConditions
from jsbsim_wake.tuning.solo import FlightCondition
from jsbsim_wake.units import KT_PER_MPS

STEPS = (("heading", math.radians(30.0)), ("altitude", 30.0), ("speed", 5.0))


def _condition_words(c: FlightCondition) -> str:
    cfg = c.configuration
    words = (f"{c.model} at {c.airspeed_mps:.1f} m/s ({c.airspeed_mps * KT_PER_MPS:.0f} KTAS), "
             f"{c.height_m:.0f} m, flight path {math.degrees(c.flight_path_rad):+.0f} deg, flaps {cfg.flaps:.3g}, "
             f"gear {cfg.gear.value}")
    return words + (f", {cfg.mass_kg / 1000:.0f} t" if cfg.mass_kg else "")


def _identified(ident: Identification) -> list[str]:
    r, p, y, t = ident.roll, ident.pitch, ident.yaw, ident.thrust
    return [
        f"identified: mass {ident.mass_kg:.0f} kg, trim alpha {math.degrees(ident.trim_alpha_rad):.2f} deg, "
        f"throttle {ident.trim_throttle:.3f}, pitch trim {ident.pitch_trim:+.3f}",
        f"  roll  L_p {r.L_p_per_s:+.3f} 1/s, L_da {r.L_da_rad_s2:+.3f} rad/s^2 per unit aileron",
        f"  pitch M_q {p.M_q_per_s:+.3f} 1/s, M_alpha {p.M_alpha_per_s2:+.3f} 1/s^2, M_de {p.M_de_rad_s2:+.3f} "
        f"rad/s^2 per unit elevator, Z_alpha {p.Z_alpha_per_s:+.3f} 1/s",
        f"  yaw   N_r {y.N_r_per_s:+.3f} 1/s, N_beta {y.N_beta_per_s2:+.3f} 1/s^2, N_dr {y.N_dr_rad_s2:+.3f} "
        f"rad/s^2 per unit rudder",
        f"  thrust {t.accel_per_throttle_mps2:.3f} m/s^2 per unit throttle, time constant {t.spool_s:.2f} s, "
        f"X_u {t.speed_damping_per_s:+.4f} 1/s, {t.throttle_per_flight_path:.3f} throttle per rad of flight path"]


def _checks(gains, conditions: ModelConditions, approach: bool) -> list[str]:
    base = conditions.approach if approach else conditions.cruise
    level = replace(base, flight_path_rad=0.0)
    lines = [f"checked (level, {_condition_words(level)}):"]
    lines += ["  " + leader_response(level, gains, loop, step).line() for loop, step in STEPS]
    if gains.guidance is not None:
        if approach:
            lines.append("  " + path_response(conditions.approach, gains, GuidanceMode.LINE).line())
            lines.append(f"  departure ({_condition_words(conditions.departure)}):")
            lines.append("  " + path_response(conditions.departure, gains, GuidanceMode.CLIMB,
                                              offset_m=(100.0, 0.0)).line())
        else:
            lines.append("  " + path_response(level, gains, GuidanceMode.LINE, offset_m=(200.0, 30.0)).line())
    return lines


def tune(conditions: ModelConditions, approach: bool, out_dir: Path) -> list[str]:
    """Identify, design, measure the feed-forwards, check and write one file; returns its header lines."""
    c = conditions.approach if approach else conditions.cruise
    name = conditions.approach_gains if approach else conditions.model
    ident = identify(c)
    what = "approach configuration (also flown on departures)" if approach else "cruise, clean"
    description = (f"JSBSim stock {conditions.model}, {what}: {_condition_words(c)}. Found by "
                   "scripts/tune_gains.py from the model's identified responses (jsbsim_wake.tuning).")
    path = out_dir / f"{name}.toml"
    first = design(ident, conditions.limits, description)
    write_gain_file(path, first)
    level = replace(c, flight_path_rad=0.0)
    elevator_ff, throttle_ff = measure_turn_feedforwards(level, load_gains(path))
    final = design(ident, conditions.limits, description, elevator_ff, throttle_ff)
    write_gain_file(path, final)
    header = [f"{name}.toml: written by scripts/tune_gains.py (do not edit by hand; re-run it)",
              f"condition: {_condition_words(c)}", *_identified(ident),
              f"measured in a 25 deg level turn: {elevator_ff:.3f} elevator and {throttle_ff:.3f} throttle "
              "per unit load factor above 1",
              *_checks(load_gains(path), conditions, approach)]
    write_gain_file(path, final, "\n".join(header))
    return header


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("models", nargs="*", help=f"models (default: {', '.join(BUNDLED)})")
    ap.add_argument("--out", type=Path, default=gains_dir(), help="folder of the gain files")
    ap.add_argument("--check-only", action="store_true", help="check the shipped files, write nothing")
    args = ap.parse_args(argv)
    models = args.models or list(BUNDLED)
    for m in models:
        if m not in BUNDLED:
            print(f"tune_gains: no conditions for model {m!r} (known: {', '.join(BUNDLED)})", file=sys.stderr)
            return 2
    args.out.mkdir(parents=True, exist_ok=True)
    for m in models:
        conditions = BUNDLED[m]
        for approach in (True, False):
            if not approach and not conditions.tune_cruise and not args.check_only:
                continue
            name = conditions.approach_gains if approach else m
            if args.check_only:
                lines = [f"{name}:", *_checks(load_gains(name), conditions, approach)]
            else:
                lines = tune(conditions, approach, args.out)
            print("\n".join(lines), flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
