"""Compiled equations of the six-leg platform: rigid payload + six servo-actuator channels.

Mechanics (Newton-Euler of one rigid body, e.g. Greenwood, *Principles of Dynamics*,
2nd ed., ch. 7; the Gough-Stewart form of Dasgupta & Mruthyunjaya, Mech. Mach. Theory
33 (1998) 1135): with the origin acceleration ``a``, the angular acceleration ``alpha``
(base frame), the cg offset ``r_c = R c`` and the inertia about the cg ``I_w = R I R^T``::

    m a - m [r_c]x alpha                       = F - m w x (w x r_c)
    m [r_c]x a + (I_w - m [r_c]x [r_c]x) alpha = M_O - w x (I_w w) - m r_c x (w x (w x r_c))

where ``F = sum f_i n_i + m g`` and ``M_O = sum r_i x f_i n_i + r_c x m g`` (leg force
``f_i`` along the leg unit vector ``n_i`` at the upper joint ``r_i = R a_i``).  The pose
is integrated in Euler angles: ``alpha = E ddq_ang + (rate products)``
(platform.kinematics.angular_acceleration).  Assumptions: rigid base and payload,
point joints; each actuator's rod and piston are point masses at its upper joint
(folded into the rigid body when the model is built, platform.dynamics); the
tube's own rotation about the base joint is neglected.

Hydraulics: each leg is the single-channel model (simulation.channel_model.evaluate,
the same compiled function ``hydroservo simulate`` uses) with its piston position and
velocity set from the pose, its command from the pose command through the inverse
kinematics, and a unit moving mass and no load of its own, so that the channel's
"acceleration" output is the actuator's net axial force on the leg:
``f_i = f_hydraulic - f_friction + f_stop``.
"""

# Module length: the platform's right-hand side, Jacobian, df/dt and switching functions inline
# each other and the channel model (inline="always"); they are compiled as one kernel family.

from __future__ import annotations

import math

import numba as nb
import numpy as np

from hydroservo.platform import dynamics_layout as D
from hydroservo.simulation import channel_model as CM
from hydroservo.simulation import layout as CL
from hydroservo.simulation.solver_types import dfdt_function, events_function, jac_function, rhs_function

# The model functions allocate nothing: compiled without numba's reference-counting runtime
# (solver_types: allocation_free), their array views cost nothing.  `outputs` allocates.
_jit = nb.njit(cache=True, error_model="numpy", _nrt=False)
_jit_alloc = nb.njit(cache=True, error_model="numpy")
# helpers that return a view of p are inlined (without the runtime a view cannot be returned)
_jit_view = nb.njit(cache=True, error_model="numpy", _nrt=False, inline="always")

NB = D.N_BODY
CS = D.CHAN_SIZE


@_jit
def euler_rates(q, qd, E, w, alpha_rates):
    """E (w = E dq_ang), w and the rate-product part of alpha (platform.kinematics)."""
    cp, sp = math.cos(q[4]), math.sin(q[4])
    cy, sy = math.cos(q[5]), math.sin(q[5])
    E[3 * 0 + 0], E[3 * 0 + 1], E[3 * 0 + 2] = cy * cp, -sy, 0.0
    E[3 * 1 + 0], E[3 * 1 + 1], E[3 * 1 + 2] = sy * cp, cy, 0.0
    E[3 * 2 + 0], E[3 * 2 + 1], E[3 * 2 + 2] = -sp, 0.0, 1.0
    dr, dp, dy = qd[3], qd[4], qd[5]
    for k in range(3):
        w[k] = E[3 * k + 0] * dr + E[3 * k + 1] * dp + E[3 * k + 2] * dy
    # alpha_rates = dp (w_yaw x e2) + dr ((w_yaw + dp e2) x e1),  w_yaw = dy e3
    wy0, wy1, wy2 = dy * E[3 * 0 + 2], dy * E[3 * 1 + 2], dy * E[3 * 2 + 2]
    e20, e21, e22 = E[3 * 0 + 1], E[3 * 1 + 1], E[3 * 2 + 1]
    e10, e11, e12 = E[3 * 0 + 0], E[3 * 1 + 0], E[3 * 2 + 0]
    u0, u1, u2 = wy0 + dp * e20, wy1 + dp * e21, wy2 + dp * e22
    alpha_rates[0] = dp * (wy1 * e22 - wy2 * e21) + dr * (u1 * e12 - u2 * e11)
    alpha_rates[1] = dp * (wy2 * e20 - wy0 * e22) + dr * (u2 * e10 - u0 * e12)
    alpha_rates[2] = dp * (wy0 * e21 - wy1 * e20) + dr * (u0 * e11 - u1 * e10)


# --- workspaces -------------------------------------------------------------------------
# Small arrays live in the scratch part of p (views, no allocation inside the solver's loop).
_R, _r, _n, _L, _LD, _E, _W, _AR = 0, 9, 27, 45, 51, 57, 66, 69          # geometry
_B, _BB, _COL, _ZERO = 165, 171, 177, 183  # body
_QC, _QDC, _QDDC, _LC, _LDC, _LDDC, _AL = 186, 192, 198, 204, 210, 216, 222  # command
_G, _DV, _F, _FX, _FV, _QDD, _C, _QQ, _QV, _QDD2, _JB = 225, 261, 297, 303, 309, 315, 321, 357, 363, 369, 375  # jac
_AJ, _DB, _BBT, _OUT, _CQ, _Z3 = 447, 465, 471, 477, 483, 489   # jac: analytic translation columns
_VJ = 500   # geometry: upper-joint velocities v + w x r_i (18)
WS_MAIN, WS_CMD, WS_FD, WS_JAC = 0, 1, 2, 3


def workspace_array(p, k):
    """Workspace k of the scratch area in p (a view).  Python callers use this function;
    compiled code the inlined :data:`workspace` (without the runtime a view cannot be
    returned from a called function)."""
    o = D.PW_SCRATCH + k * D.WS_SIZE
    return p[o:o + D.WS_SIZE]


workspace = _jit_view(workspace_array)


@_jit
def leg_geometry(q, qd, p, ws):
    """Into workspace ws: R, upper-joint vectors r_i = R a_i, unit leg vectors n_i, lengths
    L_i, rates dL_i/dt, the joint velocities v + w x r_i, E, w and the rate part of alpha
    (platform.kinematics.leg_rates)."""
    R = ws[_R:_R + 9]
    r = ws[_r:_r + 18]
    n = ws[_n:_n + 18]
    L = ws[_L:_L + 6]
    Ld = ws[_LD:_LD + 6]
    E = ws[_E:_E + 9]
    w = ws[_W:_W + 3]
    euler_rates(q, qd, E, w, ws[_AR:_AR + 3])
    # R from the same sines and cosines (E already holds cy cp, sy cp, -sp, -sy, cy)
    cr, sr = math.cos(q[3]), math.sin(q[3])
    cy, sy = E[3 * 1 + 1], -E[3 * 0 + 1]
    sp = -E[3 * 2 + 0]
    cp = E[3 * 0 + 0] / cy if abs(cy) > 0.5 else E[3 * 1 + 0] / sy
    R[3 * 0 + 0] = cy * cp
    R[3 * 0 + 1] = cy * sp * sr - sy * cr
    R[3 * 0 + 2] = cy * sp * cr + sy * sr
    R[3 * 1 + 0] = sy * cp
    R[3 * 1 + 1] = sy * sp * sr + cy * cr
    R[3 * 1 + 2] = sy * sp * cr - cy * sr
    R[3 * 2 + 0] = -sp
    R[3 * 2 + 1] = cp * sr
    R[3 * 2 + 2] = cp * cr
    base = p[D.PP_BASE:D.PP_BASE + 18]
    top = p[D.PP_TOP:D.PP_TOP + 18]
    px, py, pz = q[0], q[1], p[D.PP_NEUTRAL_HEIGHT] + q[2]
    for i in range(6):
        a0, a1, a2 = top[3 * i], top[3 * i + 1], top[3 * i + 2]
        for k in range(3):
            r[3 * i + k] = R[3 * k + 0] * a0 + R[3 * k + 1] * a1 + R[3 * k + 2] * a2
        l0 = px + r[3 * i + 0] - base[3 * i]
        l1 = py + r[3 * i + 1] - base[3 * i + 1]
        l2 = pz + r[3 * i + 2] - base[3 * i + 2]
        ln = math.sqrt(l0 * l0 + l1 * l1 + l2 * l2)
        L[i] = ln
        n[3 * i + 0], n[3 * i + 1], n[3 * i + 2] = l0 / ln, l1 / ln, l2 / ln
        # joint velocity v + w x r
        vj0 = qd[0] + w[1] * r[3 * i + 2] - w[2] * r[3 * i + 1]
        vj1 = qd[1] + w[2] * r[3 * i + 0] - w[0] * r[3 * i + 2]
        vj2 = qd[2] + w[0] * r[3 * i + 1] - w[1] * r[3 * i + 0]
        ws[_VJ + 3 * i], ws[_VJ + 3 * i + 1], ws[_VJ + 3 * i + 2] = vj0, vj1, vj2
        Ld[i] = n[3 * i + 0] * vj0 + n[3 * i + 1] * vj1 + n[3 * i + 2] * vj2


@_jit
def leg_accelerations(q, qd, qdd, p, ws):
    """Leg lengths, rates and accelerations (ws[_LC], [_LDC], [_LDDC]) for a pose trajectory
    point: the inverse kinematics of the command (platform.kinematics.leg_rates)."""
    leg_geometry(q, qd, p, ws)
    r = ws[_r:_r + 18]
    n = ws[_n:_n + 18]
    E = ws[_E:_E + 9]
    w = ws[_W:_W + 3]
    ar = ws[_AR:_AR + 3]
    Lc = ws[_L:_L + 6]
    Ldc = ws[_LD:_LD + 6]
    Lddc = ws[_LDDC:_LDDC + 6]
    al = ws[_AL:_AL + 3]
    for k in range(3):
        al[k] = E[3 * k + 0] * qdd[3] + E[3 * k + 1] * qdd[4] + E[3 * k + 2] * qdd[5] + ar[k]
    for i in range(6):
        ri = r[3 * i:3 * i + 3]
        vj0, vj1, vj2 = ws[_VJ + 3 * i], ws[_VJ + 3 * i + 1], ws[_VJ + 3 * i + 2]   # v + w x r (leg_geometry)
        # w x r = vj - v, w x (w x r), alpha x r
        wr0, wr1, wr2 = vj0 - qd[0], vj1 - qd[1], vj2 - qd[2]
        c0 = w[1] * wr2 - w[2] * wr1
        c1 = w[2] * wr0 - w[0] * wr2
        c2 = w[0] * wr1 - w[1] * wr0
        a0 = qdd[0] + al[1] * ri[2] - al[2] * ri[1] + c0
        a1 = qdd[1] + al[2] * ri[0] - al[0] * ri[2] + c1
        a2 = qdd[2] + al[0] * ri[1] - al[1] * ri[0] + c2
        ldot = Ldc[i]
        u0, u1, u2 = vj0 - ldot * n[3 * i + 0], vj1 - ldot * n[3 * i + 1], vj2 - ldot * n[3 * i + 2]
        Lddc[i] = n[3 * i + 0] * a0 + n[3 * i + 1] * a1 + n[3 * i + 2] * a2 + (u0 * u0 + u1 * u1 + u2 * u2) / Lc[i]


@_jit
def pose_command(t, p, qc, qdc, qddc):
    """The pose command at t: q0 + amp * s(t) with the channel model's waveform, or the
    table (rows t, q, dq, ddq: cubic Hermite in q and dq, linear in ddq)."""
    kind = int(p[D.PP_CMD_KIND])
    if kind == D.PCMD_TABLE:
        n = int(p[D.PP_N_TABLE])
        off = int(p[D.PP_TABLE_OFF])
        tab = p[off:off + n * D.TABLE_COLS]   # rows of TABLE_COLS: t, q, dq, ddq
        ts = tab[0::D.TABLE_COLS]
        j = np.searchsorted(ts, t) - 1
        if j < 0:
            j = 0
        if j > n - 2:
            j = n - 2
        span = ts[j + 1] - ts[j]
        f = (t - ts[j]) / span
        if f < 0.0:
            f = 0.0
        if f > 1.0:
            f = 1.0
        # pose: cubic Hermite through the tabulated pose and rate, so that pose and rate are
        # continuous and consistent (C1; no kink at every row for the velocity feed-forward);
        # acceleration: linear in the tabulated acceleration
        f2 = f * f
        f3 = f2 * f
        h00, h10, h01, h11 = 2 * f3 - 3 * f2 + 1.0, f3 - 2 * f2 + f, -2 * f3 + 3 * f2, f3 - f2
        d00, d10, d01, d11 = (6 * f2 - 6 * f) / span, 3 * f2 - 4 * f + 1.0, (-6 * f2 + 6 * f) / span, 3 * f2 - 2 * f
        for k in range(6):
            p0, p1 = tab[D.TABLE_COLS * (j) + 1 + k], tab[D.TABLE_COLS * (j + 1) + 1 + k]
            v0, v1 = tab[D.TABLE_COLS * (j) + 7 + k], tab[D.TABLE_COLS * (j + 1) + 7 + k]
            qc[k] = h00 * p0 + h10 * span * v0 + h01 * p1 + h11 * span * v1
            qdc[k] = d00 * p0 + d10 * v0 + d01 * p1 + d11 * v1
            qddc[k] = tab[D.TABLE_COLS * (j) + 13 + k] + f * (tab[D.TABLE_COLS * (j + 1) + 13 + k] - tab[D.TABLE_COLS * (j) + 13 + k])
        return
    s, ds, dds, _ = CM.waveform(t, kind, 0.0, 1.0, p[D.PP_CMD_T0], p[D.PP_CMD_F0], p[D.PP_CMD_F1],
                             p[D.PP_CMD_DURATION], p[D.PP_CMD_FADE])
    for k in range(6):
        a = p[D.PP_CMD_AMP + k]
        qc[k] = p[D.PP_CMD_Q0 + k] + a * s
        qdc[k] = a * ds
        qddc[k] = a * dds


@_jit
def body_acceleration(q, qd, F, p, ws, qdd, c_out, want_c):
    """Pose accelerations qdd from the leg forces F (Newton-Euler above), with the leg
    geometry of (q, qd) already in ws.  If want_c, also c_out[6 k + i] = d qdd_k / d F_i.
    (Small matrices are flat, row-major: a reshaped view costs more than the arithmetic.)

    Solved in the platform frame, where the mass matrix
    [[m I, -m [c]x], [m [c]x, I_c - m [c]x^2]] is constant (its inverse is precomputed,
    p[minv_body]); forces, moments and rates are rotated in and the accelerations out."""
    R = ws[_R:_R + 9]
    r = ws[_r:_r + 18]
    n = ws[_n:_n + 18]
    E = ws[_E:_E + 9]
    w = ws[_W:_W + 3]
    ar = ws[_AR:_AR + 3]
    b = ws[_B:_B + 6]       # wrench about the origin, base frame, then body frame
    bb = ws[_BB:_BB + 6]
    col = ws[_COL:_COL + 6]
    Minv = p[D.PP_MINV_BODY:D.PP_MINV_BODY + 36]
    Ib = p[D.PP_INERTIA:D.PP_INERTIA + 9]
    c = p[D.PP_CG:D.PP_CG + 3]
    m = p[D.PP_MASS]
    g = p[D.PP_GRAVITY]
    for k in range(6):
        b[k] = 0.0
    for i in range(6):
        fi = F[i]
        b[0] += fi * n[3 * i + 0]
        b[1] += fi * n[3 * i + 1]
        b[2] += fi * n[3 * i + 2]
        b[3] += fi * (r[3 * i + 1] * n[3 * i + 2] - r[3 * i + 2] * n[3 * i + 1])
        b[4] += fi * (r[3 * i + 2] * n[3 * i + 0] - r[3 * i + 0] * n[3 * i + 2])
        b[5] += fi * (r[3 * i + 0] * n[3 * i + 1] - r[3 * i + 1] * n[3 * i + 0])
    # into the platform frame: F_b = R^T F, M_b = R^T M; gravity m R^T (0, 0, -g) at c
    for k in range(3):
        bb[k] = R[3 * 0 + k] * b[0] + R[3 * 1 + k] * b[1] + R[3 * 2 + k] * b[2]
        bb[3 + k] = R[3 * 0 + k] * b[3] + R[3 * 1 + k] * b[4] + R[3 * 2 + k] * b[5]
    gb0, gb1, gb2 = -g * R[3 * 2 + 0], -g * R[3 * 2 + 1], -g * R[3 * 2 + 2]
    bb[0] += m * gb0
    bb[1] += m * gb1
    bb[2] += m * gb2
    bb[3] += m * (c[1] * gb2 - c[2] * gb1)
    bb[4] += m * (c[2] * gb0 - c[0] * gb2)
    bb[5] += m * (c[0] * gb1 - c[1] * gb0)
    # velocity products in the platform frame: w_b x (w_b x c), w_b x (I_c w_b)
    wb0 = R[3 * 0 + 0] * w[0] + R[3 * 1 + 0] * w[1] + R[3 * 2 + 0] * w[2]
    wb1 = R[3 * 0 + 1] * w[0] + R[3 * 1 + 1] * w[1] + R[3 * 2 + 1] * w[2]
    wb2 = R[3 * 0 + 2] * w[0] + R[3 * 1 + 2] * w[1] + R[3 * 2 + 2] * w[2]
    wr0, wr1, wr2 = wb1 * c[2] - wb2 * c[1], wb2 * c[0] - wb0 * c[2], wb0 * c[1] - wb1 * c[0]
    cc0 = wb1 * wr2 - wb2 * wr1
    cc1 = wb2 * wr0 - wb0 * wr2
    cc2 = wb0 * wr1 - wb1 * wr0
    iw0 = Ib[3 * 0 + 0] * wb0 + Ib[3 * 0 + 1] * wb1 + Ib[3 * 0 + 2] * wb2
    iw1 = Ib[3 * 1 + 0] * wb0 + Ib[3 * 1 + 1] * wb1 + Ib[3 * 1 + 2] * wb2
    iw2 = Ib[3 * 2 + 0] * wb0 + Ib[3 * 2 + 1] * wb1 + Ib[3 * 2 + 2] * wb2
    bb[0] -= m * cc0
    bb[1] -= m * cc1
    bb[2] -= m * cc2
    bb[3] -= (wb1 * iw2 - wb2 * iw1) + m * (c[1] * cc2 - c[2] * cc1)
    bb[4] -= (wb2 * iw0 - wb0 * iw2) + m * (c[2] * cc0 - c[0] * cc2)
    bb[5] -= (wb0 * iw1 - wb1 * iw0) + m * (c[0] * cc1 - c[1] * cc0)
    _accel_out(Minv, R, bb, col, b)
    _euler_acc(E, b, ar, qdd)
    if want_c:
        zero = ws[_ZERO:_ZERO + 3]
        zero[:] = 0.0
        for i in range(6):
            for k in range(3):
                bb[k] = R[3 * 0 + k] * n[3 * i + 0] + R[3 * 1 + k] * n[3 * i + 1] + R[3 * 2 + k] * n[3 * i + 2]
            m0 = r[3 * i + 1] * n[3 * i + 2] - r[3 * i + 2] * n[3 * i + 1]
            m1 = r[3 * i + 2] * n[3 * i + 0] - r[3 * i + 0] * n[3 * i + 2]
            m2 = r[3 * i + 0] * n[3 * i + 1] - r[3 * i + 1] * n[3 * i + 0]
            for k in range(3):
                bb[3 + k] = R[3 * 0 + k] * m0 + R[3 * 1 + k] * m1 + R[3 * 2 + k] * m2
            _accel_out(Minv, R, bb, col, b)
            _euler_acc(E, b, zero, col)
            for k in range(6):
                c_out[6 * k + i] = col[k]


@_jit
def _accel_out(Minv, R, bb, tmp, out):
    """out = [R a_b; R alpha_b] with [a_b; alpha_b] = Minv bb."""
    for k in range(6):
        acc = 0.0
        for j in range(6):
            acc += Minv[6 * k + j] * bb[j]
        tmp[k] = acc
    for k in range(3):
        out[k] = R[3 * k + 0] * tmp[0] + R[3 * k + 1] * tmp[1] + R[3 * k + 2] * tmp[2]
        out[3 + k] = R[3 * k + 0] * tmp[3] + R[3 * k + 1] * tmp[4] + R[3 * k + 2] * tmp[5]


@_jit
def _euler_acc(E, acc, ar, qdd):
    """qdd = [a; E^-1 (alpha - ar)] for E = [[cy cp, -sy, 0], [sy cp, cy, 0], [-sp, 0, 1]]."""
    x0, x1, x2 = acc[3] - ar[0], acc[4] - ar[1], acc[5] - ar[2]
    qdd[0], qdd[1], qdd[2] = acc[0], acc[1], acc[2]
    # rows 0-1: [cy cp, -sy; sy cp, cy] [dr, dp] = [x0, x1]  (determinant cp)
    cy, sy = E[3 * 1 + 1], -E[3 * 0 + 1]
    cp = E[3 * 0 + 0] / cy if abs(cy) > 0.5 else E[3 * 1 + 0] / sy
    dr = (cy * x0 + sy * x1) / cp
    qdd[3] = dr
    qdd[4] = -sy * x0 + cy * x1
    qdd[5] = x2 - E[3 * 2 + 0] * dr


@_jit_view
def _leg_state(i, y, p, ws, nh):
    """The channel block of leg i with its full state filled in from the platform state (leg
    lengths and rates from the geometry in ws)."""
    off = D.PP_CHAN0 + i * CS
    pc = p[off:off + CS]
    yf = pc[CL.W_Y_FULL:CL.W_Y_FULL + CL.N_STATES]
    yf[CL.Y_X] = ws[_L + i] - p[D.PP_LMIN + i]
    yf[CL.Y_V] = ws[_LD + i]
    nhead = int(p[D.PP_NHEAD])
    if nhead > NB:
        yf[CL.Y_PS] = y[D.Y_SUPPLY]   # the shared supply node
    base = nhead + i * nh
    for k in range(nh):
        yf[int(p[D.PP_HYD + k])] = y[base + k]
    return pc, yf


@_jit
def _leg_commands(t, p):
    """Write each leg's command (position from the stroke origin, rate, acceleration) into its
    channel block: the pose command through the inverse kinematics."""
    if p[D.PW_CMD_CACHED] > 0.5:
        return
    kind = int(p[D.PP_CMD_KIND])
    if p[D.PP_CHEB_ON] > 0.5 and kind != D.PCMD_TABLE and kind != D.PCMD_CONST:
        # along the line q0 + amp s(t): L(s), dL/dt = L'(s) s', d2L/dt2 = L''(s) s'^2 + L'(s) s''
        s, ds, dds, _ = CM.waveform(t, kind, 0.0, 1.0, p[D.PP_CMD_T0], p[D.PP_CMD_F0], p[D.PP_CMD_F1],
                                 p[D.PP_CMD_DURATION], p[D.PP_CMD_FADE])
        nc = int(p[D.PP_CHEB_ON])   # number of terms in use
        c = p[D.PP_CHEB:D.PP_CHEB + 3 * D.N_LEGS * (D.CHEB_DEG + 1)]   # row k: 18 coefficients of T_k
        ws = workspace(p, WS_CMD)
        b1 = ws[0:18]
        b2 = ws[18:36]
        for j in range(18):
            b1[j] = 0.0
            b2[j] = 0.0
        # Clenshaw's recurrence for the 18 series at once (independent chains: no latency stall)
        for k in range(nc - 1, 0, -1):
            for j in range(18):
                tmp = 2.0 * s * b1[j] - b2[j] + c[18 * k + j]
                b2[j] = b1[j]
                b1[j] = tmp
        for i in range(6):
            L0 = s * b1[3 * i] - b2[3 * i] + c[3 * i]
            L1 = s * b1[3 * i + 1] - b2[3 * i + 1] + c[3 * i + 1]
            L2 = s * b1[3 * i + 2] - b2[3 * i + 2] + c[3 * i + 2]
            off = D.PP_CHAN0 + i * CS
            p[off + CL.W_CMD_EXT] = L0 - p[D.PP_LMIN + i] - p[D.PP_LEG_BIAS + i]
            p[off + CL.W_CMD_EXT_VEL] = L1 * ds
            p[off + CL.W_CMD_EXT_ACC] = L2 * ds * ds + L1 * dds
        return
    ws = workspace(p, WS_CMD)
    qc = ws[_QC:_QC + 6]
    qdc = ws[_QDC:_QDC + 6]
    qddc = ws[_QDDC:_QDDC + 6]
    pose_command(t, p, qc, qdc, qddc)
    leg_accelerations(qc, qdc, qddc, p, ws)
    for i in range(6):
        off = D.PP_CHAN0 + i * CS
        p[off + CL.W_CMD_EXT] = ws[_L + i] - p[D.PP_LMIN + i] - p[D.PP_LEG_BIAS + i]
        p[off + CL.W_CMD_EXT_VEL] = ws[_LD + i]
        p[off + CL.W_CMD_EXT_ACC] = ws[_LDDC + i]
    if int(p[D.PP_CMD_KIND]) == D.PCMD_CONST:
        p[D.PW_CMD_CACHED] = 1.0  # a constant pose command: the legs' commands never change


@_jit_view
def _forces(t, y, p, ws, dydt, want_d):
    """Geometry of y into ws, each leg's channel evaluated: leg forces into p[force] and (if
    want_d) the hydraulic rates into dydt."""
    nh = int(p[D.PP_NH])
    nhead = int(p[D.PP_NHEAD])
    leg_geometry(y[0:6], y[6:12], p, ws)
    _leg_commands(t, p)
    F = p[D.PW_FORCE:D.PW_FORCE + 6]
    dps = 0.0
    for i in range(6):
        pc, yf = _leg_state(i, y, p, ws, nh)
        df = pc[CL.W_D_FULL:CL.W_D_FULL + CL.N_STATES]
        CM.evaluate(t, yf, pc, df, df, False)
        F[i] = df[CL.Y_V]  # unit mass: the net axial force of the actuator on the leg
        dps += df[CL.Y_PS]
        if want_d:
            base = nhead + i * nh
            for k in range(nh):
                dydt[base + k] = df[int(p[D.PP_HYD + k])]
    if want_d and nhead > NB:
        # each leg carries a sixth of the power unit (pump flow, accumulator, line): its own
        # dps_i = (q_pump/6 - q_i) / (C/6), so the shared node's (q_pump - sum q_i) / C is their mean
        dydt[D.Y_SUPPLY] = dps / 6.0
    return F


@rhs_function(allocation_free=True)
def rhs(t, y, p, dydt):
    """The coupled platform in the solver's signature."""
    ws = workspace(p, WS_MAIN)
    F = _forces(t, y, p, ws, dydt, True)
    qdd = ws[_QDD:_QDD + 6]
    C = ws[_C:_C + 36]
    body_acceleration(y[0:6], y[6:12], F, p, ws, qdd, C, False)
    for k in range(6):
        dydt[k] = y[6 + k]
        dydt[6 + k] = qdd[k]
    # remember the point: the solver asks for the Jacobian where it last evaluated f
    n = y.size
    p[D.PW_LAST_T] = t
    p[D.PW_LAST_N] = n
    for k in range(n):
        p[D.PW_LAST_Y + k] = y[k]


@_jit_alloc
def leg_forces(t, y, p, ws, dydt, want_d):
    """:func:`_forces` callable from Python: the view of p that holds the six leg forces."""
    return _forces(t, y, p, ws, dydt, want_d)


@_jit
def _at_last_point(t, y, p):
    """Whether the last rhs call was at exactly (t, y): its leg forces, commands and geometry
    (p[force], the channel blocks, the main workspace) are then still valid."""
    n = y.size
    if p[D.PW_LAST_N] != n or p[D.PW_LAST_T] != t:
        return False
    for k in range(n):
        if p[D.PW_LAST_Y + k] != y[k]:
            return False
    return True


@jac_function(allocation_free=True)
def jac(t, y, p, J):
    """Jacobian of :func:`rhs`: the channels' analytic Jacobians (channel_model.jacobian)
    chained through the leg kinematics, the body's response to the leg forces (solved), and
    forward differences of the rigid-body part with the leg forces held."""
    nh = int(p[D.PP_NH])
    ws = workspace(p, WS_MAIN)
    wf = workspace(p, WS_FD)
    wj = workspace(p, WS_JAC)
    q = y[0:6]
    qd = y[6:12]
    if _at_last_point(t, y, p):
        F0 = p[D.PW_FORCE:D.PW_FORCE + 6]
    else:
        F0 = _forces(t, y, p, ws, J[0], False)
    F = wj[_F:_F + 6]
    for k in range(6):
        F[k] = F0[k]  # an array-to-array slice copy would allocate
    n = ws[_n:_n + 18]
    r = ws[_r:_r + 18]
    E = ws[_E:_E + 9]
    Ld = ws[_LD:_LD + 6]
    # G_i = dL_i/dq = [n_i, (r_i x n_i)^T E]; v_i = G_i qd
    G = wj[_G:_G + 36].reshape((6, 6))
    for i in range(6):
        G[i, 0], G[i, 1], G[i, 2] = n[3 * i + 0], n[3 * i + 1], n[3 * i + 2]
        c0 = r[3 * i + 1] * n[3 * i + 2] - r[3 * i + 2] * n[3 * i + 1]
        c1 = r[3 * i + 2] * n[3 * i + 0] - r[3 * i + 0] * n[3 * i + 2]
        c2 = r[3 * i + 0] * n[3 * i + 1] - r[3 * i + 1] * n[3 * i + 0]
        for j in range(3):
            G[i, 3 + j] = c0 * E[3 * 0 + j] + c1 * E[3 * 1 + j] + c2 * E[3 * 2 + j]
    # dv_i/dq (forward differences of the leg rates) and the rigid-body part with the forces
    # held (forward differences of the body equations; the geometry of each perturbed pose is
    # shared by both), then the force chain below
    dV = wj[_DV:_DV + 36].reshape((6, 6))
    qq = wj[_QQ:_QQ + 6]
    qv = wj[_QV:_QV + 6]
    qdd2 = wj[_QDD2:_QDD2 + 6]
    Jbody = wj[_JB:_JB + 72].reshape((6, 12))
    # translation columns, analytic: a translation turns the legs (dn_i = (e_j - n_i n_ij) / L_i)
    # but not the body, so only the wrench of the held forces changes; and
    # dv_i/dx_j = (vj_ij - n_ij dL_i/dt) / L_i with vj the upper joint's velocity
    r = ws[_r:_r + 18]
    Lw = ws[_L:_L + 6]
    R = ws[_R:_R + 9]
    Minv = p[D.PP_MINV_BODY:D.PP_MINV_BODY + 36]
    AJ = wj[_AJ:_AJ + 18].reshape((6, 3))
    db = wj[_DB:_DB + 6]
    bbt = wj[_BBT:_BBT + 6]
    outv = wj[_OUT:_OUT + 6]
    cq = wj[_CQ:_CQ + 6]
    z3 = wj[_Z3:_Z3 + 3]
    z3[:] = 0.0
    for j in range(3):
        for k in range(6):
            db[k] = 0.0
        for i in range(6):
            inv_l = 1.0 / Lw[i]
            dn0 = ((1.0 if j == 0 else 0.0) - n[3 * i + 0] * n[3 * i + j]) * inv_l
            dn1 = ((1.0 if j == 1 else 0.0) - n[3 * i + 1] * n[3 * i + j]) * inv_l
            dn2 = ((1.0 if j == 2 else 0.0) - n[3 * i + 2] * n[3 * i + j]) * inv_l
            fi = F[i]
            db[0] += fi * dn0
            db[1] += fi * dn1
            db[2] += fi * dn2
            db[3] += fi * (r[3 * i + 1] * dn2 - r[3 * i + 2] * dn1)
            db[4] += fi * (r[3 * i + 2] * dn0 - r[3 * i + 0] * dn2)
            db[5] += fi * (r[3 * i + 0] * dn1 - r[3 * i + 1] * dn0)
            dV[i, j] = (ws[_VJ + 3 * i + j] - n[3 * i + j] * Ld[i]) * inv_l
        for k in range(3):
            bbt[k] = R[3 * 0 + k] * db[0] + R[3 * 1 + k] * db[1] + R[3 * 2 + k] * db[2]
            bbt[3 + k] = R[3 * 0 + k] * db[3] + R[3 * 1 + k] * db[4] + R[3 * 2 + k] * db[5]
        _accel_out(Minv, R, bbt, cq, outv)
        _euler_acc(E, outv, z3, cq)
        for k in range(6):
            AJ[k, j] = cq[k]
    for j in range(3, 12):
        if 6 <= j < 9:
            continue  # the body equations do not depend on the translational velocity (forces held)
        for k in range(6):
            qq[k] = q[k]
            qv[k] = qd[k]
        if j < 6:
            h = 1e-7 * max(1.0, abs(q[j]))
            qq[j] += h
            leg_geometry(qq, qv, p, wf)
            for i in range(6):
                dV[i, j] = (wf[_LD + i] - Ld[i]) / h
        else:
            # the leg geometry does not depend on the rates: only w and the rate products change
            h = 1e-7 * max(1.0, abs(qd[j - 6]))
            qv[j - 6] += h
            if j == 9:
                for k in range(_W):
                    wf[k] = ws[k]
            euler_rates(qq, qv, wf[_E:_E + 9], wf[_W:_W + 3], wf[_AR:_AR + 3])
        body_acceleration(qq, qv, F, p, wf, qdd2, wj[_C:_C + 36], False)
        for k in range(6):
            Jbody[k, j] = qdd2[k]
    Fx = wj[_FX:_FX + 6]
    Fv = wj[_FV:_FV + 6]
    nhead = int(p[D.PP_NHEAD])
    shared = nhead > NB
    if shared:
        S = D.Y_SUPPLY
        for k in range(J.shape[1]):
            J[S, k] = 0.0
        for k in range(J.shape[0]):
            J[k, S] = 0.0
    for i in range(6):
        pc, yf = _leg_state(i, y, p, ws, nh)
        jf = pc[CL.W_J_FULL:CL.W_J_FULL + CL.N_STATES * CL.N_STATES].reshape((CL.N_STATES, CL.N_STATES))
        jf[:, :] = 0.0
        CM.jacobian(t, yf, pc, jf)
        base = nhead + i * nh
        for a in range(nh):
            ha = int(p[D.PP_HYD + a])
            jx, jv = jf[ha, CL.Y_X], jf[ha, CL.Y_V]
            for b in range(nh):
                J[base + a, base + b] = jf[ha, int(p[D.PP_HYD + b])]
            for j in range(6):
                J[base + a, j] = jx * G[i, j] + jv * dV[i, j]
                J[base + a, 6 + j] = jv * G[i, j]
            if shared:
                J[base + a, D.Y_SUPPLY] = jf[ha, CL.Y_PS]
        if shared:
            # the shared node's rate is the mean of the legs' (see _forces)
            S = D.Y_SUPPLY
            jx, jv = jf[CL.Y_PS, CL.Y_X] / 6.0, jf[CL.Y_PS, CL.Y_V] / 6.0
            for b in range(nh):
                J[S, base + b] = jf[CL.Y_PS, int(p[D.PP_HYD + b])] / 6.0
            for j in range(6):
                J[S, j] += jx * G[i, j] + jv * dV[i, j]
                J[S, 6 + j] += jv * G[i, j]
            J[S, S] += jf[CL.Y_PS, CL.Y_PS] / 6.0
        Fx[i] = jf[CL.Y_V, CL.Y_X]
        Fv[i] = jf[CL.Y_V, CL.Y_V]
    qdd = wj[_QDD:_QDD + 6]
    C = wj[_C:_C + 36]
    body_acceleration(q, qd, F, p, ws, qdd, C, True)
    # body rows: d qdd / d h_i = C[:, i] dF_i/dh_i
    for i in range(6):
        pc = p[D.PP_CHAN0 + i * CS:D.PP_CHAN0 + (i + 1) * CS]
        jf = pc[CL.W_J_FULL:CL.W_J_FULL + CL.N_STATES * CL.N_STATES].reshape((CL.N_STATES, CL.N_STATES))
        base = nhead + i * nh
        for b in range(nh):
            fb = jf[CL.Y_V, int(p[D.PP_HYD + b])]
            if fb != 0.0:
                for k in range(6):
                    J[6 + k, base + b] = C[6 * k + i] * fb
        if shared:
            fb = jf[CL.Y_V, CL.Y_PS]
            if fb != 0.0:
                for k in range(6):
                    J[6 + k, D.Y_SUPPLY] += C[6 * k + i] * fb
    for j in range(3):
        for k in range(6):
            J[6 + k, j] = AJ[k, j]
    for j in range(3, 12):
        if 6 <= j < 9:
            continue
        h = 1e-7 * max(1.0, abs(q[j])) if j < 6 else 1e-7 * max(1.0, abs(qd[j - 6]))
        for k in range(6):
            J[6 + k, j] = (Jbody[k, j] - qdd[k]) / h
    for j in range(6):
        for i in range(6):
            dFq = Fx[i] * G[i, j] + Fv[i] * dV[i, j]
            dFqd = Fv[i] * G[i, j]
            for k in range(6):
                J[6 + k, j] += C[6 * k + i] * dFq
                J[6 + k, 6 + j] += C[6 * k + i] * dFqd
    for k in range(6):
        J[k, 6 + k] = 1.0


@dfdt_function(allocation_free=True)
def dfdt(t, y, p, ft):
    """df/dt of :func:`rhs`: time enters only through the pose command, which acts on each
    leg's controller, so only the legs' hydraulic rows change (the leg forces, and with them
    the body rows, depend on the state alone).  Forward difference of those rows over the
    command: the six channels re-evaluated with the commands at t + dt, against their
    derivatives at (t, y) (kept by the last rhs call when it was there) -- a third of an rhs
    call instead of a whole one."""
    nh = int(p[D.PP_NH])
    n = y.size
    for k in range(n):
        ft[k] = 0.0
    if not _at_last_point(t, y, p):
        rhs(t, y, p, ft)   # leaves the derivatives at (t, y) in the channel blocks
        for k in range(n):
            ft[k] = 0.0
    ws = workspace(p, WS_MAIN)
    base_d = workspace(p, WS_FD)   # the channel derivatives at t
    nhead = int(p[D.PP_NHEAD])
    dps0 = 0.0
    for i in range(6):
        pc = p[D.PP_CHAN0 + i * CS:D.PP_CHAN0 + (i + 1) * CS]
        for k in range(nh):
            base_d[i * nh + k] = pc[CL.W_D_FULL + int(p[D.PP_HYD + k])]
        dps0 += pc[CL.W_D_FULL + CL.Y_PS]
    dt = 1.4901161193847656e-08 * max(abs(t), 1.0)
    t2 = t + dt
    _leg_commands(t2, p)
    dps1 = 0.0
    for i in range(6):
        pc, yf = _leg_state(i, y, p, ws, nh)
        df = pc[CL.W_D_FULL:CL.W_D_FULL + CL.N_STATES]
        CM.evaluate(t2, yf, pc, df, df, False)
        base = nhead + i * nh
        for k in range(nh):
            ft[base + k] = (df[int(p[D.PP_HYD + k])] - base_d[i * nh + k]) / dt
        dps1 += df[CL.Y_PS]
    if nhead > NB:
        ft[D.Y_SUPPLY] = (dps1 - dps0) / (6.0 * dt)
    p[D.PW_LAST_N] = 0.0   # the channel blocks now hold t + dt: the next Jacobian recomputes


@events_function(allocation_free=True)
def events(t, y, p, g):
    """The channel model's switching functions for each leg (cushion entries, end stops,
    spool limits, lap edges), on the leg positions the pose gives."""
    if p[D.PP_EVENTS_ON] < 0.5:
        return
    nh = int(p[D.PP_NH])
    ws = workspace(p, WS_FD)
    leg_geometry(y[0:6], y[6:12], p, ws)
    for i in range(6):
        pc, yf = _leg_state(i, y, p, ws, nh)
        gi = g[D.EVENTS_PER_LEG * i:D.EVENTS_PER_LEG * (i + 1)]
        CM._events_full(t, yf, pc, gi)
        if p[D.PP_EVENTS_ON] < 1.5:
            # lap edges off (0 = inactive): with six valves reversing together they would
            # restart the solver many times per cycle; the error control handles these kinks
            for k in range(CL.EVENTS_LAP[0], CL.EVENTS_LAP[1]):
                gi[k] = 0.0


@_jit_alloc
def outputs(t_arr, y_arr, n_valid, p, aux_out):
    """Diagnostics at each valid output row (dynamics_layout.AUX_NAMES, then per leg)."""
    nh = int(p[D.PP_NH])
    nl = len(D.LEG_AUX_NAMES)
    na = len(D.AUX_NAMES)
    aux = np.empty(CL.N_AUX)
    d = np.empty(CL.N_STATES)
    F = np.empty(6)
    qdd = np.empty(6)
    C = np.empty(36)
    qc = np.empty(6)
    qdc = np.empty(6)
    qddc = np.empty(6)
    ws = workspace(p, WS_MAIN)
    for row in range(n_valid):
        t = t_arr[row]
        y = y_arr[row]
        leg_geometry(y[0:6], y[6:12], p, ws)
        _leg_commands(t, p)
        out = aux_out[row]
        for i in range(6):
            pc, yf = _leg_state(i, y, p, ws, nh)
            CM.evaluate(t, yf, pc, d, aux, True)
            F[i] = d[CL.Y_V]
            o = na + i * nl
            out[o + 0] = ws[_L + i]
            out[o + 1] = ws[_LD + i]
            out[o + 2] = F[i]
            out[o + 3] = pc[CL.W_CMD_EXT] + p[D.PP_LMIN + i]
            out[o + 4] = aux[CL.A_CURRENT]
            out[o + 5] = aux[CL.A_SPOOL]
            out[o + 6] = aux[CL.A_FORCE_FRICTION]
            out[o + 7] = aux[CL.A_CUSHION_AREA_CAP]
            out[o + 8] = aux[CL.A_CUSHION_AREA_ROD]
            out[o + 9] = aux[CL.A_FLOW_SUPPLY]
        body_acceleration(y[0:6], y[6:12], F, p, ws, qdd, C, False)
        E = ws[_E:_E + 9]
        ar = ws[_AR:_AR + 3]
        for k in range(3):  # origin acceleration and angular acceleration, base frame
            out[k] = qdd[k]
            out[3 + k] = E[3 * k + 0] * qdd[3] + E[3 * k + 1] * qdd[4] + E[3 * k + 2] * qdd[5] + ar[k]
        pose_command(t, p, qc, qdc, qddc)
        for k in range(6):
            out[6 + k] = qc[k]
