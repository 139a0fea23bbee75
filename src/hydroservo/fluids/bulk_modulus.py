"""Bulk modulus of a hydraulic fluid: entrained air, pressure, container and
structural compliance.

All moduli in Pa, pressures absolute in Pa.  References:
* Merritt, H. E., Hydraulic Control Systems, Wiley 1967, ch. 2 (effective bulk
  modulus of oil, entrained air and container in series).
* The pressure-dependent air-oil mixture: tangent modulus of a liquid of constant
  modulus plus a polytropic gas, as reviewed by Gholizadeh, Burton & Schoenau,
  "Fluid bulk modulus: comparison of low pressure models", Int. J. Fluid Power
  13(1), 2011 (the Cho et al. 2002 / Yu et al. 1994 form); derivation in
  docs/physics/fluids.md.
* Ulrich, H. J., Int. J. Mach. Tool Des. Res. 11 (1971) 199-207, eq. 21
  (structural compliance folded into the bulk modulus); seed 001.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from hydroservo.units import P_ATM  # reference state of entrained air

#: Ratio of specific heats of air (adiabatic polytropic exponent).
GAMMA_AIR = 1.4


def _out(x: Any) -> Any:
    a = np.asarray(x, dtype=float)
    return float(a) if a.ndim == 0 else a


def gas_bulk_modulus(pressure: Any, polytropic_exponent: float = 1.0) -> Any:
    """Bulk modulus of an ideal gas under p V**n = const: beta_g = n p.

    n = 1 isothermal (slow processes), n = 1.4 adiabatic (fast, e.g. resonance)
    (Merritt 1967 ch. 2).  ``pressure`` absolute, Pa.
    """
    return _out(polytropic_exponent * np.asarray(pressure, dtype=float))


def series_effective_bulk_modulus(
    oil_bulk_modulus: float,
    container_bulk_modulus: float = math.inf,
    air_volume_fraction: float = 0.0,
    air_bulk_modulus: float = math.inf,
) -> float:
    """Merritt's series-compliance effective bulk modulus (Merritt 1967 ch. 2):

        1/beta_e = 1/beta_oil + 1/beta_container + (V_air/V_t) / beta_air

    Valid for a small air fraction (V_air << V_t).  ``math.inf`` drops a term
    (rigid container, no air); ``beta_air`` is :func:`gas_bulk_modulus` at the
    working pressure.
    """
    compliance = 1.0 / oil_bulk_modulus + 1.0 / container_bulk_modulus
    if air_volume_fraction:
        compliance += air_volume_fraction / air_bulk_modulus
    return 1.0 / compliance


def air_volume_fraction_at_pressure(
    pressure: Any,
    air_fraction: float,
    oil_bulk_modulus: float,
    pressure_ref: float = P_ATM,
    polytropic_exponent: float = 1.0,
) -> Any:
    """Volume fraction V_air/V_t at absolute ``pressure`` of a mixture holding the
    fraction ``air_fraction`` at ``pressure_ref``: the gas follows p V**n = const,
    the oil V_l = V_l0 exp(-(p - p0)/beta_oil) (constant tangent modulus)."""
    p = np.asarray(pressure, dtype=float)
    v_l = (1.0 - air_fraction) * np.exp((pressure_ref - p) / oil_bulk_modulus)
    v_g = air_fraction * (pressure_ref / p) ** (1.0 / polytropic_exponent)
    return _out(v_g / (v_l + v_g))


def mixture_bulk_modulus_scalar(
    pressure: float,
    oil_bulk_modulus: float,
    air_fraction: float,
    pressure_ref: float = P_ATM,
    polytropic_exponent: float = 1.0,
) -> float:
    """Tangent bulk modulus beta_e = -V dp/dV of oil with entrained (undissolved) air.

    With x0 the air volume fraction at p0, oil volume (1 - x0) exp((p0 - p)/beta_l)
    and air volume x0 (p0/p)**(1/n):

        beta_e = [(1-x0) e^((p0-p)/beta_l) + x0 (p0/p)^(1/n)]
                 / [(1-x0)/beta_l e^((p0-p)/beta_l) + x0/(n p0) (p0/p)^((n+1)/n)]

    (Gholizadeh, Burton & Schoenau 2011, the Cho et al. form; re-derived in
    docs/physics/fluids.md).  Assumes the air does not dissolve in the pressure
    range; x0 = 0 gives beta_l; at high pressure beta_e -> beta_l.  Absolute Pa.
    Plain floats and ``math`` only: the simulator compiles this same function
    with numba for its chamber equations.  Pressures at or below zero absolute
    are held at 1 Pa (the gas law has no meaning there).
    """
    n, x0, p0, bl = polytropic_exponent, air_fraction, pressure_ref, oil_bulk_modulus
    if x0 <= 0.0:
        return bl
    pp = pressure if pressure > 1.0 else 1.0
    liq = (1.0 - x0) * math.exp((p0 - pp) / bl)
    gas = x0 * (p0 / pp) ** (1.0 / n)
    return (liq + gas) / (liq / bl + gas / (n * pp))


def mixture_bulk_modulus_slope_scalar(
    pressure: float,
    oil_bulk_modulus: float,
    air_fraction: float,
    pressure_ref: float = P_ATM,
    polytropic_exponent: float = 1.0,
) -> float:
    """d(beta_e)/dp of :func:`mixture_bulk_modulus_scalar`, in closed form (the Jacobian's
    chamber terms need it).

    With beta_e = N / D, N = liq + gas and D = liq/beta_l + gas/(n p) as there, and
    d(liq)/dp = -liq/beta_l, d(gas)/dp = -gas/(n p):

        dN/dp = -D,    dD/dp = -liq/beta_l^2 - gas (n + 1) / (n^2 p^2),
        d(beta_e)/dp = -1 - N (dD/dp) / D^2.

    Zero without air (x0 = 0: beta_l is constant) and where the pressure is held at 1 Pa
    absolute.  At high pressure (gas -> 0) it tends to -1 + 1 = 0, with the oil's own
    tangent modulus constant.  Absolute Pa; plain floats and ``math``, compiled by the
    simulator beside the law itself.
    """
    n, x0, p0, bl = polytropic_exponent, air_fraction, pressure_ref, oil_bulk_modulus
    if x0 <= 0.0 or pressure <= 1.0:
        return 0.0
    pp = pressure
    liq = (1.0 - x0) * math.exp((p0 - pp) / bl)
    gas = x0 * (p0 / pp) ** (1.0 / n)
    num = liq + gas
    den = liq / bl + gas / (n * pp)
    d_den = -liq / (bl * bl) - gas * (n + 1.0) / (n * n * pp * pp)
    return -1.0 - num * d_den / (den * den)

_mixture_bulk_modulus_v = np.vectorize(mixture_bulk_modulus_scalar, otypes=[float])


def mixture_bulk_modulus(
    pressure: Any,
    oil_bulk_modulus: float,
    air_fraction: float,
    pressure_ref: float = P_ATM,
    polytropic_exponent: float = 1.0,
) -> Any:
    """numpy-vectorised :func:`mixture_bulk_modulus_scalar` (``pressure`` float or array)."""
    return _out(_mixture_bulk_modulus_v(pressure, oil_bulk_modulus, air_fraction, pressure_ref, polytropic_exponent))


def thin_tube_bulk_modulus(youngs_modulus: float, wall_thickness: float, inner_diameter: float) -> float:
    """Container bulk modulus of a thin-walled tube, beta_c = E t / d.

    Hoop strain p d /(2 t E) doubles into the volume strain (axial strain
    neglected), so dV/V = p d /(t E) (Merritt 1967 ch. 2).
    """
    return youngs_modulus * wall_thickness / inner_diameter


def thick_tube_bulk_modulus(youngs_modulus: float, poisson_ratio: float, inner_diameter: float, outer_diameter: float) -> float:
    """Container bulk modulus of a thick-walled tube (Lame, no axial stress):

        1/beta_c = (2/E) [ (D^2 + d^2)/(D^2 - d^2) + nu ]

    from the bore's radial displacement u = (a p / E)[(b^2+a^2)/(b^2-a^2) + nu];
    dV/V = 2 u / a (axial strain neglected).  Reduces to E t / d for a thin wall.
    """
    d2, dd2 = inner_diameter**2, outer_diameter**2
    return youngs_modulus / (2.0 * ((dd2 + d2) / (dd2 - d2) + poisson_ratio))


def structural_effective_bulk_modulus(bulk_modulus: float, hydraulic_stiffness: float, structural_stiffness: float = math.inf) -> float:
    """Ulrich's effective bulk modulus (seed 001, eqs. 18-21):

        beta_e = beta / (1 + c_h / c_m)

    the hydraulic spring c_h in series with a structural spring c_m (elastic
    mounting or load connection, Ulrich Fig. 9-10): 1/c_total = 1/c_h + 1/c_m.
    c_m -> inf gives beta.
    """
    return bulk_modulus / (1.0 + hydraulic_stiffness / structural_stiffness)
