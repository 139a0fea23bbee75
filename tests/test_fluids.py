"""Fluid property laws and presets (hydroservo.fluids) against hand calculations,
exact synthetic data and limiting cases."""

import math

import numpy as np
import pytest

from hydroservo.errors import InputError
from hydroservo.fluids import (
    CST,
    MIL_H_5606,
    P_ATM,
    SHELL_TELLUS_46,
    air_volume_fraction_at_pressure,
    density_at_temperature,
    density_from_specific_weight,
    fit_walther,
    fluid_names,
    gas_bulk_modulus,
    get_fluid,
    mixture_bulk_modulus,
    series_effective_bulk_modulus,
    structural_effective_bulk_modulus,
    thick_tube_bulk_modulus,
    thin_tube_bulk_modulus,
    walther_from_two_points,
    walther_kinematic_viscosity,
    walther_temperature,
)

IN = 0.0254
LBF = 4.4482216152605
PSI = LBF / IN**2
REYN = LBF / IN**2


def degf_to_k(t):
    return (t - 32) * 5 / 9 + 273.15


# --- Walther / ASTM D341 ---------------------------------------------------


def test_fit_reproduces_an_exact_walther_table():
    a, b = 9.1, 3.55
    t = np.array([253.15, 273.15, 313.15, 343.15, 373.15, 393.15])
    nu_cst = 10 ** 10 ** (a - b * np.log10(t)) - 0.7  # written out, not via the library
    fit = fit_walther(t, nu_cst * CST)
    assert fit.a == pytest.approx(a, rel=1e-12)
    assert fit.b == pytest.approx(b, rel=1e-12)
    assert fit.max_relative_error < 1e-10


def test_two_point_line_by_hand():
    # ISO VG 46 style datasheet: 46 cSt at 40 degC, 6.8 cSt at 100 degC.
    z1 = math.log10(math.log10(46 + 0.7))
    z2 = math.log10(math.log10(6.8 + 0.7))
    x1, x2 = math.log10(313.15), math.log10(373.15)
    b = (z1 - z2) / (x2 - x1)
    a = z1 + b * x1
    got_a, got_b = walther_from_two_points(313.15, 46 * CST, 373.15, 6.8 * CST)
    assert (got_a, got_b) == pytest.approx((a, b), rel=1e-12)
    # the line passes through both points and the inverse returns the temperature
    assert walther_kinematic_viscosity(373.15, got_a, got_b) == pytest.approx(6.8 * CST, rel=1e-12)
    assert walther_temperature(46 * CST, got_a, got_b) == pytest.approx(313.15, rel=1e-12)
    # viscosity falls monotonically with temperature
    nu = walther_kinematic_viscosity(np.linspace(280, 400, 20), got_a, got_b)
    assert np.all(np.diff(nu) < 0)


def test_fit_rejects_bad_tables():
    with pytest.raises(InputError):
        fit_walther([300.0], [20 * CST])
    with pytest.raises(InputError):
        fit_walther([300.0, 300.0], [20 * CST, 21 * CST])
    with pytest.raises(InputError):
        fit_walther([300.0, 310.0], [20 * CST])
    with pytest.raises(InputError):
        fit_walther([300.0, 310.0], [20 * CST, 0.2 * CST])


# --- presets ----------------------------------------------------------------


def test_tellus_46_preset_matches_seed_table_3_2():
    f = get_fluid("Shell Tellus 46")
    assert f is SHELL_TELLUS_46
    assert f.density == pytest.approx(54.64 * 0.45359237 / 0.3048**3, rel=1e-9)
    assert f.bulk_modulus == pytest.approx(150_000 * PSI, rel=1e-9)
    assert f.bulk_modulus_range == pytest.approx((120_000 * PSI, 150_000 * PSI), rel=1e-9)
    table = {100: 46, 110: 37, 120: 30, 130: 24, 140: 20.5, 150: 17, 160: 14.5}
    for t, nu in table.items():
        assert f.kinematic_viscosity(degf_to_k(t)) == pytest.approx(nu * CST, rel=0.03)
    # seed: 2.59e-6 reyn at 140 degF (the bearing calculations' viscosity)
    # (the seed uses one density at all temperatures)
    assert f.kinematic_viscosity(degf_to_k(140)) * f.density == pytest.approx(2.59e-6 * REYN, rel=0.03)
    # with the assumed thermal expansion the hot oil is lighter, hence less viscous dynamically
    assert f.dynamic_viscosity(degf_to_k(140)) < f.kinematic_viscosity(degf_to_k(140)) * f.density


def test_mil_h_5606_preset():
    f = get_fluid("MIL-H-5606")
    # seed 002: specific weight 0.0309 lbf/in^3
    assert f.specific_weight() == pytest.approx(0.0309 * LBF / IN**3, rel=1e-9)
    assert f.bulk_modulus == pytest.approx(150_000 * PSI, rel=1e-9)
    assert f.assumed  # the viscosity data are marked as assumed
    for t_c, nu in ((-40, 500), (40, 14.5), (100, 5.0)):
        assert f.kinematic_viscosity(t_c + 273.15) == pytest.approx(nu * CST, rel=0.06)


def test_get_fluid_aliases_and_errors():
    assert get_fluid("tellus46") is SHELL_TELLUS_46
    assert get_fluid("mil-prf-5606") is MIL_H_5606
    assert get_fluid("  MIL H 5606 ") is MIL_H_5606
    assert set(fluid_names()) == {"Shell Tellus 46", "MIL-H-5606"}
    with pytest.raises(InputError, match="did you mean 'Shell Tellus 46'"):
        get_fluid("Shell Telus 46")
    with pytest.raises(InputError, match="known fluids"):
        get_fluid("water glycol")


def test_density_with_thermal_expansion():
    assert density_at_temperature(870.0, 288.15, 350.0, 0.0) == 870.0
    # first order: rho ~ rho0 (1 - alpha dT) for small alpha dT
    rho = density_at_temperature(870.0, 288.15, 298.15, 7e-4)
    assert rho == pytest.approx(870.0 * (1 - 7e-3), rel=1e-4)
    assert SHELL_TELLUS_46.density_at(288.15) == pytest.approx(SHELL_TELLUS_46.density, rel=1e-12)
    assert SHELL_TELLUS_46.density_at(333.15) < SHELL_TELLUS_46.density
    assert density_from_specific_weight(9806.65, 9.80665) == pytest.approx(1000.0)


# --- bulk modulus -----------------------------------------------------------


def test_series_bulk_modulus_limits_and_hand_value():
    b = 1.5e9
    assert series_effective_bulk_modulus(b) == b
    # steel tube + 1 % air at 10 MPa isothermal: 1/be = 1/1.5e9 + 1/5e9 + 0.01/1e7
    be = series_effective_bulk_modulus(b, 5e9, 0.01, gas_bulk_modulus(10e6, 1.0))
    assert be == pytest.approx(1 / (1 / 1.5e9 + 1 / 5e9 + 0.01 / 10e6), rel=1e-12)
    assert gas_bulk_modulus(2e5, 1.4) == pytest.approx(2.8e5)


def test_mixture_bulk_modulus_is_the_tangent_of_the_mixture_volume():
    bl, x0, n = 1.6e9, 0.02, 1.4

    def volume(p):  # per unit initial volume
        return (1 - x0) * math.exp((P_ATM - p) / bl) + x0 * (P_ATM / p) ** (1 / n)

    for p in (2e5, 1e6, 1e7):
        h = p * 1e-6
        tangent = -volume(p) * 2 * h / (volume(p + h) - volume(p - h))
        assert mixture_bulk_modulus(p, bl, x0, P_ATM, n) == pytest.approx(tangent, rel=1e-6)


def test_mixture_bulk_modulus_limits():
    bl = 1.6e9
    assert mixture_bulk_modulus(5e6, bl, 0.0) == pytest.approx(bl, rel=1e-12)
    # at high pressure the air is squeezed out of the way: beta_e -> beta_l
    assert mixture_bulk_modulus(35e6, bl, 0.01) > 0.6 * bl
    assert mixture_bulk_modulus(0.2e6, bl, 0.01) < 0.05 * bl
    # vectorised and rising with pressure
    p = np.linspace(0.2e6, 30e6, 40)
    be = mixture_bulk_modulus(p, bl, 0.01)
    assert np.all(np.diff(be) > 0)
    # small air fraction: Merritt's series form at the same pressure agrees
    p1 = 10e6
    x = air_volume_fraction_at_pressure(p1, 0.005, bl)
    merritt = series_effective_bulk_modulus(bl, air_volume_fraction=x, air_bulk_modulus=gas_bulk_modulus(p1))
    assert mixture_bulk_modulus(p1, bl, 0.005) == pytest.approx(merritt, rel=1e-3)


def test_container_bulk_modulus():
    e, nu = 207e9, 0.3
    # thin limit of the thick-walled (Lame) form: E t / d
    d, t = 0.1, 0.0005
    assert thick_tube_bulk_modulus(e, nu, d, d + 2 * t) == pytest.approx(thin_tube_bulk_modulus(e, t, d), rel=0.01)
    # hand value, d = 50 mm, D = 60 mm: 1/bc = 2/E ((3600+2500)/(3600-2500) + 0.3)
    assert thick_tube_bulk_modulus(e, nu, 0.05, 0.06) == pytest.approx(e / (2 * (6100 / 1100 + 0.3)), rel=1e-12)


def test_structural_effective_bulk_modulus():
    b = 1.0e9
    assert structural_effective_bulk_modulus(b, 5e7) == b  # c_m -> inf
    assert structural_effective_bulk_modulus(b, 5e7, 5e7) == pytest.approx(b / 2)
    assert structural_effective_bulk_modulus(b, 5e7, 1e15) == pytest.approx(b, rel=1e-7)


@pytest.mark.parametrize("n", [1.0, 1.4])
@pytest.mark.parametrize("p", [2e5, 1e6, 7e6, 2e7])
def test_mixture_bulk_modulus_slope_is_the_laws_derivative(p, n):
    """The closed-form d(beta_e)/dp (the simulator's Jacobian uses it) against a central
    difference of the law itself, 1 % air at 1 atm in a 1.5 GPa oil."""
    from hydroservo.fluids.bulk_modulus import mixture_bulk_modulus_scalar as law
    from hydroservo.fluids.bulk_modulus import mixture_bulk_modulus_slope_scalar as slope

    h = 1e-4 * p
    fd = (law(p + h, 1.5e9, 0.01, polytropic_exponent=n) - law(p - h, 1.5e9, 0.01, polytropic_exponent=n)) / (2 * h)
    assert slope(p, 1.5e9, 0.01, polytropic_exponent=n) == pytest.approx(fd, rel=1e-6)


def test_mixture_bulk_modulus_slope_limits():
    from hydroservo.fluids.bulk_modulus import mixture_bulk_modulus_slope_scalar as slope

    assert slope(5e6, 1.5e9, 0.0) == 0.0  # air-free oil: constant tangent modulus
    assert slope(0.5, 1.5e9, 0.01) == 0.0  # held at 1 Pa absolute
    assert abs(slope(3e8, 1.5e9, 0.01)) < 1e-3  # the air fully compressed: beta_e -> beta_l


def test_a_misspelled_alias_suggests_the_fluid_it_names():
    # "NATO H-515" is an alias of MIL-H-5606: the hint gives the preset's name
    with pytest.raises(InputError, match="did you mean 'MIL-H-5606'"):
        get_fluid("NATO H515x")
