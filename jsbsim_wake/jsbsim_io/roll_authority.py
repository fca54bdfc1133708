"""Identify a model's roll damping and aileron power from JSBSim itself (the RCR's two derivatives).

:func:`identify_roll_authority` trims the model straight and level at a
:class:`FlightCondition` and measures JSBSim's aerodynamic rolling moment
``moments/l-aero-lbsft`` (about the c.g., body x) at perturbed inputs while
the trimmed state stays frozen.  What it returns is a
:class:`~jsbsim_wake.metrics.roll_control.RollAuthority` in SI (converted
here, at the boundary) with the checks of the method
(:class:`IdentificationChecks`).

The method (verified on jsbsim 1.3.3; ``tests/test_roll_authority.py``):

1. **Freeze the state.**  ``suspend_integration()`` sets the integration step
   to 0: ``run()`` then evaluates every model (FCS, aerodynamics) at the
   current state and integrates nothing (the simulation time and the state
   do not move).
2. **Let the FCS reach its steady output.**  With the trim status set
   (``set_trim_status(True)``, as JSBSim's own trim does), ``FGActuator``
   skips its lag and rate limit, so a surface sits where its command puts it
   within the same ``run()``.  FCS components with memory (a ``pid``'s
   derivative and integrator, filters) keep the step they were built with
   even when the integration is suspended, so every evaluation runs until the
   moment repeats (a second pass removes a PID's derivative kick; the F-16's
   integrator then creeps by ~1e-6 of the response per pass) and the largest
   remaining change is reported (``settle_residual_nm``).
3. **Aileron.**  ``fcs/aileron-cmd-norm``, the command chain every project
   controller writes, is stepped from the trim command by +/-h and +/-h/2
   (one-sided slopes towards each side; their ratio is the linearity check)
   and set to +1 and -1 for the full-command moments.  The FCS does what it
   does in flight: the 737's trim summer and surface scale clip to +/-0.35 rad;
   the c172p and A320 scale up and down differently (+15/-20 deg and
   +0.30/-0.40 rad), so their two sides differ; the F-16's roll channel is a
   rate command (PID on the command minus 0.318 p, plus the command, clipped
   to +/-1), whose static gain of 4 at p = 0 saturates the flaperons at a
   quarter of the stick, so its small-command slope is 4 times its full
   command moment.
4. **Roll rate.**  The aerodynamic roll rate is perturbed through the wake's
   own channel, ``wake/p-eff-rad_sec`` (the model is wake-aware: its rate
   terms read ``wake/p-aero-rad_sec = p_aero - p_eff``), by +/-dp and +/-dp/2
   with dp b/(2V) = ``rate_step_pb2v``: exactly the path by which the wake
   moves the rolling moment, and the FCS, which reads the true rate, does
   not see it.  That is the bare-airframe damping L_p of Eq. (1) of
   :mod:`jsbsim_wake.metrics.roll_control`.
5. **Cross-check by the initial condition.**  The trimmed attitude and
   angles are written into the IC and ``run_ic()`` re-initialises the FDM with
   ``ic/p-rad_sec`` = +/-dp: the rate now enters the kinematics, and the FCS
   sees it too.  On models whose FCS ignores p (the airliners, c172p) this
   equals step 4; on the F-16, whose roll channel feeds p back, it is the
   damping of the augmented aircraft (``l_p_initial_rate_nm_s_rad``).

The flaps (``fcs/flap-cmd-norm``) and gear are set before the trim; every
engine is started with ``propulsion/set-running = -1`` (the per-engine
switch leaves the c172p's piston engine stopped).  The FDM is a fresh one,
used for nothing else.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

from jsbsim_wake.errors import InputError, RunFault
from jsbsim_wake.jsbsim_io.loader import load_model
from jsbsim_wake.jsbsim_io.configuration import AircraftConfiguration, check_configuration, set_mass
from jsbsim_wake.jsbsim_io.properties import P, bind, read_si
from jsbsim_wake.jsbsim_io.quiet import captured_fds
from jsbsim_wake.metrics.roll_control import RollAuthority
from jsbsim_wake.units import NM_PER_LBFFT

#: Integration step of the identification FDM, s (it only matters to FCS components with memory).
DT_S = 1.0 / 120.0
#: Initial throttle before JSBSim's trim finds its own.
_THROTTLE0 = 0.6
#: Passes of one evaluation at most, and the change (as a rolling-moment coefficient) that counts as settled.
_MAX_PASSES = 20
_SETTLE_CL = 1e-9


@dataclass(frozen=True)
class FlightCondition:
    """Where the model is trimmed: straight and level, heading north, in still air.

    altitude_m: height above JSBSim's sea level (``ic/h-sl-ft``), m, -400 .. 20,000.
    airspeed_mps: true airspeed, m/s, > 0.
    flaps_norm: ``fcs/flap-cmd-norm``, 0 .. 1 (approach: airliners trim at 2000 ft only with 0.5).
    gear_down: gear down (``gear/gear-cmd-norm`` 1), else up.
    mass_kg: the aircraft's mass (its fuel scaled to it, :func:`~.configuration.set_mass`), kg; None: the model's.
    """

    altitude_m: float
    airspeed_mps: float
    flaps_norm: float = 0.0
    gear_down: bool = False
    mass_kg: float | None = None

    def __post_init__(self) -> None:
        checks = (("altitude_m", -400.0, 20000.0), ("airspeed_mps", 1e-9, 1000.0), ("flaps_norm", 0.0, 1.0))
        for name, low, high in checks:
            x = getattr(self, name)
            if isinstance(x, bool) or not isinstance(x, (int, float)) or not math.isfinite(x) or not low <= x <= high:
                raise InputError(f"flight condition {name}: must be a number in [{low:g}, {high:g}], got {x!r}")
        if not isinstance(self.gear_down, bool):
            raise InputError(f"flight condition gear_down: must be true or false, got {self.gear_down!r}")


@dataclass(frozen=True)
class IdentificationChecks:
    """How well the identification's assumptions held (module docstring), SI.

    trimmed_l_nm: L at the trim, N m (JSBSim's trim tolerance: near 0).
    settle_residual_nm: the largest change of L between the last two passes of any evaluation.
    restore_l_nm: L after all perturbations, back at the trim command (equals trimmed_l_nm
        when the evaluations left no trace).
    linearity_da_right, linearity_da_left: |slope(h) / slope(h/2) - 1| of each aileron side.
    linearity_p: |L_p(dp) / L_p(dp/2) - 1|.
    symmetry_p: |(L(+dp) - L0) + (L(-dp) - L0)| / |L(+dp) - L0| (0 for an odd response).
    aileron_step, roll_rate_step_rad_s: the perturbations h (normalised) and dp (rad/s).
    l_p_initial_rate_nm_s_rad: dL/dp from ``run_ic`` with ``ic/p-rad_sec`` (FCS in the loop).
    """

    trimmed_l_nm: float
    settle_residual_nm: float
    restore_l_nm: float
    linearity_da_right: float
    linearity_da_left: float
    linearity_p: float
    symmetry_p: float
    aileron_step: float
    roll_rate_step_rad_s: float
    l_p_initial_rate_nm_s_rad: float


@dataclass(frozen=True)
class RollIdentification:
    """The identified derivatives and the checks of the method."""

    authority: RollAuthority
    checks: IdentificationChecks


_READS = (P.L_AERO_LBFFT, P.QBAR_PSF, P.VTAS_FPS, P.MACH, P.B_OVER_2V_S, P.SPAN_FT, P.AREA_FT2,
          P.AILERON_CMD, P.ALPHA_RAD, P.BETA_RAD, P.PHI_RAD, P.THETA_RAD, P.PSI_RAD, P.SIM_TIME_S,
          P.LEFT_AILERON_POS_RAD, P.TRIM_COMPLETED, P.WAKE_P_EFF_RAD_S)


class _Probe:
    """The frozen, trimmed FDM and its evaluations of L (lbf ft inside, JSBSim's unit)."""

    def __init__(self, fdm, settle_lbfft: float) -> None:
        self.fdm = fdm
        self.nodes = bind(fdm, _READS)
        self._l = self.nodes[P.L_AERO_LBFFT]
        self._settle = settle_lbfft
        self.residual_lbfft = 0.0

    def l_lbfft(self, aileron_cmd: float, p_eff_rad_s: float = 0.0) -> float:
        """L at the frozen state with these inputs, run until it repeats."""
        fdm = self.fdm
        fdm[P.AILERON_CMD.name] = aileron_cmd
        fdm[P.WAKE_P_EFF_RAD_S.name] = p_eff_rad_s
        return self.settle()

    def settle(self) -> float:
        fdm, node = self.fdm, self._l
        fdm.run()
        last = node.get_double_value()
        change = math.inf
        for _ in range(_MAX_PASSES):
            fdm.run()
            value = node.get_double_value()
            change, last = abs(value - last), value
            if change <= self._settle:
                break
        self.residual_lbfft = max(self.residual_lbfft, change)
        return last


def trimmed_fdm(model: str, condition: FlightCondition, *, user_dir: Path | None = None, verbose: bool = False):
    """A fresh wake-aware FDM of ``model`` trimmed at ``condition`` (module docstring); RunFault if the trim fails."""
    loaded = load_model(model, user_dir=user_dir, wake_aware=True, verbose=verbose, dt_s=DT_S)
    fdm = loaded.fdm
    if loaded.wake is None or not fdm.get_property_manager().hasNode(P.WAKE_P_EFF_RAD_S.name):
        raise InputError(f"aircraft {model!r}: not wake-aware, its roll damping cannot be probed")
    if condition.mass_kg is not None:
        check_configuration(fdm, model, AircraftConfiguration(condition.flaps_norm, mass_kg=condition.mass_kg))
        set_mass(fdm, condition.mass_kg)
    fdm[P.IC_ALT_SL_FT.name] = P.IC_ALT_SL_FT.from_si(condition.altitude_m)
    fdm[P.IC_VTAS_FPS.name] = P.IC_VTAS_FPS.from_si(condition.airspeed_mps)
    fdm[P.IC_PSI_RAD.name] = 0.0
    pm = fdm.get_property_manager()
    with captured_fds(verbose):
        fdm.run_ic()
        i = 0
        while pm.hasNode(P.THROTTLE_CMD.at(i).name):
            fdm[P.THROTTLE_CMD.at(i).name] = _THROTTLE0
            if pm.hasNode(P.MIXTURE_CMD.at(i).name):
                fdm[P.MIXTURE_CMD.at(i).name] = 1.0
            i += 1
        if pm.hasNode(P.MAGNETO_CMD.name):
            fdm[P.MAGNETO_CMD.name] = 3
        fdm[P.ALL_ENGINES_SET_RUNNING.name] = -1
        if pm.hasNode(P.GEAR_CMD.name):
            fdm[P.GEAR_CMD.name] = 1.0 if condition.gear_down else 0.0
        if pm.hasNode(P.FLAP_CMD.name):
            fdm[P.FLAP_CMD.name] = condition.flaps_norm
        elif condition.flaps_norm != 0.0:
            raise InputError(f"aircraft {model!r}: has no {P.FLAP_CMD.name}, cannot fly flaps {condition.flaps_norm:g}")
        fdm.run()
        try:
            fdm[P.DO_SIMPLE_TRIM.name] = 1
            ok = fdm[P.TRIM_COMPLETED.name] == 1
        except RuntimeError:
            ok = False
    if not ok:
        raise RunFault(f"trim failed for {model!r} at {condition.airspeed_mps:.1f} m/s, {condition.altitude_m:.0f} m, "
                       f"flaps {condition.flaps_norm:g}, gear {'down' if condition.gear_down else 'up'}", 0.0)
    return fdm


def _slope(l_step: float, l_half: float, l0: float, h: float) -> tuple[float, float]:
    """(slope over h, |slope(h)/slope(h/2) - 1|) of a one-sided step."""
    s_full, s_half = (l_step - l0) / h, (l_half - l0) / (h / 2.0)
    return s_full, (abs(s_full / s_half - 1.0) if s_half != 0.0 else math.inf)


def identify_roll_authority(model: str, condition: FlightCondition, *, user_dir: Path | None = None,
                            aileron_step: float = 0.02, rate_step_pb2v: float = 0.002,
                            verbose: bool = False) -> RollIdentification:
    """Trim ``model`` at ``condition`` and measure L_da, L_max and L_p (module docstring).

    aileron_step: h, the normalised aileron step (its half is the linearity probe).
    rate_step_pb2v: dp b/(2V), the non-dimensional roll-rate step.
    Raises InputError for a bad argument or model, RunFault when the trim fails.
    """
    for name, value, high in (("aileron_step", aileron_step, 0.2), ("rate_step_pb2v", rate_step_pb2v, 0.05)):
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not 0.0 < value <= high:
            raise InputError(f"{name}: must be a number in (0, {high:g}], got {value!r}")
    fdm = trimmed_fdm(model, condition, user_dir=user_dir, verbose=verbose)
    nodes = bind(fdm, _READS)

    def si(prop):
        return read_si(nodes, prop)

    qbar_pa, span_m, area_m2 = si(P.QBAR_PSF), si(P.SPAN_FT), si(P.AREA_FT2)
    qsb_lbfft = fdm[P.QBAR_PSF.name] * fdm[P.AREA_FT2.name] * fdm[P.SPAN_FT.name]
    probe = _Probe(fdm, _SETTLE_CL * qsb_lbfft)
    trim_cmd = fdm[P.AILERON_CMD.name]
    trimmed_l = fdm[P.L_AERO_LBFFT.name]
    time_before = fdm[P.SIM_TIME_S.name]
    left_aileron = nodes[P.LEFT_AILERON_POS_RAD]

    fdm.set_trim_status(True)
    fdm.suspend_integration()
    try:
        l0 = probe.l_lbfft(trim_cmd)
        h = aileron_step
        right, lin_right = _slope(probe.l_lbfft(trim_cmd + h), probe.l_lbfft(trim_cmd + h / 2), l0, h)
        left, lin_left = _slope(probe.l_lbfft(trim_cmd - h), probe.l_lbfft(trim_cmd - h / 2), l0, -h)
        l_full_right = probe.l_lbfft(1.0) - l0
        surface_right = left_aileron.get_double_value() if left_aileron is not None else math.nan
        l_full_left = probe.l_lbfft(-1.0) - l0
        surface_left = left_aileron.get_double_value() if left_aileron is not None else math.nan
        dp = rate_step_pb2v / fdm[P.B_OVER_2V_S.name]
        # the aerodynamics sees p_aero - p_eff: p_eff = -dp is an aerodynamic roll rate of +dp
        up, down = probe.l_lbfft(trim_cmd, -dp), probe.l_lbfft(trim_cmd, dp)
        up_half, down_half = probe.l_lbfft(trim_cmd, -dp / 2), probe.l_lbfft(trim_cmd, dp / 2)
        l_p = (up - down) / (2.0 * dp)
        l_p_half = (up_half - down_half) / dp
        restore = probe.l_lbfft(trim_cmd)
        if fdm[P.SIM_TIME_S.name] != time_before:
            raise RunFault(f"identification of {model!r}: the state moved while frozen", 0.0)
        l_p_ic = _initial_rate_damping(fdm, probe, trim_cmd, dp)
    finally:
        fdm.set_trim_status(False)
        fdm.resume_integration()

    authority = RollAuthority(
        model=model, altitude_m=condition.altitude_m, airspeed_mps=si(P.VTAS_FPS), flaps_norm=condition.flaps_norm,
        gear_down=condition.gear_down, dynamic_pressure_pa=qbar_pa, mach=si(P.MACH), span_m=span_m,
        area_m2=area_m2, trim_aileron_cmd=trim_cmd,
        l_da_right_nm=right * NM_PER_LBFFT, l_da_left_nm=left * NM_PER_LBFFT,
        l_max_right_nm=l_full_right * NM_PER_LBFFT, l_max_left_nm=l_full_left * NM_PER_LBFFT,
        l_p_nm_s_rad=l_p * NM_PER_LBFFT, aileron_right_rad=surface_right, aileron_left_rad=surface_left)
    checks = IdentificationChecks(
        trimmed_l_nm=trimmed_l * NM_PER_LBFFT, settle_residual_nm=probe.residual_lbfft * NM_PER_LBFFT,
        restore_l_nm=restore * NM_PER_LBFFT, linearity_da_right=lin_right, linearity_da_left=lin_left,
        linearity_p=abs(l_p / l_p_half - 1.0),
        symmetry_p=abs((up - l0) + (down - l0)) / abs(up - l0),
        aileron_step=h, roll_rate_step_rad_s=dp, l_p_initial_rate_nm_s_rad=l_p_ic * NM_PER_LBFFT)
    return RollIdentification(authority, checks)


def _initial_rate_damping(fdm, probe: _Probe, trim_cmd: float, dp: float) -> float:
    """dL/dp (lbf ft s/rad) with the rate in the kinematics: ``run_ic`` from the trimmed state with ic/p = +/-dp."""
    state = {P.IC_ALPHA_RAD: fdm[P.ALPHA_RAD.name], P.IC_BETA_RAD: fdm[P.BETA_RAD.name],
             P.IC_THETA_RAD: fdm[P.THETA_RAD.name], P.IC_PHI_RAD: fdm[P.PHI_RAD.name],
             P.IC_PSI_RAD: fdm[P.PSI_RAD.name]}
    fdm[P.AILERON_CMD.name] = trim_cmd
    fdm[P.WAKE_P_EFF_RAD_S.name] = 0.0
    moments = []
    for p in (dp, -dp):
        for prop, value in state.items():
            fdm[prop.name] = value
        fdm[P.IC_P_RAD_S.name] = p
        fdm.run_ic()
        fdm.set_trim_status(True)
        fdm.suspend_integration()
        moments.append(probe.settle())
    fdm[P.IC_P_RAD_S.name] = 0.0
    return (moments[0] - moments[1]) / (2.0 * dp)


def condition_from_trim(trim, *, flaps_norm: float = 0.0, gear_down: bool = False,
                        mass_kg: float | None = None) -> FlightCondition:
    """The :class:`FlightCondition` of a run's trim point (:class:`~jsbsim_wake.control.signals.TrimPoint`:
    its height above JSBSim's sea level and true airspeed), with the flaps, gear and mass it flew."""
    return FlightCondition(float(trim.alt_m), float(trim.airspeed_mps), flaps_norm, gear_down, mass_kg)


__all__ = ["FlightCondition", "IdentificationChecks", "RollIdentification", "condition_from_trim",
           "identify_roll_authority", "trimmed_fdm"]
