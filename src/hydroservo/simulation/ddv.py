"""Seed 002 direct-drive servovalve: parameters, step and frequency responses, calc ``ddv_response``.

Source: seed 002 (Warm Gas TVC Design Study, final technical report, NASA contract NAS8-28651) §3.1-3.4: the
permanent-magnet torque motor (eqs. 1-5), the spool valve with radial
clearance and underlap (eqs. 10-16), the chamber compressibility (eqs. 17-18),
the piston load (eq. 19), the spool-end orifice damping (eqs. 20-22) and the
published performance (§3.3: settling times of the load flow after current
steps, 90 degrees of phase lag at about 117 Hz with -3 dB, 1 A amplitude).
The compiled equations are in :mod:`hydroservo.simulation.ddv_model`; the
derivations, the parameter reasoning and the comparison with the seed in
docs/physics/direct-drive-servovalve.md.

The seed prints the valve's geometry (slots, clearance, underlap, damping
orifice), the 200 lbf spool force at the 0.020 in stroke and the coil
(2.5 ohm, 4 A, 28 V) but none of the torque-motor constants, the armature
inertia or its test load; :data:`DEFAULTS` holds the values used for those,
each with its reasoning.

Python API (SI floats inside, quantity strings at the calc boundary)::

    prm = DDVParameters.from_design(load_design("examples/direct-drive-servovalve.toml"))
    valve_steps(prm)                  # settling times of the seed's four current steps
    frequency_response(prm, [50, 100, 150])   # gain / phase of load flow over current
    phase_90(prm)                     # the frequency of -90 degrees and the gain there
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from hydroservo import units
from hydroservo.calcs.fluid import orifice_flow_constant
from hydroservo.calcs.registry import I, O, Q, T, calc
from hydroservo.errors import CalculationError, InputError
from hydroservo.fluids import bulk_modulus as _bulk
from hydroservo.fluids import get_fluid
from hydroservo.simulation import ddv_model as M
from hydroservo.simulation.solver import solve

IN = 0.0254
LBF = units.parse("1 lbf", "N")
PSI = units.parse("1 psi", "Pa")

#: Values the seed does not print, with the reason for each (SI).
DEFAULTS: dict[str, tuple[float, str]] = {
    "max_current": (4.0, "A: seed 002 §3.4, the coils 'require power of 4 amps' -> 100 % current; "
                         "the 200 lbf and the 0.020 in stroke are taken at this current"),
    "supply_voltage": (28.0, "V: seed 002 §3.4, 28 +- 4 V (amplifier output limit)"),
    "coil_resistance": (2.5, "ohm: seed 002 §3.4, approximately 2.5 ohm"),
    "coil_inductance": (0.022, "H: magnetic-circuit estimate L = mu0 N^2 A_pole / (2 g) with N = 500 turns "
                               "(seed §3.4), the 0.135 in air gap (seed §3.4) and a 0.75 in^2 pole face (the face "
                               "that carries 200 lbf at 0.6 T polarising flux); assumed"),
    "amplifier_bandwidth": (1000.0, "Hz: current-feedback servo amplifier; sets eq. 1's r_p = 2 pi f L - R "
                                    "(Moog practice: current loop well above the valve); assumed"),
    "magnetic_spring_ratio": (0.2, "K_m / K_a: magnetic-spring estimate 4 B0^2 A_pole / (mu0 g) at the pole faces "
                                   "(0.6 T, 0.75 in^2, 0.135 in), referred to the spool by the lever ratio 1.62 "
                                   "(24 % of the gap at 0.020 in, seed §3.5 item 2); only K_a - K_m matters"),
    "moving_mass": (0.7, "kg: J_a / r^2 + spool.  Armature 2.75 x 1 x 0.75 in steel (0.27 kg, J = 1.2e-4 kg m^2) "
                         "plus 25 % for torsion bar, shaft and stem, on a spool arm r = 0.62 in (pole arm 1.0 in over "
                         "the lever ratio 1.62 of seed §3.5 item 2: 24 % of the 0.135 in gap for 0.020 in), plus a "
                         "0.06 kg spool; assumed"),
    "spool_diameter": (0.5 * IN, "m: the seed's leak constant 1.57 C_r^3 / (12 l mu) is pi D c^3 / (12 l mu) "
                                 "with D = 0.5 in (seed §3.2, eqs. 20-21)"),
    "wetted_length": (1.0 * IN, "m: spool land length in the bore, for the film-shear damping mu pi D l / c_r; "
                                "assumed"),
    "damping_length": (0.25 * IN, "m: the seed's 'length of path of viscous flow' l (Fig. 3.2-3, not legible): "
                                  "the sealing land between the supply groove and the spool end, half a spool "
                                  "diameter; assumed"),
    "eccentricity_ratio": (0.0, "epsilon / c_r of the leak path: concentric spool (the seed's K allows "
                                "1 + 1.5 (eps / c_r)^2)"),
    "end_volume": (0.03 * IN ** 3, "m^3: oil in each end plug at null (0.196 in^2 spool end x 0.1 in plus the "
                                    "orifice passage); assumed"),
    "discharge_coefficient": (0.61, "seed 002 §3.2 eq. 13: Cd = 0.61 (lands and end-plug orifices)"),
    "velocity_coefficient": (0.98, "Cv of the metering jets (Merritt 1967 §4.4); seed Table 3.3-I lists C_v"),
    "jet_angle": (math.radians(69.0), "rad: jet angle of a sharp-edged port (von Mises, Merritt 1967 §4.4); "
                                      "seed Table 3.3-I lists theta"),
    "return_pressure": (50.0 * PSI, "Pa: aircraft return-line pressure (as the example design file); assumed"),
    "air_fraction": (0.002, "free gas 0.2 % by volume at 1 atm: the air the oil releases at low pressure; "
                            "it lets an emptying end chamber fall to about zero absolute instead of to "
                            "unbounded negative pressure; assumed"),
    "temperature": (units.parse("100 degF", "K"), "K: the usual servovalve test temperature (fluid at about "
                                                  "100 degF); the seed does not give the simulation's temperature"),
    "piston_area": (4.0 * IN ** 2, "m^2: flow-metering test piston (seed Fig. 3.2-3: 'the speed of the piston "
                                   "is a good measure of the controlled flow rate'); assumed"),
    "neutral_length": (2.0 * IN, "m: the seed's L (eq. 18), each chamber 8 in^3 at neutral; assumed"),
    "load_mass": (0.01 * LBF / IN, "kg: 0.01 lbf s^2/in piston and rod (1.75 kg); load resonance near 1 kHz, "
                                   "far above the valve; assumed"),
    "load_pressure_fraction": (0.05, "test-load damper B = f p_s A_p^2 / Q_rated: 5 % of supply across the piston "
                                     "at rated flow, so the valve works near no-load; assumed"),
    "damping_model": ("quasi-static", "spool-end chambers: 'quasi-static' = the seed's closed form eqs. 20-21 "
                                      "(incompressible oil, held above the cavitation pressure); 'compressible' = "
                                      "each end chamber a compressible volume with entrained air"),
    "cavitation_pressure": (0.0, "Pa absolute: the oil holds no tension (MIL-H-5606 vapour pressure < 1 kPa)"),
    "transition_fraction": (1e-4, "orifice law made smooth below 0.01 % of supply (0.3 psi at 3000 psi); "
                                  "the end-plug orifices, whose drop at rest is a few kPa, 100 times lower"),
}

#: The seed's current steps (fractions of max current) and its settling times (§3.3).
SEED_STEPS = (
    ("0_to_25pct", 0.0, 0.25, 7e-3),
    ("25_to_0pct", 0.25, 0.0, 6e-3),
    ("0_to_100pct", 0.0, 1.0, 14e-3),
    ("100_to_minus100pct", 1.0, -1.0, 19e-3),
)


def _d(name: str) -> float:
    return DEFAULTS[name][0]


def _positive(name: str, value: float) -> float:
    if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
        raise InputError(name, value, "must be a positive finite value")
    return float(value)


@dataclass
class DDVParameters:
    """Every constant of the direct-drive servovalve model, SI.

    Seed values: supply_pressure, slot_count x slot_width, diametral_clearance,
    underlap, damping_orifice_diameter, spool_force, spool_stroke, max_current,
    coil_resistance, supply_voltage, fluid (seed 002 §3).  The rest are
    :data:`DEFAULTS`.  Derived values (force constant, stiffnesses, leak
    conductance, amplifier resistance) are properties, so changing one input
    changes them consistently.
    """

    supply_pressure: float
    spool_force: float
    spool_stroke: float
    slot_count: int
    slot_width: float
    diametral_clearance: float
    underlap: tuple[float, float, float, float]
    damping_orifice_diameter: float
    rated_flow: float
    return_pressure: float = _d("return_pressure")
    max_current: float = _d("max_current")
    supply_voltage: float = _d("supply_voltage")
    coil_resistance: float = _d("coil_resistance")
    coil_inductance: float = _d("coil_inductance")
    amplifier_bandwidth: float = _d("amplifier_bandwidth")
    magnetic_spring_ratio: float = _d("magnetic_spring_ratio")
    moving_mass: float = _d("moving_mass")
    spool_diameter: float = _d("spool_diameter")
    wetted_length: float = _d("wetted_length")
    damping_length: float = _d("damping_length")
    eccentricity_ratio: float = _d("eccentricity_ratio")
    end_volume: float = _d("end_volume")
    discharge_coefficient: float = _d("discharge_coefficient")
    velocity_coefficient: float = _d("velocity_coefficient")
    jet_angle: float = _d("jet_angle")
    flow_forces: bool = True
    density: float = field(default_factory=lambda: get_fluid("MIL-H-5606").density)
    viscosity: float = field(default_factory=lambda: float(get_fluid("MIL-H-5606").dynamic_viscosity(_d("temperature"))))
    bulk_modulus: float = field(default_factory=lambda: get_fluid("MIL-H-5606").bulk_modulus)
    air_fraction: float = _d("air_fraction")
    piston_area: float = _d("piston_area")
    neutral_length: float = _d("neutral_length")
    load_mass: float = _d("load_mass")
    load_damping: float | None = None  # None: from load_pressure_fraction and the rated flow
    load_spring: float = 0.0
    load_pressure_fraction: float = _d("load_pressure_fraction")
    transition_fraction: float = _d("transition_fraction")
    damping_model: str = _d("damping_model")  # type: ignore[assignment]
    cavitation_pressure: float = _d("cavitation_pressure")

    def __post_init__(self) -> None:
        if self.damping_model not in ("quasi-static", "compressible"):
            raise InputError("damping_model", self.damping_model, "must be 'quasi-static' or 'compressible'")
        for name in ("supply_pressure", "spool_force", "spool_stroke", "slot_width", "diametral_clearance",
                     "damping_orifice_diameter", "rated_flow", "max_current", "supply_voltage", "coil_resistance",
                     "coil_inductance", "amplifier_bandwidth", "moving_mass", "spool_diameter", "wetted_length",
                     "damping_length", "end_volume", "discharge_coefficient", "density", "viscosity",
                     "bulk_modulus", "piston_area", "neutral_length", "load_mass"):
            _positive(name, getattr(self, name))
        if not (isinstance(self.slot_count, int) and self.slot_count >= 1):
            raise InputError("slot_count", self.slot_count, "must be a whole number of at least 1")
        if not 0.0 <= self.magnetic_spring_ratio < 1.0:
            raise InputError("magnetic_spring_ratio", self.magnetic_spring_ratio,
                             "must be within [0, 1): a magnetic spring as stiff as the pivot leaves the armature unstable")
        if not 0.0 <= self.return_pressure < self.supply_pressure:
            raise InputError("return_pressure", self.return_pressure, f"must be within [0, supply_pressure = {self.supply_pressure:g} Pa)")
        if len(self.underlap) != 4 or any(abs(u) >= self.spool_stroke for u in self.underlap):
            raise InputError("underlap", self.underlap, f"must be four lap values smaller than the stroke {self.spool_stroke:g} m")
        if self.damping_orifice_diameter > self.spool_diameter:
            raise InputError("damping_orifice_diameter", self.damping_orifice_diameter,
                             f"must not exceed the spool diameter {self.spool_diameter:g} m")
        if not 0.0 <= self.eccentricity_ratio <= 1.0:
            raise InputError("eccentricity_ratio", self.eccentricity_ratio, "must be within [0, 1]")
        if self.air_fraction < 0 or self.air_fraction >= 0.5:
            raise InputError("air_fraction", self.air_fraction, "must be within [0, 0.5)")
        if self.end_volume <= self.end_area * self.spool_stroke * 1.5:
            raise InputError("end_volume", self.end_volume,
                             f"must exceed 1.5 x the spool-end swept volume ({1.5 * self.end_area * self.spool_stroke:.3g} m^3)")
        if self.amp_resistance < 0:
            raise InputError("amplifier_bandwidth", self.amplifier_bandwidth,
                             f"must be at least R / (2 pi L) = {self.coil_resistance / (2 * math.pi * self.coil_inductance):.3g} Hz")

    # --- derived constants ---------------------------------------------------------
    @property
    def area_gradient(self) -> float:
        """W of eq. 10: slot count x slot width."""
        return self.slot_count * self.slot_width

    @property
    def radial_clearance(self) -> float:
        return 0.5 * self.diametral_clearance

    @property
    def force_constant(self) -> float:
        """K_f = K_t / r = spool force / max current (the blocked force at full current)."""
        return self.spool_force / self.max_current

    @property
    def net_stiffness(self) -> float:
        """K_a - K_m referred to the spool: the full force moves the unloaded spool its full stroke."""
        return self.spool_force / self.spool_stroke

    @property
    def pivot_stiffness(self) -> float:
        return self.net_stiffness / (1.0 - self.magnetic_spring_ratio)

    @property
    def magnetic_stiffness(self) -> float:
        return self.pivot_stiffness * self.magnetic_spring_ratio

    @property
    def spool_natural_frequency(self) -> float:
        """Undamped natural frequency sqrt((K_a - K_m) / m) / (2 pi), Hz (seed eq. 4)."""
        return math.sqrt(self.net_stiffness / self.moving_mass) / (2.0 * math.pi)

    @property
    def amp_resistance(self) -> float:
        """r_p of eq. 1: the armature circuit's break (R + r_p) / L at the amplifier bandwidth."""
        return 2.0 * math.pi * self.amplifier_bandwidth * self.coil_inductance - self.coil_resistance

    @property
    def end_area(self) -> float:
        return math.pi / 4.0 * self.spool_diameter ** 2

    @property
    def orifice_constant(self) -> float:
        """sqrt(2 / rho): the seed's 158 in^2/(s lbf^0.5) (calcs.fluid.orifice_flow_constant)."""
        return orifice_flow_constant(self.density)

    @property
    def leak_conductance(self) -> float:
        """The seed's K (eqs. 20-21): pi D c_r^3 (1 + 1.5 (eps/c_r)^2) / (12 mu l), the laminar
        eccentric-annulus conductance of the clearance between supply groove and spool end."""
        c = self.radial_clearance
        return (math.pi * self.spool_diameter * c ** 3 * (1.0 + 1.5 * self.eccentricity_ratio ** 2)
                / (12.0 * self.viscosity * self.damping_length))

    @property
    def damping_orifice_coef(self) -> float:
        """Cd A_o sqrt(2/rho) of one end-plug orifice (the seed's 96 A_o = 158 x 0.61 A_o)."""
        return self.discharge_coefficient * math.pi / 4.0 * self.damping_orifice_diameter ** 2 * self.orifice_constant

    @property
    def viscous_damping(self) -> float:
        """Film shear of the spool lands, mu pi D l / c_r (Newtonian Couette flow)."""
        return self.viscosity * math.pi * self.spool_diameter * self.wetted_length / self.radial_clearance

    @property
    def flow_force_coef(self) -> float:
        """2 Cd Cv cos(theta) of the steady flow force (Merritt 1967 §4.4; seed Table 3.3-I F_s, C_v, theta)."""
        if not self.flow_forces:
            return 0.0
        return 2.0 * self.discharge_coefficient * self.velocity_coefficient * math.cos(self.jet_angle)

    @property
    def test_load_damping(self) -> float:
        if self.load_damping is not None:
            return self.load_damping
        return self.load_pressure_fraction * self.supply_pressure * self.piston_area ** 2 / self.rated_flow

    @property
    def load_natural_frequency(self) -> float:
        """Hydraulic natural frequency of the test load, sqrt(4 beta A_p^2 / (V_t M)) / 2 pi (seed eq. 9)."""
        vt = 2.0 * self.piston_area * self.neutral_length
        return math.sqrt(4.0 * self.bulk_modulus * self.piston_area ** 2 / (vt * self.load_mass)) / (2.0 * math.pi)

    def with_(self, **changes: Any) -> "DDVParameters":
        """A copy with some fields changed (validated again)."""
        return dataclasses.replace(self, **changes)

    # --- construction ----------------------------------------------------------------
    @classmethod
    def from_inputs(cls, *, rated_flow: float, supply_pressure: float, spool_force: float, spool_stroke: float,
                    diametral_clearance: float, underlap_per_land: float, damping_orifice_diameter: float,
                    slot_count: int, slot_width: float, fluid: str = "MIL-H-5606",
                    temperature: float | None = None, **extra: Any) -> "DDVParameters":
        """From the seed's quantities (the inputs of calc ``ddv_response``), SI floats.

        The fluid preset gives density (its reference value: 0.0309 lbf/in^3, the
        seed's 158), bulk modulus and the viscosity at ``temperature``
        (default 200 degF)."""
        fl = get_fluid(fluid)
        temp = _d("temperature") if temperature is None else temperature
        u = float(underlap_per_land)
        return cls(supply_pressure=supply_pressure, spool_force=spool_force, spool_stroke=spool_stroke,
                   slot_count=int(slot_count), slot_width=slot_width, diametral_clearance=diametral_clearance,
                   underlap=(u, u, u, u), damping_orifice_diameter=damping_orifice_diameter, rated_flow=rated_flow,
                   density=fl.density, viscosity=float(fl.dynamic_viscosity(temp)), bulk_modulus=fl.bulk_modulus,
                   **extra)

    @classmethod
    def from_design(cls, design) -> "DDVParameters":
        """From a design file's [fluid], [supply], [servovalve] and [servovalve.direct_drive].

        The laps of [servovalve.lap] map onto the seed's lands: p_a -> land 1
        (P->C1), a_t -> land 2 (C1->T), b_t -> land 3 (C2->T), p_b -> land 4
        (P->C2); underlap = -lap.  Fields the file leaves out take :data:`DEFAULTS`.
        """
        from hydroservo.analysis.derived import derive

        sv = design.servovalve
        dd = sv.direct_drive
        if dd is None:
            raise InputError("servovalve.direct_drive", "<missing>", "is needed by the direct-drive servovalve model (seed 002 §3)")
        if sv.spool_stroke is None:
            raise InputError("servovalve.spool_stroke", "<missing>", "is needed by the direct-drive servovalve model")
        if dd.damping_orifice_diameter is None:
            raise InputError("servovalve.direct_drive.damping_orifice_diameter", "<missing>",
                             "is needed by the direct-drive servovalve model (seed 002 §3.4: 0.014 in)")
        if dd.diametral_clearance <= 0:
            raise InputError("servovalve.direct_drive.diametral_clearance", dd.diametral_clearance,
                             "must be positive for the direct-drive servovalve model (seed 002: 0.0005 in)")
        fs = derive(design).fluid
        lap = sv.lap
        kw: dict[str, Any] = {}
        for name in ("coil_resistance", "coil_inductance"):
            if getattr(sv, name) is not None:
                kw[name] = getattr(sv, name)
        for name in ("moving_mass", "magnetic_spring_ratio", "spool_diameter", "end_volume", "damping_length",
                     "amplifier_bandwidth", "supply_voltage"):
            v = getattr(dd, name)
            if v is not None:
                kw[name] = v
        if design.fluid.air_content > 0:
            kw["air_fraction"] = design.fluid.air_content
        return cls(supply_pressure=design.supply.pressure, return_pressure=design.supply.return_pressure,
                   spool_force=dd.spool_force, spool_stroke=sv.spool_stroke, slot_count=dd.slot_count,
                   slot_width=dd.slot_width, diametral_clearance=dd.diametral_clearance,
                   underlap=(-lap.p_a, -lap.a_t, -lap.b_t, -lap.p_b),
                   damping_orifice_diameter=dd.damping_orifice_diameter, rated_flow=sv.rated_flow,
                   max_current=sv.rated_current, density=fs.density, viscosity=fs.dynamic_viscosity,
                   bulk_modulus=fs.bulk_modulus, **kw)

    # --- the compiled model's parameter vector --------------------------------------
    def vector(self) -> np.ndarray:
        p = np.zeros(M.N_PARAMS)

        def put(name: str, value: float) -> None:
            p[M.PARAM_SLICES[name].start] = value

        put("supply_pressure", self.supply_pressure)
        put("return_pressure", self.return_pressure)
        put("p_atm", _bulk.P_ATM)
        put("orifice_constant", self.orifice_constant)
        put("bulk_modulus", self.bulk_modulus)
        put("air_fraction", self.air_fraction)
        put("polytropic", 1.0)
        put("dp_transition", self.transition_fraction * self.supply_pressure)
        put("dp_transition_end", 1e-2 * self.transition_fraction * self.supply_pressure)
        put("area_gradient", self.area_gradient)
        put("radial_clearance", self.radial_clearance)
        for k, u in enumerate(self.underlap):
            put(f"underlap_{k + 1}", u)
        put("discharge_coefficient", self.discharge_coefficient)
        put("flow_force_coef", self.flow_force_coef)
        put("force_constant", self.force_constant)
        put("net_stiffness", self.net_stiffness)
        put("moving_mass", self.moving_mass)
        put("viscous_damping", self.viscous_damping)
        put("coil_resistance", self.coil_resistance)
        put("coil_inductance", self.coil_inductance)
        put("amp_resistance", self.amp_resistance)
        put("supply_voltage", self.supply_voltage)
        put("end_area", self.end_area)
        put("end_volume", self.end_volume)
        put("leak_conductance", self.leak_conductance)
        put("damping_orifice_coef", self.damping_orifice_coef)
        put("damping_mode", 1.0 if self.damping_model == "compressible" else 0.0)
        put("cavitation_pressure", self.cavitation_pressure - _bulk.P_ATM)
        put("piston_area", self.piston_area)
        put("neutral_length", self.neutral_length)
        put("load_mass", self.load_mass)
        put("load_damping", self.test_load_damping)
        put("load_spring", self.load_spring)
        put("min_volume", 1e-3 * self.end_volume)
        return p


def _params_of(obj) -> DDVParameters:
    if isinstance(obj, DDVParameters):
        return obj
    from hydroservo.design.schema import Design

    if isinstance(obj, Design):
        return DDVParameters.from_design(obj)
    raise InputError("design_or_params", type(obj).__name__, "must be a Design or DDVParameters")


# ---------------------------------------------------------------------------------------
# Closed forms used to check the model
# ---------------------------------------------------------------------------------------


#: The closed form of the spool-end pressure (seed eqs. 20-21), the model's own function.
end_pressure_quasi_static = M.end_pressure_quasi_static


def end_pressure_seed_form(spool_velocity: float, supply_pressure: float, return_pressure: float,
                           leak_conductance: float, orifice_coef: float, end_area: float) -> float:
    """The seed's closed form eq. 20 as printed (with its C_1, C_12, Z_1, Z_2, S_1; x_1d = x'),
    for comparison with :func:`end_pressure_quasi_static` (same root, different algebra)."""
    c1 = leak_conductance / orifice_coef
    c12 = c1 * end_area / orifice_coef
    z1 = 2.0 * supply_pressure * c1 ** 2
    z2 = (supply_pressure - return_pressure) * c1 ** 2
    s1 = math.copysign(1.0, spool_velocity + leak_conductance * (supply_pressure - return_pressure) / end_area)
    return ((s1 + z1 + 2.0 * c12 * spool_velocity) - s1 * math.sqrt(1.0 + 4.0 * s1 * (z2 + c12 * spool_velocity))) / (2.0 * c1 ** 2)


def land_flow(discharge_coefficient: float, area: float, orifice_constant: float, pressure_drop: float) -> float:
    """Seed 002 eqs. 13-14: Q = 158 Cd A sqrt(dp) with the sign of dp (158 = sqrt(2/rho))."""
    return math.copysign(discharge_coefficient * area * orifice_constant * math.sqrt(abs(pressure_drop)), pressure_drop)


# ---------------------------------------------------------------------------------------
# Runs
# ---------------------------------------------------------------------------------------


@dataclass
class DDVRun:
    """Output of one run: times, states (rows) and the diagnostics of ddv_model.AUX_NAMES."""

    t: np.ndarray
    y: np.ndarray
    aux: np.ndarray
    stats: dict

    def column(self, name: str) -> np.ndarray:
        if name in M.STATE_NAMES:
            return self.y[:, M.STATE_NAMES.index(name)]
        if name in M.AUX_NAMES:
            return self.aux[:, M.AUX_NAMES.index(name)]
        raise InputError("column", name, f"is not a state ({', '.join(M.STATE_NAMES)}) or output ({', '.join(M.AUX_NAMES)})")


def tolerances(prm: DDVParameters, rtol: float) -> np.ndarray:
    """Absolute tolerances: rtol x the natural scale of each state."""
    vmax = 2.0 * prm.spool_stroke * 2.0 * math.pi * 300.0
    scales = {"i": prm.max_current, "x": prm.spool_stroke, "v": vmax, "pe1": prm.supply_pressure,
              "pe2": prm.supply_pressure, "p1": prm.supply_pressure, "p2": prm.supply_pressure,
              "y": prm.neutral_length, "yd": prm.rated_flow / prm.piston_area}
    return np.array([rtol * scales[n] for n in M.STATE_NAMES])


def null_state(prm: DDVParameters, p: np.ndarray | None = None) -> np.ndarray:
    """Rest state at zero current: spool at null, end chambers at their leak/orifice balance
    (:func:`end_pressure_quasi_static` at zero velocity), load chambers where the lands'
    flows balance (found on the model's own right-hand side)."""
    from scipy.optimize import brentq

    p = prm.vector() if p is None else p
    y = np.zeros(M.N_STATES)
    pe = end_pressure_quasi_static(0.0, prm.supply_pressure, prm.return_pressure, prm.leak_conductance,
                                   prm.damping_orifice_coef, prm.end_area)
    y[M.Y_PE1] = y[M.Y_PE2] = pe
    d = np.zeros(M.N_STATES)
    aux = np.zeros(M.N_AUX)
    pc = p.copy()
    pc[M.P_CMD_TYPE] = M.CMD_STEPS
    pc[M.P_N_STEPS] = 0

    def net(pressure: float, k: int) -> float:
        yy = y.copy()
        yy[M.Y_P1] = yy[M.Y_P2] = pressure
        M.evaluate(0.0, yy, pc, d, aux, True)
        return (aux[M.A_Q1] - aux[M.A_Q2]) if k == 1 else (aux[M.A_Q4] - aux[M.A_Q3])

    lo, hi = prm.return_pressure, prm.supply_pressure
    y[M.Y_P1] = brentq(net, lo, hi, args=(1,), xtol=1e-6)
    y[M.Y_P2] = brentq(net, lo, hi, args=(2,), xtol=1e-6)
    return y


def simulate(prm: DDVParameters, *, t_end: float, dt_out: float, steps: list[tuple[float, float]] | None = None,
             sine: tuple[float, float, float, float] | None = None, y0: np.ndarray | None = None,
             rtol: float = 1e-6, overrides: dict[str, float] | None = None) -> DDVRun:
    """Integrate the model from ``y0`` (default :func:`null_state`) to ``t_end``.

    ``steps``: [(time, current A), ...] a staircase held from each time (jumps are
    solver tstops); ``sine``: (offset A, amplitude A, frequency Hz, start s).
    Output every ``dt_out`` seconds.  ``overrides`` sets slots of the compiled
    model's parameter vector by name (ddv_model.PARAM_NAMES), for experiments
    such as switching a force off.
    """
    p = prm.vector()
    for name, value in (overrides or {}).items():
        if name not in M.PARAM_SLICES:
            raise InputError("overrides", name, f"is not a model parameter ({', '.join(M.PARAM_NAMES)})")
        p[M.PARAM_SLICES[name].start] = value
    tstops = None
    if sine is not None:
        off, amp, f, t0 = sine
        p[M.P_CMD_TYPE] = M.CMD_SINE
        p[M.P_SINE_OFFSET], p[M.P_SINE_AMPLITUDE], p[M.P_SINE_FREQUENCY], p[M.P_SINE_T0] = off, amp, f, t0
    else:
        steps = steps or []
        if len(steps) > M.MAX_STEPS:
            raise InputError("steps", len(steps), f"must hold at most {M.MAX_STEPS} levels")
        p[M.P_CMD_TYPE] = M.CMD_STEPS
        p[M.P_N_STEPS] = len(steps)
        for k, (ts, cur) in enumerate(steps):
            p[M.P_STEP_T + k] = ts
            p[M.P_STEP_I + k] = cur
        stops = sorted(ts for ts, _ in steps if 0.0 < ts < t_end)
        tstops = np.array(stops) if stops else None
    if y0 is None:
        y0 = null_state(prm, p)
    n = int(round(t_end / dt_out))
    t_eval = np.linspace(0.0, t_end, n + 1)
    res = solve(M.rhs, None, 0.0, t_end, y0, p, t_eval=t_eval, rtol=rtol, atol=tolerances(prm, rtol),
                tstops=tstops, state_names=M.STATE_NAMES, max_steps=2_000_000)
    if not res.success:
        raise CalculationError(f"direct-drive servovalve simulation failed: {res.message}")
    aux = np.zeros((res.t.size, M.N_AUX))
    M.outputs(res.t, np.ascontiguousarray(res.y), p, aux)
    return DDVRun(res.t, res.y, aux, {"steps": res.n_steps, "rejected": res.n_rejected, "rhs": res.n_rhs})


def settling_time(t: np.ndarray, q: np.ndarray, t_step: float, q_initial: float, q_final: float,
                  band: float = 0.05, t_stop: float = math.inf) -> float:
    """Time after ``t_step`` from which ``q`` stays within ``band`` of the final flow.

    The band is ``band`` x |q_final|; for a step to (about) zero flow, where that
    band would vanish, ``band`` x |q_final - q_initial| (the step size).  The
    last exit from the band is interpolated between samples.
    """
    ref = abs(q_final)
    if ref < band * abs(q_final - q_initial):
        ref = abs(q_final - q_initial)
    tol = band * ref
    m = (t >= t_step) & (t < t_stop)
    tt, err = t[m], np.abs(q[m] - q_final) - tol
    out = np.nonzero(err > 0)[0]
    if out.size == 0:
        return 0.0
    k = out[-1]
    if k + 1 >= tt.size:
        raise CalculationError(f"flow has not settled within {band:.0%} by the end of the run (t = {tt[-1]:.4g} s)")
    # err crosses zero between samples k and k + 1
    frac = err[k] / (err[k] - err[k + 1])
    return float(tt[k] + frac * (tt[k + 1] - tt[k]) - t_step)


def step_runs(design_or_params, *, hold: float = 0.06, dt_out: float = 2e-5) -> dict[tuple[float, float], DDVRun]:
    """The two current sequences of scenario ``valve-steps``: 0 -> 25 % -> 0 and
    0 -> 100 % -> -100 % of max current, the first step at 0.2 ``hold`` and each level
    held ``hold`` seconds.  Keys: the two levels as fractions of max current."""
    prm = _params_of(design_or_params)
    imax = prm.max_current
    runs = {}
    for seq in ((0.25, 0.0), (1.0, -1.0)):
        t1 = 0.2 * hold
        t2 = t1 + hold
        runs[seq] = simulate(prm, t_end=t2 + hold, dt_out=dt_out, steps=[(t1, seq[0] * imax), (t2, seq[1] * imax)])
    return runs


def valve_steps(design_or_params, *, hold: float = 0.06, dt_out: float = 2e-5,
                runs: dict[tuple[float, float], DDVRun] | None = None) -> dict[str, float]:
    """Scenario ``valve-steps`` (seed 002 §3.3, Fig. 3.3-2): current steps 0 -> 25 % -> 0 and
    0 -> 100 % -> -100 % of max current (:func:`step_runs`), each level held ``hold``
    seconds; the settling time of the load flow (QLD1 = A_p y') to within 5 % of its
    final value after each step (see :func:`settling_time`).

    Returns SI metrics: ``settling_time_<step>`` for the seed's four steps,
    ``overshoot_<step>`` (load flow beyond its final value, fraction of the step),
    the steady flows at 25 % and 100 % (``flow_25pct``, ``flow_100pct``), the spool
    displacement and load pressure at 100 %, the peak spool velocity and the peak
    amplifier voltage.
    """
    prm = _params_of(design_or_params)
    if runs is None:
        runs = step_runs(prm, hold=hold, dt_out=dt_out)
    out: dict[str, float] = {}
    t1 = 0.2 * hold
    t2 = t1 + hold
    for seq, run in runs.items():
        t, q = run.t, run.column("load_flow")
        k_mid = int(np.searchsorted(t, t2)) - 1
        q_mid, q_end = float(q[k_mid]), float(q[-1])
        for name, i0, i1, _ in SEED_STEPS:
            if (i0, i1) == (0.0, seq[0]):
                ts, qa, qb = t1, 0.0, q_mid
            elif (i0, i1) == seq:
                ts, qa, qb = t2, q_mid, q_end
            else:
                continue
            out[f"settling_time_{name}"] = settling_time(t, q, ts, qa, qb, t_stop=ts + hold)
            seg = (t >= ts) & (t < ts + hold)
            dq = qb - qa
            out[f"overshoot_{name}"] = max(0.0, float(np.max((q[seg] - qb) / dq))) if dq != 0 else 0.0
        if seq == (0.25, 0.0):
            out["flow_25pct"] = q_mid
        else:
            out["flow_100pct"] = q_mid
            out["spool_100pct"] = float(run.column("x")[k_mid])
            out["load_pressure_100pct"] = float(run.column("load_pressure")[k_mid])
            out["peak_spool_velocity"] = float(np.max(np.abs(run.column("v"))))
            out["peak_amplifier_voltage"] = float(np.max(np.abs(run.column("amplifier_voltage"))))
    return out


def _fundamental(t: np.ndarray, x: np.ndarray, f: float) -> complex:
    """Complex amplitude of the fundamental of ``x`` over the whole samples given
    (uniform samples spanning whole periods, end point excluded)."""
    w = 2.0 * math.pi * f
    return complex(2.0 / t.size * np.sum(x * np.exp(-1j * w * t)))


def sine_response(prm: DDVParameters, frequency: float, amplitude: float, *, settle_periods: int | None = None,
                  periods: int = 3, points_per_period: int = 80, settle_time: float = 0.03) -> complex:
    """Stepped sine: current amplitude ``amplitude`` (A) at ``frequency`` (Hz) from the
    null state; after the transient (``settle_time`` and at least 3 periods) the
    fundamental of the load flow over that of the commanded current, DFT over
    ``periods`` whole periods.  Returns the complex ratio in m^3/(s A)."""
    _positive("frequency", frequency)
    T = 1.0 / frequency
    ns = settle_periods if settle_periods is not None else max(3, int(math.ceil(settle_time / T)))
    t_end = (ns + periods) * T
    run = simulate(prm, t_end=t_end, dt_out=T / points_per_period, sine=(0.0, amplitude, frequency, 0.0))
    k0 = ns * points_per_period
    t, q, i = run.t[k0:-1], run.column("load_flow")[k0:-1], run.column("current_command")[k0:-1]
    return _fundamental(t, q, frequency) / _fundamental(t, i, frequency)


def static_flow_gain(prm: DDVParameters, amplitude: float, hold: float = 0.05) -> float:
    """Steady load flow per ampere at +-``amplitude``: (Q(+a) - Q(-a)) / (2 a), the
    zero-frequency limit of the stepped-sine gain at that amplitude."""
    q = []
    for s in (1.0, -1.0):
        run = simulate(prm, t_end=hold, dt_out=hold / 50, steps=[(1e-4, s * amplitude)])
        q.append(float(run.column("load_flow")[-1]))
    return (q[0] - q[1]) / (2.0 * amplitude)


def frequency_response(design_or_params, frequencies, amplitude: float = 1.0) -> dict[str, list[float]]:
    """Stepped-sine frequency response (seed 002 §3.3, Fig. 3.3-3) of the load flow over
    the control current at ``amplitude`` A: gain in dB relative to the static flow
    gain at the same amplitude (:func:`static_flow_gain`) and phase in degrees
    (unwrapped, lag negative)."""
    prm = _params_of(design_or_params)
    _positive("amplitude", amplitude)
    g0 = static_flow_gain(prm, amplitude)
    gains, phases = [], []
    for f in frequencies:
        h = sine_response(prm, float(f), amplitude)
        gains.append(20.0 * math.log10(abs(h) / abs(g0)))
        phases.append(math.degrees(math.atan2(h.imag, h.real)))
    ph = list(np.degrees(np.unwrap(np.radians(phases))))
    return {"frequency": [float(f) for f in frequencies], "gain_db": gains, "phase_deg": ph, "static_gain": [g0]}


def phase_90(design_or_params, amplitude: float = 1.0, f_lo: float = 40.0, f_hi: float = 400.0,
             tol: float = 0.5) -> dict[str, float]:
    """The frequency where the load-flow phase reaches -90 degrees at ``amplitude`` A
    and the gain there (dB, relative to the static gain).  A coarse geometric
    grid brackets the crossing, then the secant / bisection on the phase refines
    it to ``tol`` Hz."""
    prm = _params_of(design_or_params)
    g0 = static_flow_gain(prm, amplitude)

    def ph(f: float) -> tuple[float, float]:
        h = sine_response(prm, f, amplitude)
        return math.degrees(math.atan2(h.imag, h.real)), 20.0 * math.log10(abs(h) / abs(g0))

    grid = np.geomspace(f_lo, f_hi, 6)
    prev = None
    for f in grid:
        phase, gain = ph(float(f))
        if phase > 0:  # unwrapped past -180: treat as below -90
            phase -= 360.0
        if phase <= -90.0:
            if prev is None:
                raise CalculationError(f"phase is already {phase:.1f} deg at {f:.4g} Hz; lower f_lo")
            a, pa, ga = prev
            b, pb, gb = float(f), phase, gain
            break
        prev = (float(f), phase, gain)
    else:
        raise CalculationError(f"phase does not reach -90 deg below {f_hi:.4g} Hz (last {prev[1]:.1f} deg)")
    for _ in range(8):
        fm = a + (b - a) * (-90.0 - pa) / (pb - pa)  # regula falsi on the phase
        fm = min(max(fm, a + 0.1 * (b - a)), b - 0.1 * (b - a))
        pm, gm = ph(fm)
        if pm > 0:
            pm -= 360.0
        if pm > -90.0:
            a, pa, ga = fm, pm, gm
        else:
            b, pb, gb = fm, pm, gm
        if b - a < tol:
            break
    fx = a + (b - a) * (-90.0 - pa) / (pb - pa)
    gx = ga + (gb - ga) * (fx - a) / (b - a)
    return {"frequency": fx, "gain_db": gx, "static_gain": g0}


# ---------------------------------------------------------------------------------------
# Registered calculation
# ---------------------------------------------------------------------------------------


@calc(
    "ddv_response",
    title="Direct-drive servovalve: step settling times and 90-degree frequency (nonlinear simulation)",
    source="seed 002 §3.1-3.3, eqs. 1-22, Fig. 3.3-2 and 3.3-3",
    params=[
        Q("rated_flow", "m**3/s", doc="rated flow (sizes the test-load damper)"),
        Q("supply_pressure", "Pa"),
        Q("spool_force", "N", doc="torque-motor force at the spool at max current (blocked)"),
        Q("spool_stroke", "m", doc="spool travel at max current (unloaded)"),
        Q("diametral_clearance", "m", doc="spool-to-sleeve diametral clearance"),
        Q("underlap_per_land", "m", doc="underlap of each of the four lands"),
        Q("damping_orifice_diameter", "m", doc="end-plug damping orifice diameter"),
        I("slot_count", doc="metering slots per land"),
        Q("slot_width", "m", doc="width of one metering slot"),
        Q("return_pressure", "Pa", default=_d("return_pressure")),
        Q("max_current", "A", default=_d("max_current"), doc="100 % current"),
        Q("test_amplitude", "A", default=1.0, doc="current amplitude of the frequency response"),
        Q("moving_mass", "kg", default=_d("moving_mass"), doc="armature inertia / r^2 + spool"),
        Q("coil_inductance", "H", default=_d("coil_inductance")),
        T("fluid", default="MIL-H-5606", doc="fluid preset"),
    ],
    outputs=[
        O("ddv.settling_time_0_to_25pct", "s", us="ms"),
        O("ddv.settling_time_25_to_0pct", "s", us="ms"),
        O("ddv.settling_time_0_to_100pct", "s", us="ms"),
        O("ddv.settling_time_100_to_minus100pct", "s", us="ms"),
        O("ddv.phase_90_frequency", "Hz", us="Hz", doc="load flow over current, -90 degrees, at test_amplitude"),
        O("ddv.amplitude_at_phase_90", "", us="", doc="gain at the 90-degree frequency, dB re the static gain"),
        O("ddv.flow_100pct", "m**3/s", us="gal/min", doc="steady load flow at 100 % current"),
        O("ddv.spool_100pct", "m", us="in", doc="steady spool displacement at 100 % current (with flow forces)"),
        O("ddv.spool_natural_frequency", "Hz", us="Hz", doc="sqrt((K_a - K_m) / m) / 2 pi"),
        O("ddv.load_natural_frequency", "Hz", us="Hz", doc="hydraulic natural frequency of the test load"),
        O("ddv.peak_spool_velocity", "m/s", us="in/s"),
        O("ddv.peak_amplifier_voltage", "V", us="V"),
    ],
)
def ddv_response(rated_flow: float, supply_pressure: float, spool_force: float, spool_stroke: float,
                 diametral_clearance: float, underlap_per_land: float, damping_orifice_diameter: float,
                 slot_count: int, slot_width: float, return_pressure: float, max_current: float,
                 test_amplitude: float, moving_mass: float, coil_inductance: float, fluid: str) -> dict:
    prm = DDVParameters.from_inputs(
        rated_flow=rated_flow, supply_pressure=supply_pressure, spool_force=spool_force, spool_stroke=spool_stroke,
        diametral_clearance=diametral_clearance, underlap_per_land=underlap_per_land,
        damping_orifice_diameter=damping_orifice_diameter, slot_count=slot_count, slot_width=slot_width,
        fluid=fluid, return_pressure=return_pressure, max_current=max_current, moving_mass=moving_mass,
        coil_inductance=coil_inductance)
    st = valve_steps(prm)
    f90 = phase_90(prm, amplitude=test_amplitude)
    out = {f"ddv.settling_time_{name}": st[f"settling_time_{name}"] for name, *_ in SEED_STEPS}
    out.update({
        "ddv.phase_90_frequency": f90["frequency"],
        "ddv.amplitude_at_phase_90": f90["gain_db"],
        "ddv.flow_100pct": st["flow_100pct"],
        "ddv.spool_100pct": st["spool_100pct"],
        "ddv.spool_natural_frequency": prm.spool_natural_frequency,
        "ddv.load_natural_frequency": prm.load_natural_frequency,
        "ddv.peak_spool_velocity": st["peak_spool_velocity"],
        "ddv.peak_amplifier_voltage": st["peak_amplifier_voltage"],
    })
    return out
