"""Index layout of the servo-actuator channel's state and parameter vectors.

The compiled right-hand side works on flat float64 arrays; these module-level
integer constants name their slots (numba freezes module globals at compile
time, so using them costs nothing).  The Python side
(:mod:`hydroservo.simulation.channel`) fills the parameter vector from a design
file by the same names, so the two cannot disagree.

The hydraulic block of a channel (``H_*``, offsets from ``hyd0``) is the part
the six-jack platform will reuse: it needs a leg position and velocity from
outside and returns the actuator force.
"""

from __future__ import annotations

# --- state vector of one channel ------------------------------------------------
STATE_NAMES = (
    "x",        # piston position from full retraction, m
    "v",        # piston velocity, m/s
    "p1",       # cap chamber pressure (the part trapped by the cushion spear), Pa
    "p2",       # rod chamber pressure, Pa
    "p1l",      # cap port / line node pressure, Pa
    "p2l",      # rod port / line node pressure, Pa
    "xv",       # spool position, fraction of full stroke
    "vv",       # spool velocity, 1/s
    "z",        # LuGre bristle deflection, m
    "lead",     # lead-compensator state, valve command units
    "hyst",     # hysteresis (play operator) output, fraction of rated current
    "ps",       # supply pressure at the valve, Pa
    "m_in",     # oil mass that entered the actuator's nodes, kg (bookkeeping)
    "m_out",    # oil mass that left them, kg (bookkeeping)
    "vdem",     # velocity demand integrated by the acceleration servo (seed 000 §6.7), m/s
    "dpf",      # low-passed load force of the dynamic pressure feedback (seed 000 eq. 6.23), N
    "coil",     # torque-motor coil current, fraction of rated current (seed 000 §2.3.5, §6.7; Table 5.1 coil)
    "lead2",    # second lead stage's state (seed 000 eq. 6.21: a double lead), valve command units
    "acf",      # low-passed piston velocity of the acceleration feedback (seed 000 §6.2), m/s
    "osc",      # low-passed load force of the oil-stiffness compensation (seed 000 eq. 6.19), N
    # states of the analog command filter (seed 000 §6.7: fifth-order elliptic filters on the computer
    # outputs), controllable canonical form of scipy.signal.tf2ss, at most MAX_FILTER of them
    "cf0", "cf1", "cf2", "cf3", "cf4", "cf5", "cf6",
)
N_STATES = len(STATE_NAMES)
for _i, _n in enumerate(STATE_NAMES):
    globals()["Y_" + _n.upper()] = _i
Y_X: int
Y_V: int
Y_P1: int
Y_P2: int
Y_P1L: int
Y_P2L: int
Y_XV: int
Y_VV: int
Y_Z: int
Y_LEAD: int
Y_HYST: int
Y_PS: int
Y_M_IN: int
Y_M_OUT: int
Y_VDEM: int
Y_DPF: int
Y_COIL: int
Y_LEAD2: int
Y_ACF: int
Y_OSC: int
Y_CF0: int
#: Largest order of the command filter.
MAX_FILTER = 7

#: Largest number of orifice-profile segments per cushion.
MAX_SEGMENTS = 40
#: Largest number of rows of a command or force time series.
MAX_TABLE = 4000
#: Largest number of sine components of a transducer-noise signal.
MAX_NOISE = 32

# --- parameter vector -----------------------------------------------------------
# (name, length).  Lengths > 1 are arrays stored inline.
_PARAMS = (
    # geometry
    ("area_cap", 1), ("area_rod", 1),              # A1, A2 (annulus)
    ("area_cap_cushion", 1), ("area_rod_cushion", 1),  # areas trapped by the spears (= A when no cushion)
    ("stroke", 1),
    ("cushion_len_cap", 1), ("cushion_len_rod", 1),
    ("vol_cap", 1), ("vol_rod", 1),                # chamber volumes at x = 0 (cap) / x = L (rod)
    ("vol_line_cap", 1), ("vol_line_rod", 1),      # port/line node volumes (floored)
    ("port_coef", 1),                              # chamber-port passage, orifice coefficient Cd A sqrt(2/rho)
    ("cushion_cd_coef", 1),                        # Cd sqrt(2/rho) of the cushion orifice
    ("check_coef", 1),                             # cushion check valve (free inflow) coefficient
    ("meter_coef_cap", 1), ("meter_coef_rod", 1),  # cushion metering orifices (parallel to the spears), Cd A sqrt(2/rho)
    # cam-operated deceleration valves (seed 000 §1.3) in the exhaust of each port: range before the
    # cushion entry over which they close (0: none) and their resistance 1/c^2 when closed
    ("decel_range_cap", 1), ("decel_r_cap", 1), ("decel_range_rod", 1), ("decel_r_rod", 1),
    ("n_seg_cap", 1), ("seg_cap", 4 * MAX_SEGMENTS),   # (length, a0, a1, a2) per segment
    ("n_seg_rod", 1), ("seg_rod", 4 * MAX_SEGMENTS),
    # fluid
    ("bulk_modulus", 1), ("air_fraction", 1), ("p_atm", 1), ("polytropic", 1), ("density", 1),
    # servovalve
    ("k_land", 1),                  # P->A edge coefficient at full opening: q = k o sqrt(dp)
    ("port_ratio", 1),              # B-side edge area / A-side edge area
    ("lap_pa", 1), ("lap_at", 1), ("lap_pb", 1), ("lap_bt", 1),  # fractions of full stroke
    ("leak_coef", 1),               # laminar null-leakage conductance of each edge, m^3/(s Pa)
    ("dp_transition", 1),           # orifice regularisation pressure of the metering edges and spears
    ("dp_transition_port", 1),      # the same for the open port passages (nearly lossless)
    ("valve_wn", 1), ("valve_zeta", 1),
    ("threshold", 1), ("hysteresis", 1), ("hyst_rate", 1),
    ("rated_current", 1), ("max_current", 1),
    # load and friction
    ("mass", 1), ("gravity_axial", 1),   # gravity component opposing extension, m/s^2
    ("spring_rate", 1), ("spring_x0", 1), ("damping", 1),
    ("force_const", 1),
    ("n_force_table", 1), ("force_table_t", MAX_TABLE), ("force_table_f", MAX_TABLE),
    ("friction_model", 1),          # 0 smooth Stribeck, 1 LuGre
    ("coulomb", 1), ("stiction", 1), ("stribeck_velocity", 1), ("viscous", 1),
    ("friction_vel_eps", 1), ("lugre_sigma0", 1), ("lugre_sigma1", 1),
    ("stop_stiffness", 1), ("stop_damping", 1),    # cap-end (retracted) stop contact
    ("stop_stiffness_rod", 1), ("stop_damping_rod", 1),  # rod-end (extended) stop contact
    # leakage, relief and anti-cavitation valves
    ("leak_int", 1), ("leak_ext_cap", 1), ("leak_ext_rod", 1),
    ("relief_pressure", 1), ("relief_coef", 1),
    ("anticav_crack", 1), ("anticav_coef", 1),
    ("cavitation", 1), ("cavitation_floor", 1),  # void model on (1) / off (0); its floor, gauge Pa
    ("smooth_band", 1),             # pressure band of the smoothed valve characteristics
    # supply
    ("supply_mode", 1),             # 0 constant pressure, 1 pump + accumulator
    ("supply_pressure", 1), ("return_pressure", 1),
    ("pump_flow", 1), ("pump_comp_pressure", 1), ("pump_band", 1),
    ("acc_gas_volume", 1), ("acc_precharge", 1), ("acc_polytropic", 1), ("supply_line_volume", 1),
    # controller
    ("control_mode", 1),            # 0 open-loop current, 1 position loop, 2 acceleration servo
    ("closed_loop_mode", 1),        # the design's closed loop (1 or 2), for scenarios that close it
    ("kv", 1), ("k3", 1), ("kacc", 1), ("kforce", 1), ("force_ref", 1),
    # acceleration servo (seed 000 §6.7, eqs. 6.33-6.34): d(vdem)/dt = a_c + w0^2 (x_c - x)
    # + 2 zeta w0 (k3 v_c - v), with back-calculation of the current limit at aw_rate
    ("w0sq", 1), ("k1d", 1), ("aw_rate", 1),
    # dynamic pressure feedback (seed 000 eq. 6.23): velocity demand less kdpf (F - dpf), dpf the load
    # force low-passed with time constant dpf_tau (0: off), i.e. kdpf F tau s / (1 + tau s)
    ("kdpf", 1), ("dpf_tau", 1),
    # acceleration feedback (seed 000 §6.2): velocity demand less kacf a_m, a_m = (v - acf) / acf_tau the
    # piston acceleration through the accelerometer's first-order bandwidth (acf_tau 0: off)
    ("kacf", 1), ("acf_tau", 1),
    # oil-stiffness compensation (seed 000 eq. 6.19, H_c1 = s / (K_v C_o)): velocity demand plus
    # kosc dF/dt, through a first-order roll-off, kosc (F - osc) / osc_tau (osc_tau 0: off)
    ("kosc", 1), ("osc_tau", 1),
    # servo amplifier and torque-motor coil: the coil current lags the amplifier's demand with time
    # constant coil_tau (0: an ideal current source, the current feedback of seed 000 §6.7; L / R with
    # a voltage amplifier, no current feedback; 1 / w_c for a current loop of finite bandwidth w_c)
    ("coil_tau", 1),
    # noise sources (seed 000 §7.1 noise tests): position and port-pressure transducer noise, each a
    # multisine sum a_k cos(w_k t + phi_k) of noise_n components stored as (a, w, phi) rows, in what
    # the controller reads; supply pulsation pulse_amp sin(pulse_w t) on a constant supply pressure
    ("noise_n", 1), ("noise_x", 3 * MAX_NOISE), ("noise_p1", 3 * MAX_NOISE), ("noise_p2", 3 * MAX_NOISE),
    ("pulse_amp", 1), ("pulse_w", 1),
    # command filter (seed 000 §6.7): the loop sees c0 = C xf, with dxf/dt = A xf + B u(t) for the
    # raw command u; c1, c2, c3 its derivatives (C A^k xf plus the feed-through of u and its rates)
    ("cf_n", 1), ("cf_a", MAX_FILTER * MAX_FILTER), ("cf_b", MAX_FILTER), ("cf_c", MAX_FILTER),
    ("cf_ca", MAX_FILTER), ("cf_ca2", MAX_FILTER), ("cf_ca3", MAX_FILTER),
    ("cf_cb", 1), ("cf_cab", 1), ("cf_ca2b", 1),
    ("ps_column", 1),               # 1 while df/dt asks the Jacobian for the supply pressure's column (the ripple)
    ("valve_velocity_gain", 1),     # no-load velocity per unit spool opening (for the loop scaling)
    ("lead_tz", 1), ("lead_tp", 1),
    ("lead2_tz", 1), ("lead2_tp", 1),   # the second stage of the double lead (seed 000 eq. 6.21; tp 0: none)
    # command
    ("cmd_type", 1),                # 0 constant, 1 step, 2 ramp, 3 sine, 4 chirp, 5 table, 6 external
    ("cmd_offset", 1), ("cmd_amplitude", 1), ("cmd_t0", 1), ("cmd_f0", 1), ("cmd_f1", 1),
    ("cmd_duration", 1), ("cmd_fade", 1),
    ("n_cmd_table", 1), ("cmd_table_t", MAX_TABLE), ("cmd_table_x", MAX_TABLE),
    # external command (cmd_type 6): value in cmd_offset, its rate and acceleration here; written
    # by a model that couples channels (the six-leg platform computes each leg's command)
    ("cmd_ext_vel", 1), ("cmd_ext_acc", 1),
    # power failure (seed 000 §1.3): from pf_time the servovalve loses its current (spool to its
    # mechanical bias), a solenoid valve joins the rod port to supply and the cap port drains to
    # return through a metering orifice; the pump stops (accumulators carry the supply)
    ("pf_time", 1), ("pf_bias", 1), ("solenoid_coef", 1), ("meter_coef", 1),
    # the solver integrates only the active states (see channel_model.rhs): their indices,
    # and scratch space for the full state, its derivative and the full Jacobian
    ("n_active", 1), ("active", N_STATES), ("bookkeeping", 1),
    ("y_full", N_STATES), ("d_full", N_STATES), ("j_full", N_STATES * N_STATES),
    ("chain_g", N_STATES),          # scratch: the demand's slopes carried down the controller chain
)

PARAM_SLICES: dict[str, slice] = {}
_off = 0
for _name, _len in _PARAMS:
    PARAM_SLICES[_name] = slice(_off, _off + _len)
    globals()["P_" + _name.upper()] = _off
    _off += _len
N_PARAMS = _off

#: command types
CMD_CONST, CMD_STEP, CMD_RAMP, CMD_SINE, CMD_CHIRP, CMD_TABLE, CMD_EXTERNAL = range(7)
#: controller modes
CTRL_OPEN_LOOP, CTRL_POSITION, CTRL_ACCEL = 0, 1, 2
#: friction models
FRICTION_STRIBECK, FRICTION_LUGRE = 0, 1

# --- auxiliary outputs (diagnostics evaluated at the output samples) -----------
AUX_NAMES = (
    "acceleration", "command", "command_velocity", "command_acceleration", "current", "spool",
    "force_hydraulic", "force_friction", "force_stop", "force_load",
    "flow_cap", "flow_rod", "flow_supply", "flow_return",
    "cushion_area_cap", "cushion_area_rod", "cushion_flow_cap", "cushion_flow_rod",
    "leak_flow", "relief_flow", "anticav_flow", "oil_mass", "void_volume",
)

#: switching functions of the channel model (channel_model._events_full): cushion entries (2),
#: end stops (2), spool limits (2), lap edges (4), spear segment boundaries (2), cavitation
#: floors of the four oil nodes (4)
N_EVENTS = 16
#: the lap-edge switching functions among them (the platform may switch these off)
EVENTS_LAP = (6, 10)
N_AUX = len(AUX_NAMES)
for _i, _n in enumerate(AUX_NAMES):
    globals()["A_" + _n.upper()] = _i
