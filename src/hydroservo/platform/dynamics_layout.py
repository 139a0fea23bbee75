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

Parameter vector ``p``: a fixed header (the ``PP_*`` parameter slots below, then the ``PW_*``
work area the model functions write), then six channel parameter blocks of ``layout.N_PARAMS`` each (offset ``PP_CHAN0 + i N_PARAMS``),
then the pose-command table (offset in ``PP_TABLE_OFF``).  Channel blocks are the
single-channel model's own vectors (simulation.layout), so every component
equation is the channel model's; only the mechanical part differs (the leg
sees a unit mass and no load of its own, so the channel's "acceleration" is
the actuator's net force on the leg, see dynamics_model).
"""

from __future__ import annotations

from hydroservo.simulation import layout as CL
from hydroservo.simulation.slots import Slots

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

HEADER = Slots()
PP_BASE = HEADER.add("base", 18)
PP_TOP = HEADER.add("top", 18)
PP_NEUTRAL_HEIGHT = HEADER.add("neutral_height")
PP_MASS = HEADER.add("mass")
PP_CG = HEADER.add("cg", 3)
PP_INERTIA = HEADER.add("inertia", 9)
PP_GRAVITY = HEADER.add("gravity")  # rigid body incl. the rods (about cg, platform axes)
PP_MINV_BODY = HEADER.add("minv_body", 36)  # inverse of the (constant) body-frame mass matrix of the Newton-Euler equations
PP_LMIN = HEADER.add("lmin", N_LEGS)
PP_LEG_BIAS = HEADER.add("leg_bias", N_LEGS)  # position transducers' zero error: each loop holds its leg this much short (legs.scatter)
PP_NH = HEADER.add("nh")
PP_HYD = HEADER.add("hyd", MAX_HYD)
PP_NHEAD = HEADER.add("nhead")  # 12, or 13 with the shared supply node y[Y_SUPPLY]
# pose command: q_c(t) = q0 + amp * s(t) with the channel's waveform s (unit amplitude) per axis
PP_CMD_KIND = HEADER.add("cmd_kind")
PP_CMD_Q0 = HEADER.add("cmd_q0", 6)
PP_CMD_AMP = HEADER.add("cmd_amp", 6)
PP_CMD_T0 = HEADER.add("cmd_t0")
PP_CMD_F0 = HEADER.add("cmd_f0")
PP_CMD_F1 = HEADER.add("cmd_f1")
PP_CMD_DURATION = HEADER.add("cmd_duration")
PP_CMD_FADE = HEADER.add("cmd_fade")
PP_N_TABLE = HEADER.add("n_table")
PP_TABLE_OFF = HEADER.add("table_off")  # table rows: t, q(6), dq(6), ddq(6) -> 19 columns, row-major
PP_EVENTS_ON = HEADER.add("events_on")
# a waveform command moves the pose along one line q0 + amp s: each leg's length as a
# Chebyshev series in s on [-1, 1] (with its first and second derivatives)
PP_CHEB_ON = HEADER.add("cheb_on")
PP_CHEB = HEADER.add("cheb", 3 * N_LEGS * (CHEB_DEG + 1))
PP: dict[str, int] = {name: sl.start for name, sl in HEADER.slices.items()}
#: the header's parameters end here: the model functions read them and never write them
HEADER_INPUTS = HEADER.size

# the header's work area (what the model functions write): caches of the last call, the legs'
# forces, scratch workspaces
HEADER_WORK = Slots(start=HEADER_INPUTS)
PW_CMD_CACHED = HEADER_WORK.add("cmd_cached")  # 1: the legs' commands of a constant pose command are already in their blocks
PW_LAST_T = HEADER_WORK.add("last_t")
PW_LAST_N = HEADER_WORK.add("last_n")
PW_LAST_Y = HEADER_WORK.add("last_y", N_BODY + 1 + 6 * MAX_HYD)  # the point of the last rhs call
PW_FORCE = HEADER_WORK.add("force", N_LEGS)  # the legs' forces at the last rhs call
PW_SCRATCH = HEADER_WORK.add("scratch", 2600)
PP_CHAN0 = HEADER_WORK.size
#: scratch workspaces (views carved by dynamics_model.workspace): one per simultaneous use
WS_SIZE = 520
N_WS = 5
HEADER_SIZE = HEADER_WORK.size
CHAN_SIZE = CL.N_PARAMS
TABLE_COLS = 19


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
