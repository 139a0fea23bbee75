"""Coupled dynamics of the six-leg platform: build, equilibrium, run, results.

:class:`PlatformModel` turns a loaded :class:`~hydroservo.platform.geometry.Platform`
into the flat parameter vector of the compiled model
(:mod:`hydroservo.platform.dynamics_model`): one channel parameter block per leg,
made by :meth:`hydroservo.simulation.channel.Channel.from_design` from the leg's
actuator design (the same valve, chambers, cushions, friction and controller as
``hydroservo simulate``), and the rigid body of the payload with the actuators'
rods and pistons as point masses at the upper joints.

States, integrated together by the compiled solver: the pose and its rates (12) and
each leg's hydraulic states (chamber and port pressures, spool position and velocity,
and any controller / friction memory the design uses).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from hydroservo.errors import InputError
from hydroservo.platform import dynamics_layout as D
from hydroservo.platform import dynamics_model as DM
from hydroservo.platform import kinematics as K
from hydroservo.platform.geometry import Platform
from hydroservo.simulation import layout as CL
from hydroservo.simulation.channel import Channel, put_noise
from hydroservo.simulation.result import RunError, RunResult, solver_stats
from hydroservo.simulation.run import equilibrium as channel_equilibrium
from hydroservo.simulation.run import newton_polish
from hydroservo.simulation.run import tolerances as channel_tolerances
from hydroservo.simulation.solver import STATUS_TEXT, solve
from hydroservo.simulation.solver_types import continue_at_event

#: channel states integrated per leg (besides the piston x, v which follow from the pose)
_HYD_ALWAYS = (CL.Y_P1, CL.Y_P2, CL.Y_P1L, CL.Y_P2L, CL.Y_XV, CL.Y_VV)


class PlatformSimulationError(RunError):
    """The coupled integration failed; ``result`` keeps everything computed up to then."""


def rigid_body(platform: Platform) -> tuple[float, np.ndarray, np.ndarray, list[str]]:
    """Mass, cg (platform frame) and inertia about that cg of the moving body: the payload plus
    each actuator's rod and piston as a point mass at its upper joint (assumption: the rod moves
    with the upper joint; its rotation about the base joint is not separated).  Where the
    platform file says the payload already includes the actuators (``payload.includes_rods``),
    the payload alone."""
    m0, c0, i0 = platform.payload_mass, platform.payload_cg.astype(float), platform.payload_inertia.astype(float)
    notes = []
    rod = platform.rod_mass or 0.0
    if getattr(platform.spec.payload, "includes_rods", False) or rod <= 0.0:
        if rod > 0.0:
            notes.append("rod masses included in the payload (payload.includes_rods)")
        return m0, c0, i0, notes
    pts = platform.top
    m = m0 + 6 * rod
    cg = (m0 * c0 + rod * pts.sum(axis=0)) / m
    inertia = i0.copy()
    d = c0 - cg
    inertia += m0 * (d @ d * np.eye(3) - np.outer(d, d))
    for a in pts:
        d = a - cg
        inertia += rod * (d @ d * np.eye(3) - np.outer(d, d))
    notes.append(f"rods and pistons ({rod:.1f} kg each) added at the upper joints")
    return m, cg, inertia, notes


def body_mass_matrix(mass: float, cg: np.ndarray, inertia: np.ndarray) -> np.ndarray:
    """The platform-frame mass matrix of the Newton-Euler equations about the platform origin,
    [[m I, -m [c]x], [m [c]x, I_c - m [c]x^2]] (dynamics_model), constant for a rigid body."""
    X = np.array([[0.0, -cg[2], cg[1]], [cg[2], 0.0, -cg[0]], [-cg[1], cg[0], 0.0]])
    M = np.zeros((6, 6))
    M[:3, :3] = mass * np.eye(3)
    M[:3, 3:] = -mass * X
    M[3:, :3] = mass * X
    M[3:, 3:] = inertia - mass * X @ X
    return M


@dataclass
class PlatformModel:
    """A platform file made ready for the coupled simulation."""

    platform: Platform
    channels: list[Channel]
    p: np.ndarray
    hyd: np.ndarray                  # channel state indices integrated per leg
    notes: list[str] = field(default_factory=list)

    @property
    def nh(self) -> int:
        return len(self.hyd)

    @property
    def shared_supply(self) -> bool:
        """Whether the legs draw from one pump-and-accumulator supply node (state y[Y_SUPPLY])."""
        return int(self.p[D.PP_NHEAD]) > D.N_BODY

    @property
    def nhead(self) -> int:
        """States ahead of the legs': pose, pose rates and, with a shared supply, its pressure."""
        return int(self.p[D.PP_NHEAD])

    @property
    def n_states(self) -> int:
        return self.nhead + D.N_LEGS * self.nh

    def leg_state_index(self, i: int, k: int) -> int:
        """Index in y of hydraulic state k (of ``hyd``) of leg i."""
        return self.nhead + i * self.nh + k

    @classmethod
    def from_platform(cls, platform: Platform, *, table_rows: int = 0) -> "PlatformModel":
        channels = [Channel.from_design(d) for d in platform.actuators]
        for ch in channels:   # the platform's command filter is its drive chain ([cueing.drive]), not each leg's
            ch.set("cf_n", 0)
        mass, cg, inertia, notes = rigid_body(platform)
        hyd = set(_HYD_ALWAYS)
        for ch in channels:
            hyd |= {int(i) for i in ch.active_states()} - {CL.Y_X, CL.Y_V, CL.Y_PS}  # supply: one shared node
        hyd = np.array(sorted(hyd), dtype=int)
        if len(hyd) > D.MAX_HYD:
            raise InputError("legs.actuator", "<design>", f"uses {len(hyd)} hydraulic states per leg; at most {D.MAX_HYD}")
        # static leg forces at neutral (least squares: also defined for a degenerate layout such as vertical legs)
        wrench = np.concatenate([[0.0, 0.0, -mass * platform.gravity], np.cross(cg, [0.0, 0.0, -mass * platform.gravity])])
        f_static = -np.linalg.lstsq(K.jacobian(platform, np.zeros(6)).T, wrench, rcond=None)[0]
        leg_mass = mass / 6.0
        # piston position x = L - l0 with mid-stroke at the neutral leg length (the seed's pivot span,
        # 54 in, exceeds its 52 in oil-column stroke: the difference is kept at the ends)
        l0 = np.empty(6)
        for i, ch in enumerate(channels):
            stroke = ch.get("stroke")
            l0[i] = platform.length_neutral - 0.5 * stroke
            span = platform.length_max - platform.length_min
            if span < stroke - 1e-9 and i == 0:
                notes.append(f"pivot span {span:.4f} m is shorter than the stroke {stroke:.4f} m: the legs reach their "
                             "pivot limits before the end stops")
            # the leg's own mechanics move to the rigid body: unit mass, no load of its own
            ch.set("mass", 1.0)
            ch.set("gravity_axial", 0.0)
            ch.set("spring_rate", 0.0)
            ch.set("damping", 0.0)
            ch.set("force_const", 0.0)
            ch.set("n_force_table", 0)
            ch.set("force_ref", float(f_static[i]))
            # contact and bristle damping scaled with the mass the leg actually moves
            for end in ("", "_rod"):
                ch.set(f"stop_damping{end}", 2.0 * 0.3 * math.sqrt(ch.get(f"stop_stiffness{end}") * leg_mass))
            s0 = ch.get("lugre_sigma0")
            ch.set("lugre_sigma1", 2.0 * 0.7 * math.sqrt(s0 * leg_mass) * 0.1)
            if platform.bulk_modulus is not None:
                ch.set("bulk_modulus", platform.bulk_modulus)   # legs.bulk_modulus: the platform's effective value
            ch.set("cmd_type", CL.CMD_EXTERNAL)
            ch.set("control_mode", ch.get("closed_loop_mode"))
            ch.set("bookkeeping", 0)
        # one power unit for the six legs (seed 000 §1, §2.1): a pump-and-accumulator supply is one
        # node in the head of the state; each leg's block carries a sixth of its pump flow, gas and
        # line volume, so the node's rate is the mean of the legs' (dynamics_model._forces)
        shared = all(ch.get("supply_mode") > 0.5 for ch in channels)
        if shared:
            for ch in channels:
                for name in ("pump_flow", "acc_gas_volume", "supply_line_volume"):
                    ch.set(name, ch.get(name) / D.N_LEGS)
            notes.append("supply: one pump-and-accumulator node shared by the six legs (seed 000 §1, §2.1)")
        sc = platform.spec.legs.scatter
        if sc is not None and (sc.valve_gain > 0 or sc.friction > 0 or sc.length > 0):
            # manufacturing differences between the jacks, one draw per platform (legs.scatter)
            rng = np.random.default_rng(sc.seed)
            dg, dfr, dl = (rng.standard_normal(D.N_LEGS) for _ in range(3))
            for i, ch in enumerate(channels):
                ch.set("k_land", ch.get("k_land") * max(1.0 + sc.valve_gain * dg[i], 0.1))
                for name in ("coulomb", "stiction"):
                    ch.set(name, ch.get(name) * max(1.0 + sc.friction * dfr[i], 0.0))
            leg_bias = sc.length * dl
            notes.append(f"legs differ (legs.scatter, seed {sc.seed}): valve gain {sc.valve_gain:.3g}, friction "
                         f"{sc.friction:.3g} relative, transducer zero {sc.length * 1e3:.3g} mm (1 sigma)")
        else:
            leg_bias = np.zeros(D.N_LEGS)
        for i, ch in enumerate(channels):   # each leg's transducers their own noise (seed + leg index)
            tr = platform.actuators[i].transducers
            put_noise(ch.p, tr, tr.seed + i)
        size = D.HEADER_SIZE + D.N_LEGS * D.CHAN_SIZE + max(table_rows, 0) * D.TABLE_COLS
        p = np.zeros(size)
        p[D.PP_BASE:D.PP_BASE + 18] = platform.base.ravel()
        p[D.PP_TOP:D.PP_TOP + 18] = platform.top.ravel()
        p[D.PP_NEUTRAL_HEIGHT] = platform.neutral_height
        p[D.PP_MASS] = mass
        p[D.PP_CG:D.PP_CG + 3] = cg
        p[D.PP_INERTIA:D.PP_INERTIA + 9] = inertia.ravel()
        p[D.PP_MINV_BODY:D.PP_MINV_BODY + 36] = np.linalg.inv(body_mass_matrix(mass, cg, inertia)).ravel()
        p[D.PP_GRAVITY] = platform.gravity
        p[D.PP_LMIN:D.PP_LMIN + 6] = l0
        p[D.PP_LEG_BIAS:D.PP_LEG_BIAS + 6] = leg_bias
        p[D.PP_NH] = len(hyd)
        p[D.PP_HYD:D.PP_HYD + len(hyd)] = hyd
        p[D.PP_NHEAD] = D.N_BODY + (1 if shared else 0)
        p[D.PP_TABLE_OFF] = D.HEADER_SIZE + D.N_LEGS * D.CHAN_SIZE
        p[D.PP_EVENTS_ON] = 1.0
        model = cls(platform, channels, p, hyd, notes)
        model._sync_channels()
        model.hold(np.zeros(6))
        return model

    # --- parameter helpers -----------------------------------------------------------

    def _sync_channels(self) -> None:
        for i, ch in enumerate(self.channels):
            off = D.PP_CHAN0 + i * D.CHAN_SIZE
            self.p[off:off + D.CHAN_SIZE] = ch.p

    def channel_block(self, i: int) -> np.ndarray:
        off = D.PP_CHAN0 + i * D.CHAN_SIZE
        return self.p[off:off + D.CHAN_SIZE]

    def set_channel(self, name: str, value, legs=range(D.N_LEGS)) -> None:
        """Set one channel parameter (layout name) on the given legs (default all)."""
        for i in legs:
            self.channels[i].set(name, value)
            self.channel_block(i)[CL.PARAM_SLICES[name]] = value

    def copy(self) -> "PlatformModel":
        return PlatformModel(self.platform, [c.copy() for c in self.channels], self.p.copy(), self.hyd.copy(),
                             list(self.notes))

    # --- pose commands -----------------------------------------------------------------

    def hold(self, q0) -> None:
        """Command a constant pose."""
        self._waveform(CL.CMD_CONST, q0, np.zeros(6))

    def _waveform(self, kind: int, q0, amp, t0: float = 0.0, f0: float = 0.0, f1: float = 0.0,
                  duration: float = 1.0, fade: float = 0.0) -> None:
        p = self.p
        p[D.PW_CMD_CACHED] = 0.0
        p[D.PP_CMD_KIND] = kind
        p[D.PP_CMD_Q0:D.PP_CMD_Q0 + 6] = np.asarray(q0, float)
        p[D.PP_CMD_AMP:D.PP_CMD_AMP + 6] = np.asarray(amp, float)
        p[D.PP_CMD_T0], p[D.PP_CMD_F0], p[D.PP_CMD_F1] = t0, f0, f1
        p[D.PP_CMD_DURATION], p[D.PP_CMD_FADE] = duration, fade
        self._fit_line_command(np.asarray(q0, float), np.asarray(amp, float))

    def _fit_line_command(self, q0: np.ndarray, amp: np.ndarray) -> None:
        """Chebyshev series in s of every leg's length along q0 + amp s, s in [-1, 1] (and its
        two derivatives): the compiled model then evaluates a waveform command's leg lengths,
        rates and accelerations exactly (chain rule along the line) without the inverse
        kinematics at each call.  Used only where the series reproduces the closed-form
        inverse kinematics to 1e-12 m on a check grid; otherwise the exact path is kept."""
        from numpy.polynomial import chebyshev as C

        p = self.p
        p[D.PP_CHEB_ON] = 0.0
        if not np.any(amp):
            return
        nc = D.CHEB_DEG + 1

        def lengths(s):
            return np.array([K.inverse(self.platform, q0 + amp * si) for si in np.atleast_1d(s)])

        try:
            nodes = np.cos(np.pi * (np.arange(nc) + 0.5) / nc)
            vals = lengths(nodes)
        except (InputError, ValueError, FloatingPointError):
            return
        check = np.linspace(-1.0, 1.0, 41)
        exact = lengths(check)
        for deg in (8, 12, 16, 20, D.CHEB_DEG):   # the lowest degree that is exact enough
            cols = np.zeros((nc, 3 * D.N_LEGS))    # row k: T_k coefficients of (L, L', L'') of each leg
            for i in range(D.N_LEGS):
                c0 = C.chebfit(nodes, vals[:, i], deg)
                cols[:deg + 1, 3 * i] = c0
                cols[:deg, 3 * i + 1] = C.chebder(c0)
                cols[:deg - 1, 3 * i + 2] = C.chebder(c0, 2)
            approx = np.column_stack([C.chebval(check, cols[:deg + 1, 3 * i]) for i in range(D.N_LEGS)])
            if np.all(np.isfinite(approx)) and np.max(np.abs(approx - exact)) <= 1e-12:
                p[D.PP_CHEB:D.PP_CHEB + 3 * D.N_LEGS * nc] = cols.ravel()
                p[D.PP_CHEB_ON] = deg + 1   # the number of terms
                return

    def step(self, q0, amp, t0: float) -> None:
        """Step of the pose command by ``amp`` (six values) at ``t0`` (add t0 to the tstops)."""
        self._waveform(CL.CMD_STEP, q0, amp, t0=t0)

    def sine(self, q0, amp, frequency: float, t0: float = 0.0, fade: float = 0.0) -> None:
        """q0 + amp sin(2 pi f (t - t0)) on the axes where amp is non-zero (optional fade-in)."""
        self._waveform(CL.CMD_SINE, q0, amp, t0=t0, f0=frequency, fade=fade)

    def chirp(self, q0, amp, f0: float, f1: float, duration: float, t0: float = 0.0) -> None:
        self._waveform(CL.CMD_CHIRP, q0, amp, t0=t0, f0=f0, f1=f1, duration=duration)

    def table(self, t, pose, rate, accel) -> None:
        """A tabulated pose command (rows at times t; pose, its rate and acceleration, each
        (n, 6); linearly interpolated).  The model must have been built with enough table rows."""
        t = np.asarray(t, float)
        n = len(t)
        cap = (len(self.p) - int(self.p[D.PP_TABLE_OFF])) // D.TABLE_COLS
        if n > cap:
            self.p = np.concatenate([self.p, np.zeros((n - cap) * D.TABLE_COLS)])
        if n < 2 or np.any(np.diff(t) <= 0):
            raise InputError("pose command table", f"{n} rows", "needs at least two rows with strictly increasing time")
        tab = np.column_stack([t, pose, rate, accel])
        if not np.all(np.isfinite(tab)):
            raise InputError("pose command table", "non-finite values", "must be finite")
        off = int(self.p[D.PP_TABLE_OFF])
        self.p[off:off + n * D.TABLE_COLS] = tab.ravel()
        self.p[D.PP_N_TABLE] = n
        self.p[D.PP_CMD_KIND] = D.PCMD_TABLE
        self.p[D.PW_CMD_CACHED] = 0.0

    def commanded_pose(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        qc, qd, qdd = np.empty(6), np.empty(6), np.empty(6)
        DM.pose_command(float(t), self.p, qc, qd, qdd)
        return qc, qd, qdd

    # --- state helpers -------------------------------------------------------------------

    def state_names(self) -> list[str]:
        names = list(K.AXES) + ["d" + a for a in K.AXES] + (["supply.ps"] if self.shared_supply else [])
        for i in range(D.N_LEGS):
            names += [f"leg{i + 1}.{CL.STATE_NAMES[k]}" for k in self.hyd]
        return names

    def derivatives(self, y: np.ndarray, t: float = 0.0) -> np.ndarray:
        d = np.empty(self.n_states)
        DM.rhs(float(t), np.ascontiguousarray(y, dtype=float), self.p, d)
        return d

    def jacobian(self, y: np.ndarray, t: float = 0.0) -> np.ndarray:
        J = np.zeros((self.n_states, self.n_states))
        DM.jac(float(t), np.ascontiguousarray(y, dtype=float), self.p, J)
        return J

    def tolerances(self, rtol: float) -> np.ndarray:
        """Absolute tolerance per state: rtol times its scale (leg stroke for translations, the
        stroke over the characteristic length for angles, the channel's own scales for the
        hydraulic states), as for one channel (simulation.run.tolerances)."""
        ch = self.channels[0]
        stroke = ch.get("stroke")
        vs = max(ch.get("valve_velocity_gain"), 1e-3)
        lc = self.platform.characteristic_length
        body = np.array([stroke] * 3 + [stroke / lc] * 3 + [vs] * 3 + [vs / lc] * 3) * rtol
        parts = [body]
        if self.shared_supply:
            parts.append(channel_tolerances(ch, rtol)[[CL.Y_PS]])
        for c in self.channels:
            parts.append(channel_tolerances(c, rtol)[self.hyd])
        return np.concatenate(parts)

    def equilibrium(self, q0=None, t: float = 0.0) -> np.ndarray:
        """Platform at rest at (about) the commanded pose ``q0`` (default: the command at ``t``) held
        by the six position loops under gravity:
        each leg from the channel equilibrium at its static force, then Newton on the coupled
        system (unknowns: pose and hydraulic states; residuals: pose accelerations and the
        hydraulic rates at zero pose rate)."""
        qc = self.commanded_pose(t)[0]
        q0 = qc if q0 is None else np.asarray(q0, float)
        if np.max(np.abs(q0 - qc)) > 1e-9:
            raise ValueError(f"equilibrium at pose {q0.tolist()} but the command at t = {t} is {qc.tolist()}: "
                             "set the command first (hold, step, sine, ...)")
        mass = self.p[D.PP_MASS]
        cg = self.p[D.PP_CG:D.PP_CG + 3]
        R = K.rotation(*q0[3:])
        w = np.array([0.0, 0.0, -mass * self.platform.gravity])
        f_static = K.static_leg_forces(self.platform, q0, force=w, moment=np.cross(R @ cg, w))
        lengths = K.inverse(self.platform, q0)
        y = np.zeros(self.n_states)
        y[:6] = q0
        nh = self.nh
        x_eq = np.empty(6)
        for i, ch in enumerate(self.channels):
            c = ch.copy()
            c.set("force_const", -float(f_static[i]))
            c.set("mass", mass / 6.0)
            c.set("cmd_type", CL.CMD_CONST)
            yi = channel_equilibrium(c, float(lengths[i] - self.p[D.PP_LMIN + i]))
            y[self.nhead + i * nh:self.nhead + (i + 1) * nh] = yi[self.hyd]
            if self.shared_supply:
                y[D.Y_SUPPLY] = yi[CL.Y_PS]  # each leg's sixth of the unit is at the same pressure
            x_eq[i] = yi[CL.Y_X]
            blk = self.channel_block(i)
            blk[CL.W_Y_FULL:CL.W_Y_FULL + CL.N_STATES] = yi  # constant values of the other states
        # the pose the legs hold (each a little off its command, by the error that opens the valve
        # for the leakage): forward kinematics of the equilibrium leg lengths
        y[:6] = K.forward(self.platform, x_eq + self.p[D.PP_LMIN:D.PP_LMIN + 6], seed=q0).pose
        ps = self.channels[0].get("supply_pressure")
        head_s, head_r = ([ps], [ps * 1e3]) if self.shared_supply else ([], [])
        scale = np.concatenate([[0.01] * 6, np.ones(6), head_s, *(_hyd_scale(self.channels[0], self.hyd, ps),) * 6])
        idx = [i for i in range(self.n_states) if not (6 <= i < 12)]
        rscale = np.concatenate([[1.0] * 6, head_r, *(_hyd_rate_scale(self.channels[0], self.hyd, ps),) * 6])
        ridx = [i for i in range(self.n_states) if i >= 6]

        # the play operator (hysteresis / threshold) holds any input within its band: at rest its
        # output is the loop's current, so solve without it and set it afterwards (as for one channel)
        work = self.copy()
        work.set_channel("hysteresis", 0.0)
        work.set_channel("threshold", 0.0)
        play = [self.leg_state_index(i, k) for i in range(D.N_LEGS) for k, s_ in enumerate(self.hyd) if int(s_) == CL.Y_HYST]
        idx = [i for i in idx if i not in play]
        ridx = [i for i in ridx if i not in play]
        keep_u = [k for k in range(self.n_states) if k in idx]
        y, step = newton_polish(lambda yy: work.derivatives(yy, t), lambda yy: work.jacobian(yy, t), y, idx, ridx,
                                scale[keep_u], rscale[[k - 6 for k in ridx]])
        res = float(np.max(np.abs(work.derivatives(y, t)[ridx] / rscale[[k - 6 for k in ridx]])))
        if not np.isfinite(res) or (res > 1e-6 and step > 1e-9):
            raise PlatformSimulationError(
                f"no equilibrium found at pose {q0.tolist()} (largest scaled residual {res:.3g}): "
                "the legs cannot hold the payload there (check the supply pressure, areas and pose)", None)
        if play:
            aux = np.empty((1, D.N_AUX))
            DM.outputs(np.array([float(t)]), np.ascontiguousarray(y[None, :]), 1, work.p.copy(), aux)
            cur = aux[0, [len(D.AUX_NAMES) + i * len(D.LEG_AUX_NAMES) + D.LEG_AUX_NAMES.index("current")
                          for i in range(D.N_LEGS)]]
            for i, k in enumerate(play):
                y[k] = cur[i] / self.channels[i].get("rated_current")
        return y


def _hyd_scale(ch: Channel, hyd, ps):
    s = {CL.Y_P1: ps, CL.Y_P2: ps, CL.Y_P1L: ps, CL.Y_P2L: ps, CL.Y_XV: 1.0, CL.Y_VV: ch.get("valve_wn"),
         CL.Y_Z: 1e-5, CL.Y_LEAD: 1.0, CL.Y_HYST: 1.0, CL.Y_PS: ps, CL.Y_VDEM: 0.01 * ch.get("valve_velocity_gain"),
         CL.Y_DPF: ps * ch.get("area_cap"), CL.Y_COIL: 1.0, CL.Y_LEAD2: 1.0,
         CL.Y_ACF: 0.01 * ch.get("valve_velocity_gain"), CL.Y_OSC: ps * ch.get("area_cap")}
    return np.array([s[int(k)] for k in hyd])


def _hyd_rate_scale(ch: Channel, hyd, ps):
    wn = ch.get("valve_wn")
    s = {CL.Y_P1: ps * 1e3, CL.Y_P2: ps * 1e3, CL.Y_P1L: ps * 1e3, CL.Y_P2L: ps * 1e3, CL.Y_XV: wn,
         CL.Y_VV: wn * wn, CL.Y_Z: 1.0, CL.Y_LEAD: 1e3, CL.Y_HYST: 1e3, CL.Y_PS: ps * 1e3,
         CL.Y_VDEM: 1e-3 * ch.get("valve_velocity_gain") * ch.get("w0sq"),
         CL.Y_DPF: ps * ch.get("area_cap") / max(ch.get("dpf_tau"), 1e-3),
         CL.Y_COIL: 1.0 / max(ch.get("coil_tau"), 1e-3), CL.Y_LEAD2: 1e3,
         CL.Y_ACF: 0.01 * ch.get("valve_velocity_gain") / max(ch.get("acf_tau"), 1e-3),
         CL.Y_OSC: ps * ch.get("area_cap") / max(ch.get("osc_tau"), 1e-3)}
    return np.array([s[int(k)] for k in hyd])


@dataclass
class PlatformResult(RunResult):
    """Time series of one coupled run (SI).  ``y``: states (``state_names``), ``aux``: the
    diagnostics of dynamics_layout (origin and angular acceleration, pose command, and per
    leg its length, velocity, force, command, current, spool, friction, cushion areas,
    supply flow)."""

    model: PlatformModel = field(repr=False, kw_only=True)

    def pose(self) -> np.ndarray:
        return self.y[:self.n_valid, 0:6]

    def pose_rate(self) -> np.ndarray:
        return self.y[:self.n_valid, 6:12]

    def pose_command(self) -> np.ndarray:
        return self.aux[:self.n_valid, 6:12]

    def origin_acceleration(self) -> np.ndarray:
        return self.aux[:self.n_valid, 0:3]

    def angular_acceleration(self) -> np.ndarray:
        return self.aux[:self.n_valid, 3:6]

    def leg(self, name: str) -> np.ndarray:
        """(n, 6) leg diagnostic (dynamics_layout.LEG_AUX_NAMES) or hydraulic state (p1, p2, ...)."""
        n = self.n_valid
        if name == "ps":  # the supply pressure each leg's valve sees
            ps = self.y[:n, D.Y_SUPPLY] if self.model.shared_supply else np.full(n, self.model.channels[0].get("supply_pressure"))
            return np.repeat(ps[:, None], D.N_LEGS, axis=1)
        if name in D.LEG_AUX_NAMES:
            k = D.LEG_AUX_NAMES.index(name)
            cols = [len(D.AUX_NAMES) + i * len(D.LEG_AUX_NAMES) + k for i in range(D.N_LEGS)]
            return self.aux[:n, cols]
        if name in CL.STATE_NAMES and CL.STATE_NAMES.index(name) in list(self.model.hyd):
            k = list(self.model.hyd).index(CL.STATE_NAMES.index(name))
            cols = [self.model.leg_state_index(i, k) for i in range(D.N_LEGS)]
            out = self.y[:n, cols]
            if name in ("p1", "p2", "p1l", "p2l"):  # node pressures, each leg's own floor
                out = np.column_stack([c.node_pressures(out[:, i]) for i, c in enumerate(self.model.channels)])
            return out
        raise KeyError(name)

    def point_kinematics(self, point) -> tuple[np.ndarray, np.ndarray]:
        """Specific force (platform axes, m/s^2; +g upward at rest) and angular rate (platform
        axes, rad/s) at a platform-frame point: what an accelerometer / rate-gyro triad there
        measures.  a_p = a + alpha x r + w x (w x r), f = R^T (a_p - g)."""
        point = np.asarray(point, float)
        g = np.array([0.0, 0.0, -self.model.platform.gravity])
        q, qd = self.pose(), self.pose_rate()
        a, al = self.origin_acceleration(), self.angular_acceleration()
        R = K.rotations(q[:, 3:])
        w = np.einsum("nij,nj->ni", K.euler_rate_matrices(q[:, 3:]), qd[:, 3:])
        r = R @ point
        ap = a + np.cross(al, r) + np.cross(w, np.cross(w, r))
        f = np.einsum("nji,nj->ni", R, ap - g)   # R^T (a_p - g)
        wb = np.einsum("nji,nj->ni", R, w)
        return f, wb

    def series(self) -> dict[str, np.ndarray]:
        """The table's columns: the states, the pose command and each leg's diagnostics."""
        n = self.n_valid
        data = {name: self.y[:n, i] for i, name in enumerate(self.model.state_names())}
        data |= {name: self.aux[:n, i] for i, name in enumerate(D.AUX_NAMES)}
        for name in D.LEG_AUX_NAMES:
            vals = self.leg(name)
            for i in range(D.N_LEGS):
                data[f"leg{i + 1}.{name}"] = vals[:, i]
        return data


#: step-size controller of the platform runs: Gustafsson's predictive rule takes about 25 %
#: fewer steps than the PI rule on the platform cases at the same accuracy (bench/platform.py)
CONTROLLER = "predictive"


def run_platform(model: PlatformModel, y0: np.ndarray, t_end: float, t_eval: np.ndarray, *, rtol: float = 1e-6,
                 tstops=None, scenario: str = "", max_steps: int = 2_000_000, events: bool = True,
                 structured: bool = True, lap_events: bool = False, method: str = "rodas5p") -> PlatformResult:
    """Integrate the coupled platform from ``y0`` at t = 0 to ``t_end``; raise
    PlatformSimulationError (with the partial result) on failure.

    ``events``: restart at each leg's cushion entries, end-stop contacts and spool travel limits
    (and, with ``lap_events``, at the valve lap edges too).
    ``structured``: factor the solver's iteration matrix through the Jacobian's bordered
    block-diagonal structure (the legs' hydraulic states couple only to their own leg and to
    the rigid body): the same result, several times cheaper per step than a dense inverse.
    ``method``: the solver's method ("rodas5p", "rodas4" or "bdf", which keeps its Jacobian and
    factorisation over many steps: about 1.4x faster here at a 2x larger error)."""
    p = model.p.copy()
    p[D.PP_EVENTS_ON] = (2.0 if lap_events else 1.0) if events else 0.0
    autonomous = int(p[D.PP_CMD_KIND]) in (D.PCMD_CONST, D.PCMD_STEP)
    n_ev = D.EVENTS_PER_LEG * D.N_LEGS if events else 0
    t0 = time.perf_counter()
    res = solve(DM.rhs, DM.jac, 0.0, t_end, np.asarray(y0, float), p, t_eval=t_eval, rtol=rtol,
                atol=model.tolerances(rtol), tstops=tstops, events=DM.events if events else None, n_events=n_ev,
                handler=continue_at_event, max_steps=max_steps, state_names=model.state_names(),
                autonomous=autonomous, dfdt=None if autonomous else DM.dfdt,
                arrow=(model.nhead, model.nh) if structured else None, controller=CONTROLLER, method=method)
    wall = time.perf_counter() - t0
    n = res.n_valid
    aux = np.full((len(res.t), D.N_AUX), np.nan)
    if n:
        DM.outputs(np.ascontiguousarray(res.t), np.ascontiguousarray(res.y), n, p, aux)
    out = PlatformResult(scenario, model.platform.title, res.t, res.y, aux, n, res.status,
                         STATUS_TEXT.get(res.status, "unknown"), solver_stats(res, wall, model.n_states),
                         model=model, notes=list(model.notes))
    if res.status != 0:
        raise PlatformSimulationError(
            f"platform simulation failed at t = {res.t_final:.6g} s: {res.message}. "
            f"The {n} output rows up to that time are kept.", out)
    if not np.all(np.isfinite(res.y[:n])):
        raise PlatformSimulationError("the solver returned non-finite values without reporting a failure", out)
    return out


def leg_loads(model: PlatformModel, q, qd=None, qdd=None) -> np.ndarray:
    """Inverse dynamics: the six leg forces (N, + pushing the platform away from the base) that
    give the rigid body pose ``q`` the rates ``qd`` and accelerations ``qdd`` (pose coordinates:
    m, rad and their derivatives) under gravity -- the actuator loads of a manoeuvre (seed 000
    §2.2: 6,400 lb maximum rod load, all jacks extended, 1.25 g pitch-up; §2.3.4: 3,720 lb per
    jack at neutral).  Same Newton-Euler equations as the simulation (dynamics_model), which
    are linear in the leg forces: qdd = qdd(F = 0) + C F, so F = C^-1 (qdd - qdd(F = 0))."""
    q = np.ascontiguousarray(q, dtype=float)
    qd = np.zeros(6) if qd is None else np.ascontiguousarray(qd, dtype=float)
    qdd = np.zeros(6) if qdd is None else np.asarray(qdd, dtype=float)
    p = model.p.copy()
    ws = DM.workspace_array(p, DM.WS_MAIN)
    DM.leg_geometry(q, qd, p, ws)
    free = np.empty(6)
    C = np.empty(36)
    DM.body_acceleration(q, qd, np.zeros(6), p, ws, free, C, True)
    try:
        return np.linalg.solve(C.reshape(6, 6), qdd - free)
    except np.linalg.LinAlgError:
        raise InputError("pose", q.tolist(), "is a singular configuration: the legs cannot carry every load there") from None


#: seed 000's actuator loads: §2.2 the largest rod load (all jacks extended, 1.25 g pitch-up) and
#: §2.3.4 the load per jack at neutral, lbf as printed
SEED_LEG_LOADS_LBF = {"maximum": 6400.0, "neutral": 3720.0}
SEED_LEG_LOADS_TEXT = (f"seed 000 §2.2: {SEED_LEG_LOADS_LBF['maximum']:,.0f} lbf, all jacks extended, 1.25 g pitch-up; "
                       f"§2.3.4: {SEED_LEG_LOADS_LBF['neutral']:,.0f} lbf per jack at neutral")


def leg_load_case(model: PlatformModel, q, qd=None, qdd=None) -> dict:
    """The leg loads of one manoeuvre state (:func:`leg_loads`) with the pose, the leg lengths,
    the extremes and the moving mass: what ``hydroservo platform loads`` reports (SI)."""
    q = np.asarray(q, float)
    qd = np.zeros(6) if qd is None else np.asarray(qd, float)
    qdd = np.zeros(6) if qdd is None else np.asarray(qdd, float)
    f = leg_loads(model, q, qd, qdd)
    return {"pose": q.tolist(), "pose_rate": qd.tolist(), "pose_acceleration": qdd.tolist(), "leg_forces": f.tolist(),
            "leg_lengths": K.inverse(model.platform, q).tolist(), "max_leg_force": float(np.max(f)),
            "min_leg_force": float(np.min(f)), "moving_mass": float(model.p[D.PP_MASS])}
