"""Beam modes and the stepped column (hydroservo.calcs.beam) against closed forms:
pinned-pinned beam frequencies, Euler load, the two-segment column's
transcendental equation, the kinked stepped column's exact solution and the
half-sine amplification 1/(1 - P/P_cr); then the Series 500 design."""

import math
from pathlib import Path

import numpy as np
import pytest
from scipy.optimize import brentq

from hydroservo.calcs import beam as bm
from hydroservo.calcs import lookup
from hydroservo.errors import CalculationError, InputError

IN = 0.0254
LBF = 4.4482216152605
PSI = LBF / IN**2
EI, M, L = 2.0e5, 3.0, 2.5  # N m^2, kg/m, m


def pinned_frequency(n, ei, m, length):
    return n**2 * math.pi**2 * math.sqrt(ei / (m * length**4)) / (2 * math.pi)


def test_uniform_pinned_beam_frequencies_within_0p1_percent():
    f, shapes = bm.stepped_beam_modes([L], [EI], [M], count=4, elements_per_segment=20)
    exact = np.array([pinned_frequency(n, EI, M, L) for n in range(1, 5)])
    assert np.allclose(f[0], exact, rtol=1e-3)
    x, w = shapes[0][0]["beam"]
    assert np.allclose(w, np.sin(np.pi * x / L), atol=1e-3)  # first mode is the half sine, max scaled to 1


def test_uniform_beam_split_into_segments_is_the_same_beam():
    f1, _ = bm.stepped_beam_modes([L], [EI], [M], count=3, elements_per_segment=24)
    f2, _ = bm.stepped_beam_modes([0.7, L - 0.7], [EI, EI], [M, M], count=3, elements_per_segment=12)
    assert np.allclose(f1, f2, rtol=1e-4)  # both meshes within discretisation error of the same beam


def test_soft_joint_spring_tends_to_hinge_and_stiff_to_rigid():
    """A rotational spring k at mid-span of a pinned beam.  First-order (Rayleigh)
    perturbation of the first mode w = sin(pi x / L): the spring adds the energy
    M^2 / (2 k) with M = EI w''(L/2) = EI pi^2 / L^2, against the beam's
    EI/2 int w''^2 dx = EI pi^4 / (4 L^3), so d(omega^2)/omega^2 = -2 EI / (k L) and
    the frequency deficit tends to EI / (k L): first order in the joint flexibility.
    The next term is O((EI / (k L))^2).  Asserted over k L / EI = 1e2 .. 1e3, where
    rounding (~1e-7 of the frequency at 1e4 here, growing with k) is far below the deficit
    (a penalty-like 1e6 EI / L makes the eigenproblem ill-conditioned: its last
    digits then depend on the BLAS kernel)."""
    rigid, _ = bm.stepped_beam_modes([L / 2, L / 2], [EI, EI], [M, M], count=2)
    for k_hat in (1e2, 3e2, 1e3):
        stiff, _ = bm.stepped_beam_modes([L / 2, L / 2], [EI, EI], [M, M], count=2,
                                         joint_stiffness=[k_hat * EI / L])
        deficit = 1.0 - stiff[0, 0] / rigid[0, 0]
        assert deficit > 0.0  # a joint spring only adds flexibility
        assert deficit * k_hat == pytest.approx(1.0, rel=3.0 / k_hat)  # asymptote EI / (k L)
        assert stiff[0, 1] == pytest.approx(rigid[0, 1], rel=1e-6)  # antisymmetric mode: no moment at mid-span
    soft, _ = bm.stepped_beam_modes([L / 2, L / 2], [EI, EI], [M, M], count=2, joint_stiffness=[1e-6 * EI / L])
    # a mid-span hinge: the symmetric mode becomes a mechanism, the antisymmetric one (2nd) is unchanged
    assert soft[0, 0] < 0.01 * rigid[0, 0]
    assert soft[0, 1] == pytest.approx(rigid[0, 1], rel=1e-4)


def test_uniform_column_euler_load():
    p = bm.elastic_critical_load(bm.stepped_beam([L], [EI], elements_per_segment=16))[0]
    assert p == pytest.approx(math.pi**2 * EI / L**2, rel=1e-5)


def two_segment_critical_load(a, b, ei1, ei2):
    """tan(k1 a)/k1 + tan(k2 b)/k2 = 0, k_i = sqrt(P/EI_i): pinned two-segment column
    (y_i = A_i sin(k_i x_i) from each pin, y and y' continuous at the step;
    Timoshenko & Gere §2.10).  Lowest root, bracketed between the Euler loads of
    the whole length with the softer and the stiffer section."""
    lo, hi = math.pi**2 * min(ei1, ei2) / (a + b) ** 2, math.pi**2 * max(ei1, ei2) / (a + b) ** 2

    def g(p):  # multiplied through by cos cos to remove the poles
        k1, k2 = math.sqrt(p / ei1), math.sqrt(p / ei2)
        return math.sin(k1 * a) * math.cos(k2 * b) / k1 + math.sin(k2 * b) * math.cos(k1 * a) / k2

    return brentq(g, lo * (1 + 1e-9), hi * (1 - 1e-9), xtol=1e-6)


@pytest.mark.parametrize("a, b, ei1, ei2", [(1.0, 1.5, 5e5, 1e5), (1.8, 0.6, 6.7e6, 1.0e6), (0.5, 2.0, 2e5, 8e5)])
def test_two_segment_column_against_transcendental_equation(a, b, ei1, ei2):
    p_fe = bm.elastic_critical_load(bm.stepped_beam([a, b], [ei1, ei2], elements_per_segment=20))[0]
    assert p_fe == pytest.approx(two_segment_critical_load(a, b, ei1, ei2), rel=1e-5)


def test_kinked_stepped_column_against_exact_solution():
    """Seed 000 §2.2.2 equations solved in closed form: y1 = A sin(k1 x), y2 = B sin(k2 (L - x)),
    y continuous and y2' - y1' = -theta at the interface (theta = e0 L / (a b)):
    delta = theta / (k1 cot(k1 a) + k2 cot(k2 b)); moment P y, peak P B with B = delta / sin(k2 b)
    when k2 b > pi/2."""
    a, b, ei1, ei2, e0 = 1.0, 1.5, 5e5, 1e5, 2e-3
    model = bm.stepped_beam([a, b], [ei1, ei2], elements_per_segment=40)
    p = 0.6 * two_segment_critical_load(a, b, ei1, ei2)
    shapes, wmax, mmax = bm.crookedness_response(model, p, bm.kinked_initial_shape(model, a, e0))
    k1, k2 = math.sqrt(p / ei1), math.sqrt(p / ei2)
    theta = e0 * (a + b) / (a * b)
    delta = theta / (k1 / math.tan(k1 * a) + k2 / math.tan(k2 * b))
    x, v, w0 = shapes[0]["beam"]
    i = int(np.argmin(np.abs(x - a)))
    assert (v + w0)[i] == pytest.approx(delta, rel=1e-6)
    assert k2 * b > math.pi / 2
    peak = delta / math.sin(k2 * b)
    assert wmax[0] == pytest.approx(peak, rel=1e-3)
    assert mmax["beam"][0] == pytest.approx(p * peak, rel=2e-3)
    # zero load: no elastic deflection, the seed's first-order moment is P e0 as P -> 0
    _, w_small, m_small = bm.crookedness_response(model, 1e-6 * p, bm.kinked_initial_shape(model, a, e0))
    assert w_small[0] == pytest.approx(e0, rel=1e-6)
    assert m_small["beam"][0] == pytest.approx(1e-6 * p * e0, rel=1e-3)


@pytest.mark.parametrize("ratio", [0.3, 0.8])
def test_half_sine_crookedness_amplification(ratio):
    model = bm.stepped_beam([L], [EI], elements_per_segment=40)
    p_cr = bm.elastic_critical_load(model)[0]
    a0 = 1e-3
    shape = bm.polygonal_initial_shape(model, lambda x: a0 * np.sin(np.pi * x / L))
    _, wmax, mmax = bm.crookedness_response(model, ratio * p_cr, shape)
    amp = 1.0 / (1.0 - ratio)
    assert wmax[0] / a0 == pytest.approx(amp, rel=1e-3)
    assert mmax["beam"][0] == pytest.approx(ratio * p_cr * a0 * amp, rel=1e-3)


def test_load_at_critical_is_an_error():
    model = bm.stepped_beam([L], [EI], elements_per_segment=10)
    p_cr = bm.elastic_critical_load(model)[0]
    with pytest.raises(CalculationError, match="critical load"):
        bm.crookedness_response(model, 1.01 * p_cr, bm.kinked_initial_shape(model, L / 2, 1e-3))


# --- the actuator beam (tube and rod tied at two bearings) --------------------


def test_actuator_with_equal_sections_and_short_overlap_tends_to_the_uniform_beam():
    """Rigid bearings: two beams tied at two close points cannot rotate relative to
    each other without bending over the short spacing, so a short overlap acts as a
    rigid joint.  Tube and rod of equal EI and mass then approach the uniform
    pinned beam (the overlap adds a short doubled stretch of EI and mass)."""
    lp, lr = 2.0, 1.2  # piston at 0.8 m from the cap pin
    f0 = pinned_frequency(1, EI, M, lp)
    err = [abs(bm.modes_versus_extension([lp], 0.8 + s, lr, EI, M, M, EI, M, count=1)[0][0, 0] / f0 - 1)
           for s in (0.16, 0.08, 0.04)]
    assert err[0] > err[1] > err[2]
    assert err[2] < 0.02


def test_actuator_beam_converges_with_mesh():
    args = (np.array([3.0]), 2.0, 1.8, 3.8e6, 14.0, 13.0, 5.5e5, 8.5)
    f1, _ = bm.modes_versus_extension(*args, count=2, elements=(8, 3, 8))
    f2, _ = bm.modes_versus_extension(*args, count=2, elements=(32, 12, 32))
    assert np.allclose(f1, f2, rtol=1e-3)


def test_actuator_beam_vectorised_over_extension_matches_one_at_a_time():
    lengths = np.array([2.4, 3.0, 3.7])
    args = (2.05, 1.85, 3.8e6, 14.0, 13.0, 5.5e5, 8.5)
    fb, _ = bm.modes_versus_extension(lengths, *args, count=2)
    for i, lp in enumerate(lengths):
        f1, _ = bm.modes_versus_extension([lp], *args, count=2)
        assert np.allclose(fb[i], f1[0], rtol=1e-12)
    assert np.all(np.diff(fb[:, 0]) < 0)  # longer actuator, lower first lateral mode


def test_actuator_geometry_errors_name_the_field():
    with pytest.raises(InputError, match="tube_length"):
        bm.actuator_beam([3.0], 1.0, 1.8, EI, M, M, EI, M)  # piston at 1.2 beyond the tube end
    with pytest.raises(InputError, match="rod_length"):
        bm.actuator_beam([3.0], 2.0, 3.5, EI, M, M, EI, M)
    with pytest.raises(InputError, match="overlap"):
        bm.actuator_beam([3.0], 1.21, 1.8, EI, M, M, EI, M)


def test_axial_frequency_series_springs():
    k1, k2, m = 1.3e7, 3.2e8, 40.0
    assert bm.axial_frequency(k1, k2, m) == pytest.approx(math.sqrt(k1 * k2 / (k1 + k2) / m) / (2 * math.pi))


# --- registered calcs and the Series 500 design --------------------------------

S500 = dict(tube_length=81 * IN, rod_length=73 * IN, tube_outside_diameter=4.5 * IN, bore=3.5 * IN,
            rod_outside_diameter=2.5 * IN, rod_inside_diameter=0.78 * IN, tube_modulus=30e6 * PSI, rod_modulus=30e6 * PSI)


def test_stepped_column_series500_lies_between_rod_only_columns():
    out = lookup.get("stepped_column").run_si(**S500, pin_length=146 * IN, rod_yield_strength=85000 * PSI,
                                                load=6400 * LBF, initial_deflection=0.030 * IN)
    ei_rod = 30e6 * PSI * math.pi / 64 * ((2.5 * IN) ** 4 - (0.78 * IN) ** 4)
    p = out["column.elastic_critical_load"]
    # stiffer than a rod over the whole pin length, softer than the seed's 73 in rod column
    assert math.pi**2 * ei_rod / (146 * IN) ** 2 < p < math.pi**2 * ei_rod / (73 * IN) ** 2
    assert out["column.method"] == "euler"
    assert out["column.safety_factor"] == pytest.approx(p / (6400 * LBF))
    # the kinked amplification is close to, not equal to, the half-sine one
    assert out["column.amplification"] == pytest.approx(out["column.amplification_sine"], rel=0.02)
    assert out["column.max_deflection"] == pytest.approx(0.030 * IN * out["column.amplification"])


def test_actuator_crookedness_moment_between_the_two_lines_of_action():
    """Over [0, x_p] the tube alone carries P (pinned ends, no lateral load, so the
    pin reactions are axial): its moment is P times the offset of the line of
    action.  At the piston the load passes from the rod's line to the tube's
    line, which differ by the clearance gap of the kink; the tube's peak moment
    (it falls to zero over the overlap, where the tube carries no axial force)
    lies between P w_tube(x_p) and P w_rod(x_p)."""
    lp, lt, lr, p = 146 * IN, 81 * IN, 73 * IN, 6400 * LBF
    ei_t = 30e6 * PSI * math.pi / 64 * ((4.5 * IN) ** 4 - (3.5 * IN) ** 4)
    ei_r = 30e6 * PSI * math.pi / 64 * ((2.5 * IN) ** 4 - (0.78 * IN) ** 4)
    model = bm.actuator_beam([lp], lt, lr, ei_t, 1.0, 1.0, ei_r, 1.0, elements=(32, 8, 32))
    xi = 0.5 * (lp - lr + lt)
    shapes, wmax, mmax = bm.crookedness_response(model, p, bm.kinked_initial_shape(model, xi, 0.030 * IN))
    x, v, w0 = shapes[0]["tube"]
    w_tube = (v + w0)[int(np.argmin(np.abs(x - (lp - lr))))]
    x, v, w0 = shapes[0]["rod"]
    w_rod = (v + w0)[0]  # the rod's first node is the piston
    assert p * w_tube < mmax["tube"][0] < p * w_rod


def test_stepped_column_zero_crookedness():
    out = lookup.get("stepped_column").run_si(**S500, pin_length=146 * IN, rod_yield_strength=85000 * PSI,
                                                load=6400 * LBF)
    assert out["column.max_bending_moment"] == 0.0 and out["column.amplification"] == 1.0


def test_lateral_modes_calc_uses_the_oil_column_relation():
    from hydroservo.calcs.stiffness import oil_column_stiffness

    a1 = math.pi / 4 * (3.5 * IN) ** 2
    a2 = a1 - math.pi / 4 * (2.5 * IN) ** 2
    out = lookup.get("lateral_modes").run_si(
        **S500, pin_length_retracted=92 * IN, pin_length_neutral=119 * IN, pin_length_extended=146 * IN,
        tube_mass=30.0, rod_mass=40.0, oil_density=875.0, bulk_modulus=150000 * PSI, stroke=52 * IN,
        rod_end_line_volume=50 * IN**3, load_mass=1687.0)
    x_n = 52 * IN * 27 / 54
    assert out["beam.oil_stiffness_neutral"] == pytest.approx(
        oil_column_stiffness(x_n, 150000 * PSI, a1, a2, 52 * IN, 0.0, 50 * IN**3))
    assert out["beam.first_lateral_frequency_retracted"] > out["beam.first_lateral_frequency_neutral"] \
        > out["beam.first_lateral_frequency_extended"]
    assert out["beam.axial_frequency_neutral_loaded"] < out["beam.axial_frequency_neutral"]


def test_series500_design_calc_shows_the_beam_section():
    from hydroservo.analysis.design_calc import analyse
    from hydroservo.design import load_design

    a = analyse(load_design(Path(__file__).resolve().parents[1] / "examples" / "cae-series500.toml"))
    q = a.quantities
    for name in ("column.critical_load", "column.safety_factor", "column.max_bending_moment",
                 "beam.first_lateral_frequency_retracted", "beam.first_lateral_frequency_extended",
                 "beam.axial_frequency_neutral"):
        assert name in q
    lo, hi = q["beam.lateral_frequency_min"].value, q["beam.lateral_frequency_max"].value
    # seed 000 §2.3.2: lateral cylinder vibration 14-48 Hz (six cylinders on the platform, 11 modes);
    # the single pinned actuator's first mode band must overlap it (values reported in docs/physics/beam-modes.md)
    assert lo < 48.0 and hi > 14.0
    assert q["column.safety_factor"].value > 4.0


def test_rod_load_above_the_critical_load_fails_the_requirement_not_the_analysis(tmp_path):
    """A rod load beyond the stepped column's elastic critical load (200 kN on the Series 500) is a
    buckled column: the analysis still runs, the column's safety factor (critical / load, < 1)
    fails its requirement, and the undefined crookedness response is left out with a warning."""
    from hydroservo.analysis import analyse
    from hydroservo.design import load_design

    from conftest import S500_PATH

    p = tmp_path / "heavy.toml"
    p.write_text(S500_PATH.read_text(encoding="utf-8").replace('max_rod_load = "6400 lbf"', 'max_rod_load = "200000 lbf"'),
                 encoding="utf-8")
    a = analyse(load_design(p))
    q = a.quantities
    assert q["column.elastic_critical_load"].value < 200000 * LBF
    assert q["column.safety_factor"].value == pytest.approx(q["column.critical_load"].value / (200000 * LBF), rel=1e-12)
    assert "column.amplification" not in q and "column.max_deflection" not in q
    failed = {r.name for r in a.failed_requirements()}
    assert "min_safety_factor:column.safety_factor" in failed
    assert any("the column buckles" in w for w in a.warnings)
