"""Compiled right-hand side of the seed 002 direct-drive servovalve with its test load.

Source: seed 002 (Warm Gas TVC Design Study, final technical report, NASA contract NAS8-28651) §3, "High contaminant
direct drive servovalve"; equations and the parameter reasoning in
docs/physics/direct-drive-servovalve.md.  Everything here is SI floats
(Pa gauge for pressures, m, s, A, V); the Python side
(:mod:`hydroservo.simulation.ddv`) fills the parameter vector by the names of
:data:`PARAM_NAMES`.

Model (one state per line of :data:`STATE_NAMES`):

* **Torque-motor electrics** (seed eq. 1): the coil (resistance R, inductance
  L, back emf K_b x') is fed by a current amplifier modelled as eq. 1's
  voltage source with internal resistance r_p, its gain set so that the coil
  current equals the commanded current at rest, and its output limited to the
  supply voltage::

      e = clamp((R + r_p) i_cmd - r_p i, -V_s, +V_s),   L di/dt = e - R i - K_b x'

* **Armature + spool** (seed eqs. 2-4, referred to the spool tip, x = r theta)::

      m x'' = K_f i - (k_pivot - k_mag) x - B_a x' + F_flow + A_s (p_e2 - p_e1)

  K_f = K_t / r the force constant (= K_b, energy conservation), k_pivot =
  K_a / r^2 the torsion-pivot spring, k_mag = K_m / r^2 the magnetic (negative)
  spring, m = J_a / r^2 the armature, torsion bar and spool inertia, B_a the
  viscous damping (spool film shear; the dry motor adds little).
* **Metering** (seed eqs. 10-12): each land's area A_Ci = W sqrt(x_ti^2 + c_r^2)
  with x_t = max(0, +-x + u_i) (:func:`hydroservo.calcs.valve.edge_opening` with
  lap = -u_i); land 1 P->C1 and land 3 C2->T open for +x, land 2 C1->T and
  land 4 P->C2 for -x.
* **Orifice flows** (seed eqs. 13-14): q = Cd A sqrt(2/rho) sqrt(dp) with the
  sign of dp, sqrt(2/rho) = 158 in^2/(s lbf^0.5) for MIL-H-5606, through the
  regularised law :func:`hydroservo.calcs.valve.regularized_orifice_flow`.
* **Flow forces** (seed Table 3.3-I F_s, theta, C_v; Merritt 1967 §4.4):
  each metering jet pulls its own land shut with 2 Cd Cv cos(theta) A |dp|.
* **Load chambers** (seed eqs. 15-18): dp_C/dt = beta_e (Q_in - Q_out -+ A_p y') /
  V_C with V_C1 = A_p (L + y), V_C2 = A_p (L - y); beta_e of the oil with its
  entrained air at the chamber pressure
  (:func:`hydroservo.fluids.bulk_modulus.mixture_bulk_modulus_scalar`).
* **Piston load** (seed eq. 19): M_t y'' = (p_C1 - p_C2) A_p - B y' - K_s y.
* **Spool-end orifice damping** (seed eqs. 20-22, in their differential form):
  each end chamber (volume V_e -+ A_s x) is fed from supply by the laminar
  spool-sleeve clearance leak K (p_s - p_e) (the seed's K, an eccentric
  annulus) and drains to return through its end-plug orifice
  Cd A_o sqrt(2/rho) sqrt(p_e - p_r); the spool displaces A_s x'.  With the
  chamber compressibility set to zero the balance
  K (p_s - p_e) + A_s x' = Cd A_o sqrt(2/rho) sqrt(p_e - p_r) is the quadratic
  the seed solves in closed form as eqs. 20-21
  (:func:`hydroservo.simulation.ddv.end_pressure_quasi_static`); the entrained
  air lets an emptying chamber fall towards zero absolute pressure (the
  cavitation limit the seed's closed form does not have).

The current command is a staircase (``cmd_type`` 0: ``n_steps`` levels held
from their times, jumps at the solver's ``tstops``) or a sine (``cmd_type`` 1).
"""

from __future__ import annotations

import math

import numba as nb

from hydroservo.calcs import valve as _valve
from hydroservo.fluids import bulk_modulus as _bulk
from hydroservo.simulation.slots import Slots
from hydroservo.simulation.solver_types import rhs_function

_jit = nb.njit(cache=True, error_model="numpy")

# The component relations of the design calculations, compiled for this model.
edge_opening = _jit(_valve.edge_opening)
orifice = _jit(_valve.regularized_orifice_flow)
bulk_modulus_at = _jit(_bulk.mixture_bulk_modulus_scalar)

# --- state vector -----------------------------------------------------------------
STATE_NAMES = (
    "i",     # coil current, A
    "x",     # spool displacement from null, m (+ opens P->C1 and C2->T)
    "v",     # spool velocity, m/s
    "pe1",   # right spool-end chamber pressure (compressed by +x), Pa gauge
    "pe2",   # left spool-end chamber pressure, Pa gauge
    "p1",    # load chamber C1 pressure, Pa gauge
    "p2",    # load chamber C2 pressure, Pa gauge
    "y",     # piston displacement from its neutral position, m
    "yd",    # piston velocity, m/s
)
N_STATES = len(STATE_NAMES)
Y_I, Y_X, Y_V, Y_PE1, Y_PE2, Y_P1, Y_P2, Y_Y, Y_YD = range(N_STATES)

#: Largest number of levels of a current staircase.
MAX_STEPS = 16

# --- parameter vector ---------------------------------------------------------------
PARAMS = Slots()
# supply and fluid
P_SUPPLY_PRESSURE = PARAMS.add("supply_pressure")
P_RETURN_PRESSURE = PARAMS.add("return_pressure")
P_P_ATM = PARAMS.add("p_atm")
P_ORIFICE_CONSTANT = PARAMS.add("orifice_constant")  # sqrt(2 / rho), m^2/(s N^0.5)
P_BULK_MODULUS = PARAMS.add("bulk_modulus")
P_AIR_FRACTION = PARAMS.add("air_fraction")
P_POLYTROPIC = PARAMS.add("polytropic")
P_DP_TRANSITION = PARAMS.add("dp_transition")  # regularisation pressure of the orifice law (metering lands), Pa
P_DP_TRANSITION_END = PARAMS.add("dp_transition_end")  # the same for the end-plug orifices (their drop at rest is a few kPa)
# metering (eqs. 10-12)
P_AREA_GRADIENT = PARAMS.add("area_gradient")  # W = slot count x slot width, m
P_RADIAL_CLEARANCE = PARAMS.add("radial_clearance")  # c_r, m
P_UNDERLAP_1 = PARAMS.add("underlap_1")
P_UNDERLAP_2 = PARAMS.add("underlap_2")
P_UNDERLAP_3 = PARAMS.add("underlap_3")
P_UNDERLAP_4 = PARAMS.add("underlap_4")  # u per land, m
P_DISCHARGE_COEFFICIENT = PARAMS.add("discharge_coefficient")  # Cd of the metering lands
P_FLOW_FORCE_COEF = PARAMS.add("flow_force_coef")  # 2 Cd Cv cos(theta); 0 switches flow forces off
# torque motor and spool (eqs. 1-4 referred to the spool)
P_FORCE_CONSTANT = PARAMS.add("force_constant")  # K_f = K_t / r, N/A (also the back-emf constant, V s/m)
P_NET_STIFFNESS = PARAMS.add("net_stiffness")  # k_pivot - k_mag, N/m
P_MOVING_MASS = PARAMS.add("moving_mass")  # J_a / r^2 (armature, torsion bar, spool), kg
P_VISCOUS_DAMPING = PARAMS.add("viscous_damping")  # B_a referred to the spool, N s/m
P_COIL_RESISTANCE = PARAMS.add("coil_resistance")
P_COIL_INDUCTANCE = PARAMS.add("coil_inductance")
P_AMP_RESISTANCE = PARAMS.add("amp_resistance")  # r_p of eq. 1 (current-feedback amplifier), ohm
P_SUPPLY_VOLTAGE = PARAMS.add("supply_voltage")  # amplifier output limit, V
# spool-end damping (eqs. 20-22)
P_END_AREA = PARAMS.add("end_area")  # A_s, m^2
P_END_VOLUME = PARAMS.add("end_volume")  # V_e at null, m^3
P_LEAK_CONDUCTANCE = PARAMS.add("leak_conductance")  # K of the clearance path supply -> end chamber, m^3/(s Pa)
P_DAMPING_ORIFICE_COEF = PARAMS.add("damping_orifice_coef")  # Cd A_o sqrt(2/rho) of one end-plug orifice
P_DAMPING_MODE = PARAMS.add("damping_mode")  # 0 quasi-static (seed eqs. 20-21), 1 compressible end chambers
P_CAVITATION_PRESSURE = PARAMS.add("cavitation_pressure")  # gauge pressure floor of the quasi-static end chambers, Pa
# piston load (eqs. 15-19)
P_PISTON_AREA = PARAMS.add("piston_area")
P_NEUTRAL_LENGTH = PARAMS.add("neutral_length")
P_LOAD_MASS = PARAMS.add("load_mass")
P_LOAD_DAMPING = PARAMS.add("load_damping")
P_LOAD_SPRING = PARAMS.add("load_spring")
P_MIN_VOLUME = PARAMS.add("min_volume")  # floor of every oil volume, m^3
# current command
P_CMD_TYPE = PARAMS.add("cmd_type")  # 0 staircase, 1 sine
P_SINE_OFFSET = PARAMS.add("sine_offset")
P_SINE_AMPLITUDE = PARAMS.add("sine_amplitude")
P_SINE_FREQUENCY = PARAMS.add("sine_frequency")
P_SINE_T0 = PARAMS.add("sine_t0")
P_N_STEPS = PARAMS.add("n_steps")
P_STEP_T = PARAMS.add("step_t", MAX_STEPS)
P_STEP_I = PARAMS.add("step_i", MAX_STEPS)

PARAM_SLICES: dict[str, slice] = PARAMS.slices
N_PARAMS = PARAMS.size
PARAM_NAMES = PARAMS.names


CMD_STEPS, CMD_SINE = 0, 1

# --- auxiliary outputs ------------------------------------------------------------
AUX_NAMES = (
    "current_command",   # A
    "amplifier_voltage",  # V
    "load_flow",         # A_p y' (the seed's QLD1), m^3/s
    "valve_flow",        # net valve flow into C1 (Q_V1 - Q_11), m^3/s
    "motor_force",       # K_f i, N
    "spring_force",      # -(k_pivot - k_mag) x, N
    "flow_force",        # N
    "damping_force",     # A_s (p_e2 - p_e1), the seed's T_dp / r (eq. 22), N
    "area_1", "area_2", "area_3", "area_4",  # metering areas A_C1..A_C4 (eqs. 10-11), m^2
    "flow_1", "flow_2", "flow_3", "flow_4",  # land flows P->C1, C1->T, C2->T, P->C2, m^3/s
    "load_pressure",     # p_C1 - p_C2, Pa
    "end_pressure_1", "end_pressure_2",  # spool-end chamber pressures acting on the spool, Pa gauge
)
N_AUX = len(AUX_NAMES)
(A_CMD, A_VOLT, A_QLOAD, A_QVALVE, A_FMOTOR, A_FSPRING, A_FFLOW, A_FDAMP,
 A_AREA1, A_AREA2, A_AREA3, A_AREA4, A_Q1, A_Q2, A_Q3, A_Q4, A_PL, A_PE1, A_PE2) = range(N_AUX)


def end_pressure_quasi_static(spool_velocity, supply_pressure, return_pressure, leak_conductance, orifice_coef,
                              end_area):
    """Spool-end chamber pressure with its oil taken incompressible (seed 002 eqs. 20-21).

    The chamber is fed from supply through the spool-sleeve clearance, K (p_s - p),
    receives the oil the spool displaces, A_s x', and drains to return through its
    end-plug orifice, c sign(p - p_r) sqrt|p - p_r| with c = Cd A_o sqrt(2/rho)
    (the seed's 96 A_o = 0.61 x 158 A_o).  With Q0 = K (p_s - p_r) + A_s x' and
    u = sqrt|p - p_r| the balance is K u^2 + c u - |Q0| = 0, so

        u = 2 |Q0| / (c + sqrt(c^2 + 4 K |Q0|)),   p = p_r + sign(Q0) u^2

    (the root written without cancellation).  Divided through by c it is the
    seed's eq. 20 with C_1 = K / c, C_12 = C_1 A_s / c, Z_1 = 2 p_s C_1^2,
    Z_2 = (p_s - p_r) C_1^2 and S_1 = sign(x' + K (p_s - p_r) / A_s), its x_1d
    standing for x'; the left chamber sees -x' (eq. 21).  Floats only: the
    model compiles this same function.  Pressures gauge, Pa.
    """
    q0 = leak_conductance * (supply_pressure - return_pressure) + end_area * spool_velocity
    a = abs(q0)
    u = 2.0 * a / (orifice_coef + math.sqrt(orifice_coef * orifice_coef + 4.0 * leak_conductance * a))
    return return_pressure + math.copysign(u * u, q0)


end_pressure_qs = _jit(end_pressure_quasi_static)


@_jit
def metering_area(gradient, opening, radial_clearance):
    """Seed 002 eq. 11: A = W sqrt(x_t^2 + c_r^2), the slot opening and the
    radial clearance as the two sides of the jet's throat (the clearance keeps a
    leakage area when the land overlaps)."""
    return gradient * math.sqrt(opening * opening + radial_clearance * radial_clearance)


@_jit
def current_command(t, p):
    """The commanded coil current at time t (staircase or sine)."""
    if p[P_CMD_TYPE] > 0.5:
        t0 = p[P_SINE_T0]
        if t < t0:
            return p[P_SINE_OFFSET]
        return p[P_SINE_OFFSET] + p[P_SINE_AMPLITUDE] * math.sin(2.0 * math.pi * p[P_SINE_FREQUENCY] * (t - t0))
    n = int(p[P_N_STEPS])
    level = 0.0
    for k in range(n):
        if t >= p[P_STEP_T + k]:
            level = p[P_STEP_I + k]
        else:
            break
    return level


@_jit
def evaluate(t, y, p, dydt, aux, want_aux):
    """Derivatives of all states into dydt; with want_aux the diagnostics of AUX_NAMES."""
    i, x, v = y[Y_I], y[Y_X], y[Y_V]
    pe1, pe2, p1, p2 = y[Y_PE1], y[Y_PE2], y[Y_P1], y[Y_P2]
    yp, yd = y[Y_Y], y[Y_YD]
    ps, pr, patm = p[P_SUPPLY_PRESSURE], p[P_RETURN_PRESSURE], p[P_P_ATM]
    kor, dpt = p[P_ORIFICE_CONSTANT], p[P_DP_TRANSITION]
    beta0, xa, npoly = p[P_BULK_MODULUS], p[P_AIR_FRACTION], p[P_POLYTROPIC]
    vmin = p[P_MIN_VOLUME]

    # --- electrics (eq. 1) with the amplifier's voltage limit
    icmd = current_command(t, p)
    R, rp, kf = p[P_COIL_RESISTANCE], p[P_AMP_RESISTANCE], p[P_FORCE_CONSTANT]
    e = (R + rp) * icmd - rp * i
    vs = p[P_SUPPLY_VOLTAGE]
    if e > vs:
        e = vs
    elif e < -vs:
        e = -vs
    dydt[Y_I] = (e - R * i - kf * v) / p[P_COIL_INDUCTANCE]

    # --- metering lands (eqs. 10-14)
    w, cr, cd = p[P_AREA_GRADIENT], p[P_RADIAL_CLEARANCE], p[P_DISCHARGE_COEFFICIENT]
    a1 = metering_area(w, edge_opening(x, -p[P_UNDERLAP_1]), cr)    # P -> C1, opens for +x
    a2 = metering_area(w, edge_opening(-x, -p[P_UNDERLAP_2]), cr)   # C1 -> T, opens for -x
    a3 = metering_area(w, edge_opening(x, -p[P_UNDERLAP_3]), cr)    # C2 -> T, opens for +x
    a4 = metering_area(w, edge_opening(-x, -p[P_UNDERLAP_4]), cr)   # P -> C2, opens for -x
    dp1, dp2, dp3, dp4 = ps - p1, p1 - pr, p2 - pr, ps - p2
    q1 = orifice(cd * a1 * kor, dp1, dpt)
    q2 = orifice(cd * a2 * kor, dp2, dpt)
    q3 = orifice(cd * a3 * kor, dp3, dpt)
    q4 = orifice(cd * a4 * kor, dp4, dpt)

    # --- flow forces: each jet pulls its land shut
    kff = p[P_FLOW_FORCE_COEF]
    f_flow = -kff * (a1 * abs(dp1) + a3 * abs(dp3) - a2 * abs(dp2) - a4 * abs(dp4))

    # --- spool-end damping chambers (eqs. 20-22, differential form)
    As, Ve0 = p[P_END_AREA], p[P_END_VOLUME]
    kleak, cdo = p[P_LEAK_CONDUCTANCE], p[P_DAMPING_ORIFICE_COEF]
    ve1 = Ve0 - As * x
    ve2 = Ve0 + As * x
    if ve1 < vmin:
        ve1 = vmin
    if ve2 < vmin:
        ve2 = vmin
    if p[P_DAMPING_MODE] > 0.5:
        dpe = p[P_DP_TRANSITION_END]
        qo1 = orifice(cdo, pe1 - pr, dpe)
        qo2 = orifice(cdo, pe2 - pr, dpe)
        dydt[Y_PE1] = bulk_modulus_at(pe1 + patm, beta0, xa, patm, npoly) / ve1 * (kleak * (ps - pe1) - qo1 + As * v)
        dydt[Y_PE2] = bulk_modulus_at(pe2 + patm, beta0, xa, patm, npoly) / ve2 * (kleak * (ps - pe2) - qo2 - As * v)
    else:
        # incompressible end chambers: the seed's closed form, held above the cavitation pressure
        pcav = p[P_CAVITATION_PRESSURE]
        pe1 = end_pressure_qs(v, ps, pr, kleak, cdo, As)
        pe2 = end_pressure_qs(-v, ps, pr, kleak, cdo, As)
        if pe1 < pcav:
            pe1 = pcav
        if pe2 < pcav:
            pe2 = pcav
        dydt[Y_PE1] = 0.0
        dydt[Y_PE2] = 0.0
    f_damp = As * (pe2 - pe1)

    # --- armature + spool (eqs. 2-4)
    f_motor = kf * i
    f_spring = -p[P_NET_STIFFNESS] * x
    dydt[Y_X] = v
    dydt[Y_V] = (f_motor + f_spring - p[P_VISCOUS_DAMPING] * v + f_flow + f_damp) / p[P_MOVING_MASS]

    # --- load chambers and piston (eqs. 15-19)
    ap, lp = p[P_PISTON_AREA], p[P_NEUTRAL_LENGTH]
    v1 = ap * (lp + yp)
    v2 = ap * (lp - yp)
    if v1 < vmin:
        v1 = vmin
    if v2 < vmin:
        v2 = vmin
    qload = ap * yd
    dydt[Y_P1] = bulk_modulus_at(p1 + patm, beta0, xa, patm, npoly) / v1 * (q1 - q2 - qload)
    dydt[Y_P2] = bulk_modulus_at(p2 + patm, beta0, xa, patm, npoly) / v2 * (q4 - q3 + qload)
    dydt[Y_Y] = yd
    dydt[Y_YD] = ((p1 - p2) * ap - p[P_LOAD_DAMPING] * yd - p[P_LOAD_SPRING] * yp) / p[P_LOAD_MASS]

    if want_aux:
        aux[A_CMD] = icmd
        aux[A_VOLT] = e
        aux[A_QLOAD] = qload
        aux[A_QVALVE] = q1 - q2
        aux[A_FMOTOR] = f_motor
        aux[A_FSPRING] = f_spring
        aux[A_FFLOW] = f_flow
        aux[A_FDAMP] = f_damp
        aux[A_AREA1] = a1
        aux[A_AREA2] = a2
        aux[A_AREA3] = a3
        aux[A_AREA4] = a4
        aux[A_Q1] = q1
        aux[A_Q2] = q2
        aux[A_Q3] = q3
        aux[A_Q4] = q4
        aux[A_PL] = p1 - p2
        aux[A_PE1] = pe1
        aux[A_PE2] = pe2


@rhs_function
def rhs(t, y, p, dydt):
    """The solver's right-hand side: :func:`evaluate` without diagnostics."""
    evaluate(t, y, p, dydt, dydt, False)


@_jit
def outputs(t, y, p, aux_out):
    """Diagnostics at every output row: t (n,), y (n, N_STATES) -> aux_out (n, N_AUX)."""
    d = y[0].copy()
    a = aux_out[0].copy()
    for k in range(t.shape[0]):
        evaluate(t[k], y[k], p, d, a, True)
        aux_out[k, :] = a
