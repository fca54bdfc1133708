"""Turbulence intensities and scale lengths per MIL-F-8785C / MIL-HDBK-1797.

The same inputs and the same altitude logic as JSBSim's own MIL-spec models
(``FGWinds::Turbulence``, ``ttMilspec``/``ttTustin``), so that a scenario
switched from JSBSim's per-aircraft turbulence to the shared field keeps its
intensities:

* **severity** is JSBSim's ``probability_of_exceedence_index`` 1..7, the row
  of MIL-F-8785C Fig. 7 (high-altitude sigma against altitude);  0 disables
  the turbulence in JSBSim and is refused here;
* **the 20 ft wind** W20 sets the low-altitude intensity;
* **the height** is the one JSBSim passes (``in.AltitudeASL``), clipped at
  10 ft.

Heights h in ft, intensities in ft/s in the formulas below; the functions
take and return SI.

Low altitude, h <= 1000 ft (MIL-F-8785C Sec. 3.7.2.3, Figs. 10-11)::

    L_w = h,   L_u = L_v = h / (0.177 + 0.000823 h)^1.2
    sigma_w = 0.1 W20,   sigma_u = sigma_v = sigma_w / (0.177 + 0.000823 h)^0.4

Medium altitude, 1000 < h <= 2000 ft: linear in h between the low-altitude
values at 1000 ft and the high-altitude ones (JSBSim's interpolation, which
takes the Fig. 7 sigma at h itself)::

    L = 1000 + (h - 1000)/1000 (L_high - 1000)
    sigma = 0.1 W20 + (h - 1000)/1000 (sigma_POE(h) - 0.1 W20)

High altitude, h > 2000 ft (Sec. 3.7.2.1): isotropic, sigma = sigma_POE(h)
from Fig. 7 (linear interpolation, clamped at the table's ends as JSBSim's
FGTable does), L_high = 1750 ft for the Dryden form and 2500 ft for the von
Karman form.  JSBSim's models are Dryden filters and use 1750 ft; the von
Karman value is MIL-F-8785C's own.

Scale-length convention: MIL-F-8785C writes L_u = L_v (= L_w above 2000 ft)
and puts L_v/pi in the transverse spectrum; MIL-HDBK-1797 writes
L_u = 2 L_v = 2 L_w and 2 L_v/pi.  Both describe the same spectra.  This
package uses the MIL-F-8785C convention throughout: L is the *longitudinal*
integral scale, the one that enters the isotropic tensor
(:mod:`~jsbsim_wake.physics.turbulence.spectra`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import Enum

import numpy as np

from jsbsim_wake.errors import InputError
from jsbsim_wake.units import M_PER_FT


class Spectrum(str, Enum):
    """Spectral form of the shared field."""

    VON_KARMAN = "von_karman"   #: MIL-F-8785C Table IV / MIL-HDBK-1797, the default
    DRYDEN = "dryden"           #: MIL-F-8785C Table V, the form of JSBSim's own filters


#: Altitudes of MIL-F-8785C Fig. 7 (ft), as tabulated in JSBSim's FGWinds.
POE_ALTITUDES_FT = np.array([500.0, 1750.0, 3750.0, 7500.0, 15000.0, 25000.0, 35000.0,
                             45000.0, 55000.0, 65000.0, 75000.0, 80000.0])
#: sigma (ft/s) per severity 1..7 (rows) and altitude (columns), MIL-F-8785C Fig. 7.
POE_SIGMA_FPS = np.array([
    [3.2, 2.2, 1.5, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [4.2, 3.6, 3.3, 1.6, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [6.6, 6.9, 7.4, 6.7, 4.6, 2.7, 0.4, 0.0, 0.0, 0.0, 0.0, 0.0],
    [8.6, 9.6, 10.6, 10.1, 8.0, 6.6, 5.0, 4.2, 2.7, 0.0, 0.0, 0.0],
    [11.8, 13.0, 16.0, 15.1, 11.6, 9.7, 8.1, 8.2, 7.9, 4.9, 3.2, 2.1],
    [15.6, 17.6, 23.0, 23.6, 22.1, 20.0, 16.0, 15.1, 12.1, 7.9, 6.2, 5.1],
    [18.7, 21.5, 28.4, 30.2, 30.7, 31.0, 25.2, 23.1, 17.5, 10.7, 8.4, 7.2],
])
#: Probability of exceedance of each severity row (MIL-F-8785C Fig. 7).
POE_PROBABILITY = (2e-1, 1e-1, 2e-2, 1e-3, 1e-4, 1e-5, 1e-6)

HIGH_ALTITUDE_SCALE_FT = {Spectrum.DRYDEN: 1750.0, Spectrum.VON_KARMAN: 2500.0}


@dataclass(frozen=True)
class TurbulenceIntensity:
    """Intensities and longitudinal integral scales of the three components.

    sigma_mps: (3,) standard deviations of the north, east and down components,
               m/s (horizontal components share sigma_u = sigma_v).
    length_m:  (3,) scale lengths L_u, L_v, L_w (MIL-F-8785C convention), m.
    """

    sigma_mps: tuple[float, float, float]
    length_m: tuple[float, float, float]

    @property
    def isotropic(self) -> bool:
        return (len(set(self.sigma_mps)) == 1) and (len(set(self.length_m)) == 1)


def poe_sigma_fps(severity: int, altitude_ft: float) -> float:
    """sigma from MIL-F-8785C Fig. 7, ft/s: linear in altitude, clamped at the ends."""
    if severity not in range(1, 8):
        raise InputError(f"turbulence_severity: must be 1..7 for the shared field, got {severity!r}")
    return float(np.interp(altitude_ft, POE_ALTITUDES_FT, POE_SIGMA_FPS[severity - 1]))


def milspec_intensity(altitude_m: float, severity: int, wind_20ft_mps: float,
                      spectrum: Spectrum = Spectrum.VON_KARMAN) -> TurbulenceIntensity:
    """Intensities and scale lengths at ``altitude_m`` (see the module docstring).

    altitude_m: the height of the lookup, m (JSBSim uses the altitude above
    sea level; clipped at 10 ft); severity 1..7; wind_20ft_mps >= 0.
    """
    if not math.isfinite(altitude_m):
        raise InputError(f"altitude_m: must be finite, got {altitude_m!r}")
    if not math.isfinite(wind_20ft_mps) or wind_20ft_mps < 0.0:
        raise InputError(f"turbulence_wind_20ft_mps: must be a finite number >= 0, got {wind_20ft_mps!r}")
    poe_sigma_fps(severity, 0.0)   # the severity is checked at every altitude
    h = max(altitude_m / M_PER_FT, 10.0)
    w20 = wind_20ft_mps / M_PER_FT
    l_high = HIGH_ALTITUDE_SCALE_FT[spectrum]
    if h <= 1000.0:
        d = 0.177 + 0.000823 * h
        l_w = h
        l_u = h / d**1.2
        s_w = 0.1 * w20
        s_u = s_w / d**0.4
    elif h <= 2000.0:
        f = (h - 1000.0) / 1000.0
        l_u = l_w = 1000.0 + f * (l_high - 1000.0)
        s_u = s_w = 0.1 * w20 + f * (poe_sigma_fps(severity, h) - 0.1 * w20)
    else:
        l_u = l_w = l_high
        s_u = s_w = poe_sigma_fps(severity, h)
    sig = (s_u * M_PER_FT, s_u * M_PER_FT, s_w * M_PER_FT)
    length = (l_u * M_PER_FT, l_u * M_PER_FT, l_w * M_PER_FT)
    return TurbulenceIntensity(sig, length)
