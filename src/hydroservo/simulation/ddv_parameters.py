"""Parameters of the seed 002 direct-drive servovalve: :class:`DDVParameters` with the
:data:`DEFAULTS` for what the seed does not print, each with its reasoning, and their
mapping onto the compiled model's parameter vector (:mod:`hydroservo.simulation.ddv_model`).

Source: seed 002 (Warm Gas TVC Design Study, final technical report, NASA contract
NAS8-28651) §3.1-3.4; the runs, responses and the ``ddv_response`` calc are
:mod:`hydroservo.simulation.ddv`; the derivations in docs/physics/direct-drive-servovalve.md.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from hydroservo import units
from hydroservo.calcs.fluid import orifice_flow_constant
from hydroservo.errors import InputError
from hydroservo.fluids import bulk_modulus as _bulk
from hydroservo.fluids import get_fluid
from hydroservo.simulation import ddv_model as M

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


def default(name: str) -> float:
    """The value of :data:`DEFAULTS` ``name`` (SI)."""
    return DEFAULTS[name][0]


def positive_value(name: str, value: float) -> float:
    """``value`` as a float, or an InputError naming ``name`` unless it is positive and finite."""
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
    return_pressure: float = default("return_pressure")
    max_current: float = default("max_current")
    supply_voltage: float = default("supply_voltage")
    coil_resistance: float = default("coil_resistance")
    coil_inductance: float = default("coil_inductance")
    amplifier_bandwidth: float = default("amplifier_bandwidth")
    magnetic_spring_ratio: float = default("magnetic_spring_ratio")
    moving_mass: float = default("moving_mass")
    spool_diameter: float = default("spool_diameter")
    wetted_length: float = default("wetted_length")
    damping_length: float = default("damping_length")
    eccentricity_ratio: float = default("eccentricity_ratio")
    end_volume: float = default("end_volume")
    discharge_coefficient: float = default("discharge_coefficient")
    velocity_coefficient: float = default("velocity_coefficient")
    jet_angle: float = default("jet_angle")
    flow_forces: bool = True
    density: float = field(default_factory=lambda: get_fluid("MIL-H-5606").density)
    viscosity: float = field(default_factory=lambda: float(get_fluid("MIL-H-5606").dynamic_viscosity(default("temperature"))))
    bulk_modulus: float = field(default_factory=lambda: get_fluid("MIL-H-5606").bulk_modulus)
    air_fraction: float = default("air_fraction")
    piston_area: float = default("piston_area")
    neutral_length: float = default("neutral_length")
    load_mass: float = default("load_mass")
    load_damping: float | None = None  # None: from load_pressure_fraction and the rated flow
    load_spring: float = 0.0
    load_pressure_fraction: float = default("load_pressure_fraction")
    transition_fraction: float = default("transition_fraction")
    damping_model: str = default("damping_model")  # type: ignore[assignment]
    cavitation_pressure: float = default("cavitation_pressure")

    def __post_init__(self) -> None:
        if self.damping_model not in ("quasi-static", "compressible"):
            raise InputError("damping_model", self.damping_model, "must be 'quasi-static' or 'compressible'")
        for name in ("supply_pressure", "spool_force", "spool_stroke", "slot_width", "diametral_clearance",
                     "damping_orifice_diameter", "rated_flow", "max_current", "supply_voltage", "coil_resistance",
                     "coil_inductance", "amplifier_bandwidth", "moving_mass", "spool_diameter", "wetted_length",
                     "damping_length", "end_volume", "discharge_coefficient", "density", "viscosity",
                     "bulk_modulus", "piston_area", "neutral_length", "load_mass"):
            positive_value(name, getattr(self, name))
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
        temp = default("temperature") if temperature is None else temperature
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
        if design.fluid.air_fraction > 0:
            kw["air_fraction"] = design.fluid.air_fraction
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


def params_of(obj) -> DDVParameters:
    """The valve parameters of a Design or of DDVParameters themselves."""
    if isinstance(obj, DDVParameters):
        return obj
    from hydroservo.design.schema import Design

    if isinstance(obj, Design):
        return DDVParameters.from_design(obj)
    raise InputError("design_or_params", type(obj).__name__, "must be a Design or DDVParameters")
