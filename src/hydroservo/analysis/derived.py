"""Physical parameters derived from a design file, shared by the design
calculation, the simulator and the linearisation (so all three see the same
areas, volumes, masses and fluid properties)."""

from __future__ import annotations

import math
from dataclasses import dataclass

from hydroservo.design.schema import Design
from hydroservo.fluids import fit_walther, get_fluid, mixture_bulk_modulus
from hydroservo.fluids.presets import Fluid as FluidPreset
from hydroservo.errors import InputError
from hydroservo.units import P_ATM


@dataclass(frozen=True)
class FluidState:
    name: str
    density: float  # kg/m^3 at operating temperature
    bulk_modulus: float  # Pa, air-free oil
    effective_bulk_modulus: float  # Pa, with entrained air at supply pressure
    kinematic_viscosity: float  # m^2/s at operating temperature
    dynamic_viscosity: float  # Pa s
    temperature: float  # K
    walther_a: float | None
    walther_b: float | None
    walther_max_error: float | None
    source: str

    def kinematic_viscosity_at(self, temperature: float) -> float:
        """m^2/s at another temperature: the Walther law (ASTM D341) of the fluid; the operating
        value where the fluid has no law (a single viscosity was given)."""
        if self.walther_a is None:
            return self.kinematic_viscosity
        from hydroservo.fluids import walther_kinematic_viscosity

        return float(walther_kinematic_viscosity(temperature, self.walther_a, self.walther_b))

    def dynamic_viscosity_at(self, temperature: float) -> float:
        """Pa s at another temperature: Walther law for nu, density held constant."""
        if self.walther_a is None:
            return self.dynamic_viscosity
        return self.kinematic_viscosity_at(temperature) * self.density


@dataclass(frozen=True)
class Derived:
    bore_area: float  # full bore: the area the head pressure acts on
    cap_area: float
    rod_end_area: float  # annulus (cap area for a double rod): the area the rod-chamber pressure acts on
    rod_area: float  # the rod's own section
    area_ratio: float
    load_mass: float
    gravity: float
    axial_gravity: float  # gravity's component along the jack, opposing extension (load.orientation)
    fluid: FluidState
    design_pressure: float  # structural design pressure: relief setting, else supply


def _preset(name: str) -> FluidPreset | None:
    try:
        return get_fluid(name)
    except InputError:
        return None


def fluid_state(design: Design) -> FluidState:
    """Resolve the fluid: explicit design values override the named preset.

    Viscosity at the operating temperature comes from, in order: an explicit
    ``fluid.viscosity``, a Walther fit of ``fluid.viscosity_table``, the preset.
    Effective bulk modulus: oil with the entrained-air fraction at supply
    pressure (absolute), hydroservo.fluids.mixture_bulk_modulus.
    """
    f = design.fluid
    preset = _preset(f.name)
    T = f.temperature
    density = f.density if f.density is not None else (preset.density_at(T) if preset else None)
    beta = f.bulk_modulus if f.bulk_modulus is not None else (preset.bulk_modulus if preset else None)
    missing = [n for n, v in (("density", density), ("bulk_modulus", beta)) if v is None]
    fit = None
    if f.viscosity_table is not None:
        fit = fit_walther(f.viscosity_table.temperature, f.viscosity_table.kinematic_viscosity)
        nu = float(fit.kinematic_viscosity(T))
    elif preset is not None:
        fit = preset.walther
        nu = float(preset.kinematic_viscosity(T))
    else:
        nu = None
    if f.viscosity is not None and density is not None:
        nu = f.viscosity / density
    if nu is None:
        missing.append("viscosity (or viscosity_table)")
    if missing:
        raise InputError(
            "fluid.name", f.name,
            f"is not a preset fluid, so fluid.{', fluid.'.join(missing)} must be given "
            f"(presets: Shell Tellus 46, MIL-H-5606)",
        )
    p_abs = design.supply.pressure + P_ATM
    beta_e = float(mixture_bulk_modulus(p_abs, beta, f.air_fraction)) if f.air_fraction > 0 else beta
    return FluidState(
        name=f.name,
        density=float(density),
        bulk_modulus=float(beta),
        effective_bulk_modulus=beta_e,
        kinematic_viscosity=float(nu),
        dynamic_viscosity=float(nu * density),
        temperature=T,
        walther_a=getattr(fit, "a", None),
        walther_b=getattr(fit, "b", None),
        walther_max_error=getattr(fit, "max_relative_error", None),
        source=preset.source if preset and f.viscosity_table is None else "design file",
    )


def derive(design: Design) -> Derived:
    c = design.cylinder
    rod = math.pi / 4 * c.rod_diameter**2
    cap = math.pi / 4 * c.bore**2 - (rod if c.double_rod else 0.0)
    g = design.performance.gravity
    ld = design.load
    g_axial = {"vertical": g, "horizontal": 0.0}.get(ld.orientation, g * math.cos(ld.inclination))
    return Derived(
        bore_area=math.pi / 4 * c.bore**2,
        cap_area=cap,
        rod_end_area=cap if c.double_rod else cap - rod,
        rod_area=rod,
        area_ratio=cap / (cap - rod),
        load_mass=design.load.mass if design.load.mass is not None else design.load.weight / g,
        gravity=g,
        axial_gravity=g_axial,
        fluid=fluid_state(design),
        design_pressure=design.supply.relief_pressure or design.supply.pressure,
    )


def actuator_masses(design: Design) -> tuple[float | None, float | None, float | None]:
    """(tube_length, tube_mass, rod_mass) of the actuator for its beam and platform models
    (seed 000 §2.3.2): ``cylinder.tube_mass`` / ``rod_mass`` when given, else material density
    x wall section x length; the tube runs from the cap pin to the rod-end bearing
    (``cylinder.tube_length``, else pivot_length_min - rod_length + body_length).  None where
    the design lacks the lengths."""
    c, m = design.cylinder, design.materials
    tube_len = c.tube_length
    if tube_len is None and None not in (c.body_length, c.rod_length, c.pivot_length_min):
        tube_len = c.pivot_length_min - c.rod_length + c.body_length
    tube_mass = None
    if tube_len is not None:
        tube_mass = c.tube_mass if c.tube_mass is not None else (
            m.body.density * math.pi / 4 * (c.outside_diameter**2 - c.bore**2) * tube_len)
    rod_mass = None
    if c.rod_length is not None:
        rod_mass = c.rod_mass if c.rod_mass is not None else (
            m.rod.density * math.pi / 4 * (c.rod_diameter**2 - c.rod_inside_diameter**2) * c.rod_length)
    return tube_len, tube_mass, rod_mass
