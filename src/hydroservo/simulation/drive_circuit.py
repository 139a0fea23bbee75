"""Compiled drive circuit of one jack: from the command and the transducers to the spool.

Physics (equations and sources in docs/simulation.md, "Drive circuit"):

* the demand (seed 000 §6.7, Fig. 6.3): the position loop or the acceleration servo's
  integrated velocity demand, velocity and acceleration feed-forward, the two paths of the
  force feedback, dynamic pressure feedback (eq. 6.23), the oil-stiffness compensation
  ``H_c1`` (eq. 6.19) and acceleration feedback (§6.2), in velocity units, divided by the
  valve's no-load velocity gain;
* the chain after it: the lead stages of ``H_c3`` (eq. 6.21: one, or the seed's double
  lead), the current amplifier's limit, the torque-motor coil (current feedback or the L / R
  lag, §2.3.5), the valve's play (threshold and hysteresis, Table 5.1), the spool.

One set of relations serves the simulator and its slopes: :func:`drive` gives the chain's
rates; :func:`chain_slopes` carries the demand's slopes (:func:`demand_slopes` for the
Jacobian, :func:`demand_rate` for df/dt at fixed state) down the same chain, row by row.
All functions are numba ``njit(cache=True)`` and allocate nothing.
"""

from __future__ import annotations

import numba as nb

from hydroservo.simulation import layout as L

_jit = nb.njit(cache=True, error_model="numpy", _nrt=False)
_inline = nb.njit(cache=True, error_model="numpy", inline="always", _nrt=False)

#: corner rounding of the play operator, as a fraction of its half-width
PLAY_BAND = 0.25


@_jit
def play_rate(e, hw):
    """Speed factor of the play operator: a dead zone of half-width ``hw`` in (input - output),
    exactly zero inside |e| <= hw - b and e -/+ hw beyond hw + b, joined by quadratics
    over |e| in (hw - b, hw + b), b = PLAY_BAND hw: continuous slope (C1), so the solver meets
    no kink at each reversal, and no creep inside the band (a soft-plus rounding would let
    the output drift through the play)."""
    b = PLAY_BAND * hw
    a = abs(e)
    if a <= hw - b:
        return 0.0
    r = (a - hw + b) * (a - hw + b) / (4.0 * b) if a < hw + b else a - hw
    return r if e > 0.0 else -r


@_jit
def d_play_rate(e, hw):
    """d(play_rate)/de."""
    b = PLAY_BAND * hw
    a = abs(e)
    if a <= hw - b:
        return 0.0
    if a < hw + b:
        return (a - hw + b) / (2.0 * b)
    return 1.0


@_inline
def demand(cmd0, cmd1, cmd2, x, v, y, p1l, p2l, p):
    """The controller's valve demand (seed 000 §6.7) as a fraction of rated current, scaled by
    the valve's no-load velocity gain.  Position loop: K_v (x_c - x) with velocity (K3) and
    acceleration feed-forward; acceleration servo: the integrated velocity demand ``vdem``
    (:func:`velocity_demand_rate`) with the acceleration feed-forward.  Both with the force
    feedback computed from the port pressure transducers (§1.3), its dynamic form (eq. 6.23:
    the load force less its low-passed value ``dpf``), the oil-stiffness compensation (eq. 6.19,
    H_c1 = s / (K_v C_o): kosc dF/dt through a first-order roll-off, the force less its
    low-passed value ``osc`` over osc_tau) and the acceleration feedback (§6.2: the piston's
    acceleration through an accelerometer of bandwidth 1 / acf_tau, (v - acf) / acf_tau, with
    ``v`` the true velocity).  ``x``, ``p1l``, ``p2l``: as the transducers read them.  Open loop:
    the command."""
    mode = int(p[L.P_CONTROL_MODE])
    if mode == L.CTRL_POSITION or mode == L.CTRL_ACCEL:
        f_meas = p1l * p[L.P_AREA_CAP] - p2l * p[L.P_AREA_ROD]
        if mode == L.CTRL_POSITION:
            base = p[L.P_KV] * (cmd0 - x) + p[L.P_K3] * cmd1
        else:
            base = y[L.Y_VDEM]
        vel = base + p[L.P_KACC] * cmd2 + p[L.P_KFORCE] * (f_meas - p[L.P_FORCE_REF])
        if p[L.P_DPF_TAU] > 0.0:
            vel -= p[L.P_KDPF] * (f_meas - y[L.Y_DPF])
        if p[L.P_OSC_TAU] > 0.0:
            vel += p[L.P_KOSC] * (f_meas - y[L.Y_OSC]) / p[L.P_OSC_TAU]
        if p[L.P_ACF_TAU] > 0.0:
            vel -= p[L.P_KACF] * (v - y[L.Y_ACF]) / p[L.P_ACF_TAU]
        return vel / p[L.P_VALVE_VELOCITY_GAIN]
    return cmd0


@_inline
def velocity_demand_rate(cmd0, cmd1, cmd2, x, v, u, p):
    """Rate of the acceleration servo's velocity demand (seed 000 §6.7, Fig. 6.9; eqs. 6.33-6.34
    re-derived in docs/simulation.md): the acceleration command, the position error through
    w0^2 (the seed's 10 K2) and the velocity path through 2 zeta w0 (10 K1) on K3 v_c - v, with
    K3 = 1 the seed's "K3 set to the same value as K1" that makes the acceleration response flat.
    A demand beyond the current limit is fed back at aw_rate (back-calculation anti-windup)."""
    imax = p[L.P_MAX_CURRENT] / p[L.P_RATED_CURRENT]
    us = min(max(u, -imax), imax)
    return (cmd2 + p[L.P_W0SQ] * (cmd0 - x) + p[L.P_K1D] * (p[L.P_K3] * cmd1 - v)
            + p[L.P_AW_RATE] * (us - u) * p[L.P_VALVE_VELOCITY_GAIN])


@_inline
def feedback_filter_rates(v, f_meas, y, p, dydt):
    """Rates of the feedback paths' first-order filters: ``dpf`` and ``osc`` low-pass the measured
    load force, ``acf`` the piston velocity (0 where the path is off)."""
    tau = p[L.P_DPF_TAU]
    dydt[L.Y_DPF] = (f_meas - y[L.Y_DPF]) / tau if tau > 0.0 else 0.0
    tau = p[L.P_OSC_TAU]
    dydt[L.Y_OSC] = (f_meas - y[L.Y_OSC]) / tau if tau > 0.0 else 0.0
    tau = p[L.P_ACF_TAU]
    dydt[L.Y_ACF] = (v - y[L.Y_ACF]) / tau if tau > 0.0 else 0.0


@_jit
def feedback_filter_slopes(p, J):
    """The filters' rows of the Jacobian (:func:`feedback_filter_rates`)."""
    a1, a2 = p[L.P_AREA_CAP], p[L.P_AREA_ROD]
    for row, tau in ((L.Y_DPF, p[L.P_DPF_TAU]), (L.Y_OSC, p[L.P_OSC_TAU])):
        if tau > 0.0:
            J[row, L.Y_P1L] = a1 / tau
            J[row, L.Y_P2L] = -a2 / tau
            J[row, row] = -1.0 / tau
    tau = p[L.P_ACF_TAU]
    if tau > 0.0:
        J[L.Y_ACF, L.Y_V] = 1.0 / tau
        J[L.Y_ACF, L.Y_ACF] = -1.0 / tau


@_inline
def _lead(u, y, p, row, off_tz, off_tp, dydt):
    """One lead stage (1 + tz s) / (1 + tp s) (seed 000 eq. 6.21): its state's rate into dydt and
    its output, tz/tp u + (1 - tz/tp) state; tp = 0: no stage."""
    tz, tp = p[off_tz], p[off_tp]
    if tp > 0.0:
        dydt[row] = (u - y[row]) / tp
        return (tz / tp) * u + (1.0 - tz / tp) * y[row]
    dydt[row] = 0.0
    return u


@_inline
def drive(t, u, y, p, dydt):
    """From the demand ``u`` to the spool: the lead stages, the current limit, the coil and the
    play.  Writes the rates of lead, lead2, coil and hyst into dydt; returns the spool's drive
    (fraction of full stroke) and the coil current (fraction of rated)."""
    u = _lead(u, y, p, L.Y_LEAD, L.P_LEAD_TZ, L.P_LEAD_TP, dydt)
    u = _lead(u, y, p, L.Y_LEAD2, L.P_LEAD2_TZ, L.P_LEAD2_TP, dydt)
    imax = p[L.P_MAX_CURRENT] / p[L.P_RATED_CURRENT]
    i_frac = min(max(u, -imax), imax)  # current amplifier limit
    failed = t >= p[L.P_PF_TIME]
    if failed:
        i_frac = p[L.P_PF_BIAS]  # no current: the spool sits at its mechanical bias
    # the torque-motor coil (seed 000 Table 5.1: 285 ohm, 20 H): with current feedback (§6.7 "used in
    # the servovalve inner loop") the coil current is the demand; without it a voltage amplifier
    # drives the coil's L / R lag.  coil_tau = 0: the ideal current source.
    tc = p[L.P_COIL_TAU]
    if tc > 0.0:
        dydt[L.Y_COIL] = (i_frac - y[L.Y_COIL]) / tc
        i_frac = y[L.Y_COIL]
    else:
        dydt[L.Y_COIL] = 0.0
    # Hysteresis and threshold are reversal effects: hysteresis is the width of the flow-current
    # loop, threshold the current increment needed to reverse the output (Merritt 1967 §9.2; seed
    # 000 Table 5.1 "resolution").  A play operator (backlash) of the larger width models both; a
    # dead zone would instead kill every small signal about null, which lap already describes.
    hw = 0.5 * max(p[L.P_HYSTERESIS], p[L.P_THRESHOLD])
    if hw > 0.0:
        dydt[L.Y_HYST] = p[L.P_HYST_RATE] * play_rate(i_frac - y[L.Y_HYST], hw)
        out = y[L.Y_HYST]
    else:
        dydt[L.Y_HYST] = 0.0
        out = i_frac
    if failed:
        out = p[L.P_PF_BIAS]  # the mechanical bias is a spool offset, not a current: no play
    return out, i_frac


@_jit
def demand_slopes(p, g):
    """d(demand)/d(state) of :func:`demand` into g (full state; the transducers' noise is additive,
    so the slopes are the true ones).  Open loop: none (the current command bypasses the loop and
    the command filter)."""
    for k in range(g.shape[0]):
        g[k] = 0.0
    mode = int(p[L.P_CONTROL_MODE])
    if not (mode == L.CTRL_POSITION or mode == L.CTRL_ACCEL):
        return
    vg = p[L.P_VALVE_VELOCITY_GAIN]
    if mode == L.CTRL_POSITION:
        g[L.Y_X] = -p[L.P_KV] / vg
        d0, d1 = p[L.P_KV] / vg, p[L.P_K3] / vg
    else:
        g[L.Y_VDEM] = 1.0 / vg
        d0, d1 = 0.0, 0.0
    d2 = p[L.P_KACC] / vg
    kf = force_slope(p)
    g[L.Y_P1L] = kf * p[L.P_AREA_CAP] / vg
    g[L.Y_P2L] = -kf * p[L.P_AREA_ROD] / vg
    if p[L.P_DPF_TAU] > 0.0:
        g[L.Y_DPF] = p[L.P_KDPF] / vg
    if p[L.P_OSC_TAU] > 0.0:
        g[L.Y_OSC] = -p[L.P_KOSC] / (p[L.P_OSC_TAU] * vg)
    tau = p[L.P_ACF_TAU]
    if tau > 0.0:
        g[L.Y_V] = -p[L.P_KACF] / (tau * vg)
        g[L.Y_ACF] = p[L.P_KACF] / (tau * vg)
    # the command filter's states through the loop's command c0 = C xf, c1 = C A xf, c2 = C A^2 xf
    for j in range(int(p[L.P_CF_N])):
        g[L.Y_CF0 + j] = d0 * p[L.P_CF_C + j] + d1 * p[L.P_CF_CA + j] + d2 * p[L.P_CF_CA2 + j]


@_inline
def force_slope(p):
    """d(velocity demand)/d(measured load force): the force feedback's net gain, less the dynamic
    pressure feedback's, plus the oil-stiffness compensation's (each where it is on)."""
    kf = p[L.P_KFORCE]
    if p[L.P_DPF_TAU] > 0.0:
        kf -= p[L.P_KDPF]
    if p[L.P_OSC_TAU] > 0.0:
        kf += p[L.P_KOSC] / p[L.P_OSC_TAU]
    return kf


@_jit
def demand_rate(p, r1, r2, r3, nxd, dfm):
    """Explicit time rate of :func:`demand` at fixed state: the loop command's rates r1..r3 (of
    c0..c2), the position noise's rate ``nxd`` and the measured force's ``dfm``."""
    mode = int(p[L.P_CONTROL_MODE])
    vg = p[L.P_VALVE_VELOCITY_GAIN]
    if mode == L.CTRL_POSITION:
        return (p[L.P_KV] * (r1 - nxd) + p[L.P_K3] * r2 + p[L.P_KACC] * r3 + force_slope(p) * dfm) / vg
    if mode == L.CTRL_ACCEL:
        return (p[L.P_KACC] * r3 + force_slope(p) * dfm) / vg
    return r1


@_inline
def _lead_slopes(u, y, p, g, M, states, row, off_tz, off_tp):
    tz, tp = p[off_tz], p[off_tp]
    if tp <= 0.0:
        return u
    a = tz / tp
    for k in range(g.shape[0]):
        M[row, k] += g[k] / tp
        g[k] *= a
    if states:
        M[row, row] -= 1.0 / tp
        g[row] += 1.0 - a
    return a * u + (1.0 - a) * y[row]


@_jit
def chain_slopes(t, y, p, u, g, M, states):
    """Carry the demand's slopes ``g`` (g[k] = d(demand)/d(column k)) down the chain of :func:`drive`
    and the acceleration servo's anti-windup, adding each row's slope into M[row, k]: the
    Jacobian's rows (``states``: the columns are the full state, so the chain's own states enter)
    or, with one column, the rates at fixed state (df/dt).  ``g`` is overwritten."""
    m = g.shape[0]
    failed = t >= p[L.P_PF_TIME]
    imax = p[L.P_MAX_CURRENT] / p[L.P_RATED_CURRENT]
    if int(p[L.P_CONTROL_MODE]) == L.CTRL_ACCEL and not failed:
        aw = p[L.P_AW_RATE] * p[L.P_VALVE_VELOCITY_GAIN] * ((1.0 if -imax < u < imax else 0.0) - 1.0)
        if aw != 0.0:
            for k in range(m):
                M[L.Y_VDEM, k] += aw * g[k]
    u = _lead_slopes(u, y, p, g, M, states, L.Y_LEAD, L.P_LEAD_TZ, L.P_LEAD_TP)
    u = _lead_slopes(u, y, p, g, M, states, L.Y_LEAD2, L.P_LEAD2_TZ, L.P_LEAD2_TP)
    ind = 0.0 if failed or not (-imax < u < imax) else 1.0
    i_frac = p[L.P_PF_BIAS] if failed else min(max(u, -imax), imax)
    for k in range(m):
        g[k] *= ind
    tc = p[L.P_COIL_TAU]
    if tc > 0.0:  # the coil's lag: its row takes the current's slopes, the play and spool see the coil
        for k in range(m):
            M[L.Y_COIL, k] += g[k] / tc
            g[k] = 0.0
        if states:
            M[L.Y_COIL, L.Y_COIL] -= 1.0 / tc
            g[L.Y_COIL] = 1.0
        i_frac = y[L.Y_COIL]
    hw = 0.5 * max(p[L.P_HYSTERESIS], p[L.P_THRESHOLD])
    if hw > 0.0:
        rate = p[L.P_HYST_RATE] * d_play_rate(i_frac - y[L.Y_HYST], hw)
        for k in range(m):
            M[L.Y_HYST, k] += rate * g[k]
            g[k] = 0.0
        if states:
            M[L.Y_HYST, L.Y_HYST] -= rate
            g[L.Y_HYST] = 1.0
    if not failed:  # failed: the spool's drive is its mechanical bias
        w2 = p[L.P_VALVE_WN] * p[L.P_VALVE_WN]
        for k in range(m):
            M[L.Y_VV, k] += w2 * g[k]
