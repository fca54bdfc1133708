"""One aircraft of a co-simulation: its FDM, its checked property nodes, its I/O.

The hot path never looks a property up by name: :attr:`Vehicle.getters` and
:attr:`Vehicle.setters` are the cached nodes' bound methods, laid out by
:mod:`~jsbsim_wake.sim.io_layout`, and the co-simulation calls them all in
one flat loop per step.
"""

from __future__ import annotations

from dataclasses import dataclass

from jsbsim_wake.errors import ModelError
from jsbsim_wake.jsbsim_io.loader import LoadedModel
from jsbsim_wake.jsbsim_io.properties import P, Prop, bind
from jsbsim_wake.physics.geometry import Geometry
from jsbsim_wake.sim.io_layout import DIRECT_READS, READ
from jsbsim_wake.units import M_PER_FT


@dataclass
class Vehicle:
    """A loaded, bound aircraft.  ``n_engines`` from the model's propulsion."""

    name: str
    model: LoadedModel
    geometry: Geometry | None = None   #: set once the model is initialised (needs its c.g.)

    def __post_init__(self) -> None:
        fdm = self.model.fdm
        pm = fdm.get_property_manager()
        self.n_engines = 0
        while pm.hasNode(f"propulsion/engine[{self.n_engines}]/thrust-lbs"):
            self.n_engines += 1
        props = list(DIRECT_READS.values()) + list(self.wake_props()) + [P.ALT_AGL_FT]
        props += [P.SPAN_FT, P.CHORD_FT, P.AERO_RP_X_IN, P.AERO_RP_Z_IN, P.CG_X_IN, P.CG_Z_IN]
        props += [P.THROTTLE_CMD.at(i) for i in range(self.n_engines)]
        props += [P.THRUST_LBF.at(i) for i in range(self.n_engines)]
        props += [P.FUEL_FLOW_LB_S.at(i) for i in range(self.n_engines)]
        nodes = bind(fdm, props)
        self._throttle = [nodes[P.THROTTLE_CMD.at(i)] for i in range(self.n_engines)]
        fuel = [nodes[P.FUEL_FLOW_LB_S.at(i)] for i in range(self.n_engines)]
        self._has_fuel = all(node is not None for node in fuel) and self.n_engines > 0
        # one flat list of getters: the READ columns up to the throttle, then
        # throttle[0], every engine's thrust, every engine's fuel flow
        self._getters = [nodes[p].get_double_value for p in DIRECT_READS.values()]
        self._getters += [self._throttle[0].get_double_value] if self._throttle else []
        self._getters += [nodes[P.THRUST_LBF.at(i)].get_double_value for i in range(self.n_engines)]
        if self._has_fuel:
            self._getters += [node.get_double_value for node in fuel]
        assert len(DIRECT_READS) == READ.THROTTLE
        w = [nodes[p] for p in self.wake_props()]
        self._gust_set = [n.set_double_value for n in w[:3]]
        self._rate_set = [n.set_double_value for n in w[3:]]
        self._fdm_run = fdm.run
        self._controls = [nodes[P.AILERON_CMD], nodes[P.ELEVATOR_CMD], nodes[P.RUDDER_CMD]]
        self._agl = nodes[P.ALT_AGL_FT].get_double_value
        #: the flat write list (:mod:`~jsbsim_wake.sim.io_layout`): aileron, elevator, rudder,
        #: every engine's throttle, gust N, E, D (ft/s), wake p, q, r (rad/s)
        self.setters = ([n.set_double_value for n in self._controls]
                        + [n.set_double_value for n in self._throttle] + self._gust_set + self._rate_set)

    @property
    def getters(self) -> list:
        """The flat read list (:mod:`~jsbsim_wake.sim.io_layout`)."""
        return list(self._getters)

    @property
    def has_fuel(self) -> bool:
        """Whether every engine has a fuel-flow property."""
        return self._has_fuel

    @staticmethod
    def wake_props() -> tuple[Prop, ...]:
        from dataclasses import replace
        rates = tuple(replace(p, required=True) for p in
                      (P.WAKE_P_EFF_RAD_S, P.WAKE_Q_EFF_RAD_S, P.WAKE_R_EFF_RAD_S))
        return (P.GUST_NORTH_FPS, P.GUST_EAST_FPS, P.GUST_DOWN_FPS) + rates

    @property
    def fdm(self):
        return self.model.fdm

    def agl_m(self) -> float:
        """Height above the terrain, m."""
        return self._agl() * M_PER_FT

    @property
    def wake_setters(self) -> list:
        """Setters of the gust channel (N, E, D in ft/s) then the wake rates (p, q, r in rad/s)."""
        return self._gust_set + self._rate_set

    def run(self) -> bool:
        return self._fdm_run()


def geometry_from_metrics(fdm, **overrides: float) -> Geometry:
    """Coupling geometry with defaults from the model's ``metrics/*`` and mass balance.

    Span and chord from the metrics; the aerodynamic-centre offset from the
    aerodynamic reference point against the c.g. (structural frame: x aft,
    z up; call after ``run_ic``, when the c.g. is known); body lines default to
    a fuselage of 1.2 spans split 1/4 aft and 3/4 ahead of the c.m. (the
    paper's split) and a half-height of a twentieth of the span.  Every field
    may be overridden (SI, radians).
    """
    span_m = P.SPAN_FT.to_si(fdm[P.SPAN_FT.name])
    chord_m = P.CHORD_FT.to_si(fdm[P.CHORD_FT.name])  # (set-up only: the hot loop uses nodes)
    if not (span_m > 0 and chord_m > 0):
        raise ModelError(f"aircraft {fdm.get_model_name()!r}: metrics give span {span_m} m, chord {chord_m} m")
    length = 1.2 * span_m
    base = dict(span_m=span_m, mean_chord_m=chord_m, body_aft_m=0.25 * length,
                body_fwd_m=0.75 * length, body_half_height_m=0.05 * span_m,
                x_ac_m=P.CG_X_IN.to_si(fdm[P.CG_X_IN.name] - fdm[P.AERO_RP_X_IN.name]),
                z_ac_m=P.CG_Z_IN.to_si(fdm[P.CG_Z_IN.name] - fdm[P.AERO_RP_Z_IN.name]))
    base.update(overrides)
    return Geometry(**base)
