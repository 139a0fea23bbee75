"""Index layout of the coupled six-leg platform model's state and parameter vectors.

State ``y`` (length ``nhead + 6 nh``; ``nhead`` = 12, or 13 with a shared power unit)::

    y[0:6]    pose q = [x, y, z, roll, pitch, yaw] (m, rad), as in platform.kinematics
    y[6:12]   pose rates dq/dt (m/s, Euler-angle rates rad/s)
    y[12]     with a pump-and-accumulator supply: the pressure of the one supply node the six
              legs share (seed 000 §1, §2.1: one power unit for the motion system)
    y[nhead + i nh + k]   hydraulic state k of leg i: channel state index HYD[k]
                       (p1, p2, p1l, p2l, xv, vv and, where the design uses them, z, lead, hyst)

The head (pose, rates, supply) couples to every leg and the legs only to the head:
the Jacobian keeps its arrow shape with the supply node in the head.

A leg's piston position and velocity are not states: they follow from the pose
(x_i = L_i(q) - L_min,i, v_i = dL_i/dt), which is what couples the six channels
through the rigid payload.

Parameter vector ``p``: a fixed header (the ``PP_*`` slots below), then six
channel parameter blocks of ``layout.N_PARAMS`` each (offset ``PP_CHAN0 + i N_PARAMS``),
then the pose-command table (offset in ``PP_TABLE_OFF``).  Channel blocks are the
single-channel model's own vectors (simulation.layout), so every component
equation is the channel model's; only the mechanical part differs (the leg
sees a unit mass and no load of its own, so the channel's "acceleration" is
the actuator's net force on the leg, see dynamics_model).
"""

from __future__ import annotations

from hydroservo.simulation import layout as CL

N_LEGS = 6
N_BODY = 12
#: index of the shared supply-node pressure when the legs have a pump-and-accumulator supply
Y_SUPPLY = N_BODY

#: pose-command kinds
PCMD_CONST, PCMD_STEP, PCMD_SINE, PCMD_CHIRP, PCMD_TABLE = 0, 1, 3, 4, 5
#: largest number of hydraulic states per leg (every channel state except x, v, ps, m_in, m_out)
MAX_HYD = 15
#: degree of the Chebyshev series of the legs' lengths along a waveform command
CHEB_DEG = 24

_HEADER = (
    ("base", 18), ("top", 18), ("neutral_height", 1),
    ("mass", 1), ("cg", 3), ("inertia", 9), ("gravity", 1),   # rigid body incl. the rods (about cg, platform axes)
    ("minv_body", 36),     # inverse of the (constant) body-frame mass matrix of the Newton-Euler equations
    ("lmin", N_LEGS),
    ("leg_bias", N_LEGS),  # position transducers' zero error: each loop holds its leg this much short (legs.scatter)
    ("nh", 1), ("hyd", MAX_HYD),
    ("nhead", 1),          # 12, or 13 with the shared supply node y[Y_SUPPLY]
    # pose command: q_c(t) = q0 + amp * s(t) with the channel's waveform s (unit amplitude) per axis
    ("cmd_kind", 1), ("cmd_q0", 6), ("cmd_amp", 6), ("cmd_t0", 1), ("cmd_f0", 1), ("cmd_f1", 1),
    ("cmd_duration", 1), ("cmd_fade", 1),
    ("n_table", 1), ("table_off", 1),     # table rows: t, q(6), dq(6), ddq(6) -> 19 columns, row-major
    ("events_on", 1),
    ("cmd_cached", 1),     # 1: the legs' commands of a constant pose command are already in their blocks
    ("last_t", 1), ("last_n", 1), ("last_y", N_BODY + 1 + 6 * MAX_HYD),   # the point of the last rhs call
    # a waveform command moves the pose along one line q0 + amp s: each leg's length as a
    # Chebyshev series in s on [-1, 1] (with its first and second derivatives)
    ("cheb_on", 1), ("cheb", 3 * N_LEGS * (CHEB_DEG + 1)),
    # scratch
    ("force", N_LEGS), ("scratch", 2600),
)

PP: dict[str, int] = {}
_off = 0
for _name, _len in _HEADER:
    PP[_name] = _off
    globals()["PP_" + _name.upper()] = _off
    _off += _len
PP_CHAN0 = _off
#: scratch workspaces (views carved by dynamics_model.workspace): one per simultaneous use
WS_SIZE = 520
N_WS = 5
HEADER_SIZE = _off
CHAN_SIZE = CL.N_PARAMS
TABLE_COLS = 19

PP_BASE: int
PP_TOP: int
PP_NEUTRAL_HEIGHT: int
PP_MASS: int
PP_CG: int
PP_INERTIA: int
PP_GRAVITY: int
PP_LMIN: int
PP_NH: int
PP_HYD: int
PP_NHEAD: int
PP_CMD_KIND: int
PP_CMD_Q0: int
PP_CMD_AMP: int
PP_CMD_T0: int
PP_CMD_F0: int
PP_CMD_F1: int
PP_CMD_DURATION: int
PP_CMD_FADE: int
PP_N_TABLE: int
PP_TABLE_OFF: int
PP_EVENTS_ON: int
PP_MINV_BODY: int
PP_CMD_CACHED: int
PP_LAST_T: int
PP_LAST_N: int
PP_LAST_Y: int
PP_CHEB_ON: int
PP_CHEB: int
PP_FORCE: int
PP_SCRATCH: int

#: switching functions per leg (the channel model's)
EVENTS_PER_LEG = CL.N_EVENTS

#: diagnostics per output row, platform part (then per leg: LEG_AUX_NAMES)
AUX_NAMES = (
    "ax", "ay", "az", "alpha_x", "alpha_y", "alpha_z",          # origin acceleration, angular acceleration (base frame)
    "cmd_x", "cmd_y", "cmd_z", "cmd_roll", "cmd_pitch", "cmd_yaw",
)
LEG_AUX_NAMES = ("length", "velocity", "force", "command", "current", "spool", "force_friction", "cushion_area_cap",
                 "cushion_area_rod", "flow_supply")
N_AUX = len(AUX_NAMES) + N_LEGS * len(LEG_AUX_NAMES)
