"""von Karman and Dryden spectra of homogeneous isotropic turbulence.

Conventions: sigma is the standard deviation of each component (m/s), L the
longitudinal integral scale (m, MIL-F-8785C convention, see
:mod:`~jsbsim_wake.physics.turbulence.milspec`), k and Omega spatial
wavenumbers (rad/m).

* 3-D energy spectrum E(k), normalised so that int_0^inf E dk = 3 sigma^2 / 2
  (half the trace of the covariance); the spectral tensor of isotropic
  turbulence is ``Phi_ij(k) = E(k) / (4 pi k^4) (k^2 delta_ij - k_i k_j)``
  (Mann 1998, Eq. 9 without shear)::

      von Karman: E = sigma^2 a (55/9) G(5/6) / (sqrt(pi) G(1/3)) (a k)^4 / (1 + (a k)^2)^(17/6)
                  a = L G(1/3) / (sqrt(pi) G(5/6)) = 1.339 L
      Dryden:     E = sigma^2 L (8/pi) (L k)^4 / (1 + (L k)^2)^3

* the 1-D one-sided spectra along a line, int_0^inf Phi dOmega = sigma^2,
  which integrating the tensor over the two transverse wavenumbers gives
  exactly (MIL-F-8785C Tables IV and V, MIL-HDBK-1797)::

      von Karman longitudinal  Phi_u = sigma^2 (2L/pi) / (1 + (a Omega)^2)^(5/6)
                 transverse    Phi_v = sigma^2 (L/pi) (1 + 8/3 (a Omega)^2) / (1 + (a Omega)^2)^(11/6)
      Dryden     longitudinal  Phi_u = sigma^2 (2L/pi) / (1 + (L Omega)^2)
                 transverse    Phi_v = sigma^2 (L/pi) (1 + 3 (L Omega)^2) / (1 + (L Omega)^2)^2

  "Longitudinal" is the component along the separation (u along the flight
  path), "transverse" a component normal to it (v and w along the path, w
  across the span);

* the correlation functions f(r) (longitudinal) and g(r) = f + r f'/2
  (transverse) of the same fields::

      von Karman: f = 2^(2/3)/G(1/3) xi^(1/3) K_(1/3)(xi),
                  g = 2^(2/3)/G(1/3) xi^(1/3) (K_(1/3)(xi) - xi/2 K_(2/3)(xi)),  xi = r / a
      Dryden:     f = exp(-r/L),   g = (1 - r/(2L)) exp(-r/L)
"""

from __future__ import annotations

import math

import numpy as np

from jsbsim_wake.physics.turbulence.milspec import Spectrum

_G13 = math.gamma(1.0 / 3.0)
_G56 = math.gamma(5.0 / 6.0)
#: a / L of the von Karman form, 1.33914 (MIL-F-8785C rounds it to 1.339).
VON_KARMAN_A_OVER_L = _G13 / (math.sqrt(math.pi) * _G56)
_VK_E = 55.0 / 9.0 * _G56 / (math.sqrt(math.pi) * _G13)
_VK_F = 2.0 ** (2.0 / 3.0) / _G13


def energy_spectrum(spectrum: Spectrum, sigma_mps: float, length_m: float,
                    k_rad_m: np.ndarray) -> np.ndarray:
    """E(k), m^3/s^2, same shape as ``k_rad_m`` (see the module docstring)."""
    k = np.asarray(k_rad_m, dtype=float)
    if spectrum is Spectrum.VON_KARMAN:
        a = VON_KARMAN_A_OVER_L * length_m
        x2 = (a * k) ** 2
        return sigma_mps**2 * a * _VK_E * x2 * x2 / (1.0 + x2) ** (17.0 / 6.0)
    x2 = (length_m * k) ** 2
    return sigma_mps**2 * length_m * (8.0 / math.pi) * x2 * x2 / (1.0 + x2) ** 3


def psd_longitudinal(spectrum: Spectrum, sigma_mps: float, length_m: float,
                     omega_rad_m: np.ndarray) -> np.ndarray:
    """One-sided 1-D spectrum of the component along the line, (m/s)^2 / (rad/m)."""
    om = np.asarray(omega_rad_m, dtype=float)
    if spectrum is Spectrum.VON_KARMAN:
        x2 = (VON_KARMAN_A_OVER_L * length_m * om) ** 2
        return sigma_mps**2 * (2.0 * length_m / math.pi) / (1.0 + x2) ** (5.0 / 6.0)
    x2 = (length_m * om) ** 2
    return sigma_mps**2 * (2.0 * length_m / math.pi) / (1.0 + x2)


def psd_transverse(spectrum: Spectrum, sigma_mps: float, length_m: float,
                   omega_rad_m: np.ndarray) -> np.ndarray:
    """One-sided 1-D spectrum of a component normal to the line, (m/s)^2 / (rad/m)."""
    om = np.asarray(omega_rad_m, dtype=float)
    if spectrum is Spectrum.VON_KARMAN:
        x2 = (VON_KARMAN_A_OVER_L * length_m * om) ** 2
        return (sigma_mps**2 * (length_m / math.pi) * (1.0 + 8.0 / 3.0 * x2)
                / (1.0 + x2) ** (11.0 / 6.0))
    x2 = (length_m * om) ** 2
    return sigma_mps**2 * (length_m / math.pi) * (1.0 + 3.0 * x2) / (1.0 + x2) ** 2


def psd_per_hz(psd_rad_m: np.ndarray, airspeed_mps: float) -> np.ndarray:
    """A spatial one-sided PSD seen at speed V as a temporal one, (m/s)^2/Hz (Taylor).

    Evaluate the spatial PSD at Omega = 2 pi f / V and pass it here.
    """
    return np.asarray(psd_rad_m) * (2.0 * math.pi / airspeed_mps)


def _bessel_k(nu: float, x: np.ndarray) -> np.ndarray:
    """Modified Bessel function K_nu(x) for x > 0: K = int_0^inf exp(-x cosh t) cosh(nu t) dt."""
    x = np.atleast_1d(np.asarray(x, dtype=float))
    t_max = np.arccosh(1.0 + 60.0 / x)      # exp(-60) past t_max
    s = np.linspace(0.0, 1.0, 2001)
    t = t_max[:, None] * s[None, :]
    integrand = np.exp(-x[:, None] * np.cosh(t)) * np.cosh(nu * t)
    return np.trapezoid(integrand, dx=1.0, axis=1) * t_max / (s.size - 1)


def correlation_longitudinal(spectrum: Spectrum, length_m: float, r_m: np.ndarray) -> np.ndarray:
    """f(r): correlation coefficient of the component along the separation, shape of r."""
    r = np.abs(np.asarray(r_m, dtype=float))
    if spectrum is Spectrum.DRYDEN:
        return np.exp(-r / length_m)
    xi = r.ravel() / (VON_KARMAN_A_OVER_L * length_m)
    out = np.ones_like(xi)
    pos = xi > 0.0
    out[pos] = _VK_F * xi[pos] ** (1.0 / 3.0) * _bessel_k(1.0 / 3.0, xi[pos])
    return out.reshape(r.shape)


def correlation_transverse(spectrum: Spectrum, length_m: float, r_m: np.ndarray) -> np.ndarray:
    """g(r): correlation coefficient of a component normal to the separation, shape of r."""
    r = np.abs(np.asarray(r_m, dtype=float))
    if spectrum is Spectrum.DRYDEN:
        return (1.0 - 0.5 * r / length_m) * np.exp(-r / length_m)
    xi = r.ravel() / (VON_KARMAN_A_OVER_L * length_m)
    out = np.ones_like(xi)
    pos = xi > 0.0
    x = xi[pos]
    out[pos] = _VK_F * x ** (1.0 / 3.0) * (_bessel_k(1.0 / 3.0, x) - 0.5 * x * _bessel_k(2.0 / 3.0, x))
    return out.reshape(r.shape)


def band_limited_psd(spectrum: Spectrum, sigma_mps: float, length_m: float, omega_rad_m: np.ndarray,
                     weight, longitudinal: bool, n_points: int = 4000) -> np.ndarray:
    """One-sided 1-D PSD along a line of an isotropic field whose E(k) is multiplied by weight(k).

    ``F11(O) = int_O^inf E W / k (1 - O^2/k^2) dk`` (longitudinal) and
    ``F22(O) = int_O^inf E W / k (1 + O^2/k^2) / 2 dk`` (transverse), (m/s)^2/(rad/m).
    With W = 1 they are :func:`psd_longitudinal` and :func:`psd_transverse`.
    A 3-D cutoff at k_c depresses the 1-D spectrum well below k_c, because
    every |k| >= Omega contributes at Omega: for the von Karman form by 10 %
    at Omega = k_c / 6 and by half at k_c / 2.
    """
    out = []
    for om in np.atleast_1d(np.asarray(omega_rad_m, dtype=float)):
        k = om * np.geomspace(1.0, 1e4, n_points)
        e = energy_spectrum(spectrum, sigma_mps, length_m, k) * weight(k) / k
        r = (om / k) ** 2
        integrand = e * (1.0 - r) if longitudinal else 0.5 * e * (1.0 + r)
        out.append(np.trapezoid(integrand, k))
    return np.array(out)
