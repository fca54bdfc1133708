"""Eddy dissipation rate from the intensity and scale of the von Karman turbulence.

The wake's decay (:mod:`jsbsim_wake.physics.path_wake.decay`) is driven by the
eddy dissipation rate eps (m^2/s^3).  When the scenario does not give
``[atmosphere] edr_m2_s3`` but the shared turbulence field is on, eps follows
from that field's sigma and scale length L through the inertial subrange.

Derivation.  Kolmogorov's inertial subrange of the 3-D energy spectrum is
``E(k) = C eps^(2/3) k^(-5/3)`` with the Kolmogorov constant C = 1.5 (Pope,
*Turbulent Flows*, 2000, Sec. 6.5, from the data compiled by Sreenivasan,
Phys. Fluids 7, 1995, 2778-2784).  The von Karman spectrum of this package
(:func:`~jsbsim_wake.physics.turbulence.spectra.energy_spectrum`)::

    E(k) = sigma^2 a c_E (a k)^4 / (1 + (a k)^2)^(17/6),   c_E = (55/9) G(5/6) / (sqrt(pi) G(1/3)),
    a = L G(1/3) / (sqrt(pi) G(5/6)) = 1.339 L

tends for a k >> 1 to ``sigma^2 c_E a^(-2/3) k^(-5/3)``.  Equating the two::

    eps = (c_E / C)^(3/2) sigma^3 / a = VON_KARMAN_EDR_FACTOR sigma^3 / L,   VON_KARMAN_EDR_FACTOR = 0.7118

The same eps follows from the 1-D spectra: the longitudinal one tends to
``C1 eps^(2/3) Omega^(-5/3)`` with C1 = (18/55) C and the transverse ones to
(4/3) of that (isotropic turbulence; Pope, Sec. 6.5), and both
asymptotes of :mod:`~jsbsim_wake.physics.turbulence.spectra` give back the
formula above with each component's sigma and L (tested numerically).

MIL-F-8785C's low-altitude intensities (``sigma_u = sigma_w / d^0.4``,
``L_u = h / d^1.2``, ``L_w = h``) keep ``sigma^3 / L`` the same for every
component, so the three components give one eps there too; with unequal
values (a user's own intensities) :func:`edr_from_intensity` takes their mean.

The Dryden form has no -5/3 range (its spectra fall as k^-2), so it has no
inertial-subrange eps of its own; for it this module returns the eps of the
von Karman field with the same sigma and L.
"""

from __future__ import annotations

import math

from jsbsim_wake.errors import InputError
from jsbsim_wake.physics.turbulence.milspec import TurbulenceIntensity

#: Kolmogorov constant of the 3-D energy spectrum, E = C eps^(2/3) k^(-5/3) (Pope 2000, Sec. 6.5).
KOLMOGOROV_CONSTANT = 1.5
#: Its 1-D longitudinal counterpart C1 = (18/55) C = 0.49 (isotropic turbulence; Pope 2000, Sec. 6.5).
KOLMOGOROV_CONSTANT_1D = 18.0 / 55.0 * KOLMOGOROV_CONSTANT

_G13 = math.gamma(1.0 / 3.0)
_G56 = math.gamma(5.0 / 6.0)
_A_OVER_L = _G13 / (math.sqrt(math.pi) * _G56)
_C_E = 55.0 / 9.0 * _G56 / (math.sqrt(math.pi) * _G13)
#: eps = VON_KARMAN_EDR_FACTOR sigma^3 / L for the von Karman spectrum (module docstring), 0.7118.
VON_KARMAN_EDR_FACTOR = (_C_E / KOLMOGOROV_CONSTANT) ** 1.5 / _A_OVER_L


def edr_from_sigma_m2_s3(sigma_mps: float, length_m: float) -> float:
    """eps (m^2/s^3) of von Karman turbulence of rms ``sigma_mps`` (m/s) and scale ``length_m`` (m).

    ``length_m`` is the longitudinal integral scale L of the MIL-F-8785C
    convention (:mod:`~jsbsim_wake.physics.turbulence.milspec`).  Scalars.
    """
    if not (math.isfinite(sigma_mps) and sigma_mps >= 0.0):
        raise InputError(f"sigma_mps: must be a finite number >= 0, got {sigma_mps!r}")
    if not (math.isfinite(length_m) and length_m > 0.0):
        raise InputError(f"length_m: must be a finite number > 0, got {length_m!r}")
    return VON_KARMAN_EDR_FACTOR * sigma_mps ** 3 / length_m


def edr_from_intensity(intensity: TurbulenceIntensity) -> float:
    """eps (m^2/s^3) of a field with these intensities: the mean over its three components."""
    return sum(edr_from_sigma_m2_s3(s, L) for s, L in zip(intensity.sigma_mps, intensity.length_m)) / 3.0
