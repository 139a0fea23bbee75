"""Named hydraulic fluids with their property laws.

A :class:`Fluid` holds a viscosity table (fitted once by the ASTM D341 / Walther
law), a density with optional thermal expansion and a bulk modulus.  Values the
seeds give are marked as such; everything else is listed in ``assumed``.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from typing import Any

from hydroservo import units
from hydroservo.errors import InputError, did_you_mean
from hydroservo.fluids.density import density_at_temperature
from hydroservo.fluids.viscosity import CST, WaltherFit, fit_walther, walther_kinematic_viscosity


def _k_from_degf(t: float) -> float:
    return (t - 32.0) * 5.0 / 9.0 + 273.15


def _k_from_degc(t: float) -> float:
    return t + 273.15


@dataclass(frozen=True)
class Fluid:
    """A hydraulic fluid.  SI throughout: K, m^2/s, kg/m^3, Pa, 1/K.

    ``viscosity_table`` rows are (temperature K, kinematic viscosity m^2/s); the
    Walther constants ``walther.a``, ``walther.b`` are fitted to it.
    """

    name: str
    density: float
    density_temperature: float
    bulk_modulus: float
    viscosity_table: tuple[tuple[float, float], ...]
    bulk_modulus_range: tuple[float, float] | None = None
    thermal_expansion: float = 0.0
    aliases: tuple[str, ...] = ()
    source: str = ""
    assumed: tuple[str, ...] = ()
    walther: WaltherFit = field(init=False)

    def __post_init__(self) -> None:
        t, nu = zip(*self.viscosity_table)
        object.__setattr__(self, "walther", fit_walther(t, nu))

    def kinematic_viscosity(self, temperature: Any) -> Any:
        """m^2/s at ``temperature`` (K), from the fitted Walther law."""
        return walther_kinematic_viscosity(temperature, self.walther.a, self.walther.b)

    def density_at(self, temperature: Any | None = None) -> Any:
        """kg/m^3 at ``temperature`` (K); the reference density when None."""
        if temperature is None:
            return self.density
        return density_at_temperature(self.density, self.density_temperature, temperature, self.thermal_expansion)

    def dynamic_viscosity(self, temperature: Any) -> Any:
        """Pa s at ``temperature`` (K): nu(T) rho(T)."""
        return self.kinematic_viscosity(temperature) * self.density_at(temperature)

    def specific_weight(self, temperature: Any | None = None, gravity: float = units.G_N) -> Any:
        """N/m^3."""
        return self.density_at(temperature) * gravity


_TELLUS_F = (100, 110, 120, 130, 140, 150, 160)
_TELLUS_CST = (46, 37, 30, 24, 20.5, 17, 14.5)

SHELL_TELLUS_46 = Fluid(
    name="Shell Tellus 46",
    density=units.parse("54.64 lb/ft**3", "kg/m**3"),
    density_temperature=_k_from_degc(15.0),
    bulk_modulus=units.parse("150000 psi", "Pa"),
    bulk_modulus_range=(units.parse("120000 psi", "Pa"), units.parse("150000 psi", "Pa")),
    viscosity_table=tuple((_k_from_degf(t), v * CST) for t, v in zip(_TELLUS_F, _TELLUS_CST)),
    thermal_expansion=7.0e-4,
    aliases=("Tellus 46", "Shell Tellus 46", "Tellus46", "ISO VG 46 mineral oil"),
    source=(
        "seed 000 Table 3.2 (viscosity 100-160 degF, 54.64 lb/ft^3); bulk modulus 120,000-150,000 psi "
        "from the seed's critical parameters (150,000 psi used in its §2.3.3-2.3.4)"
    ),
    assumed=(
        "density reference temperature 15 degC (the seed gives no temperature)",
        "thermal expansion 7e-4 /K (typical mineral oil; the seed uses a constant density)",
    ),
)

_MIL5606_C = (-40.0, 40.0, 100.0)
_MIL5606_CST = (500.0, 14.5, 5.0)

MIL_H_5606 = Fluid(
    name="MIL-H-5606",
    density=units.parse("0.0309 lbf/in**3", "N/m**3") / units.G_N,
    density_temperature=_k_from_degc(15.0),
    bulk_modulus=units.parse("150000 psi", "Pa"),
    bulk_modulus_range=(units.parse("150000 psi", "Pa"), units.parse("250000 psi", "Pa")),
    viscosity_table=tuple((_k_from_degc(t), v * CST) for t, v in zip(_MIL5606_C, _MIL5606_CST)),
    thermal_expansion=7.7e-4,
    aliases=("MIL-H-5606", "MIL-PRF-5606", "MIL-H-5606H", "MIL-PRF-5606H", "H-515", "NATO H-515", "5606"),
    source=(
        "seed 002: specific weight 0.0309 lbf/in^3 (its orifice constant 158 = sqrt(2/rho)) and "
        "bulk modulus 150,000 psi at 200 degF; viscosity: typical MIL-PRF-5606 datasheet values"
    ),
    assumed=(
        "viscosity table 500 / 14.5 / 5.0 cSt at -40 / 40 / 100 degC: typical MIL-PRF-5606 datasheet values, "
        "not from a seed (VI-improved fluid: the two-constant Walther law fits them within about 6 %)",
        "density reference temperature 15 degC (seed 002 gives none)",
        "thermal expansion 7.7e-4 /K (typical petroleum aircraft fluid)",
        "upper bulk modulus 250,000 psi (cold fluid, high pressure; the seed gives 150,000 psi at 200 degF)",
    ),
)

#: Presets by canonical name.
PRESETS: dict[str, Fluid] = {f.name: f for f in (SHELL_TELLUS_46, MIL_H_5606)}


def _key(name: str) -> str:
    return re.sub(r"[^a-z0-9]", "", name.lower())


_BY_KEY: dict[str, Fluid] = {}
for _f in PRESETS.values():
    for _alias in (_f.name, *_f.aliases):
        _BY_KEY[_key(_alias)] = _f
#: each alias -> the preset's name (the "did you mean" hint names the preset)
_ALIASES = {a: f.name for f in PRESETS.values() for a in f.aliases}


def fluid_names() -> list[str]:
    """Canonical names of the presets."""
    return list(PRESETS)


def get_fluid(name: str) -> Fluid:
    """The preset called ``name`` (case, spaces and hyphens ignored; aliases accepted,
    e.g. "tellus 46", "MIL-PRF-5606").  Unknown names raise :class:`InputError` with a
    "did you mean" hint and the list of known fluids."""
    if not isinstance(name, str):
        raise InputError("fluid", name, "must be a fluid name")
    hit = _BY_KEY.get(_key(name))
    if hit is not None:
        return hit
    raise InputError("fluid", name, f"is not a known fluid{did_you_mean(name, PRESETS, key=_key, cutoff=0.5, aliases=_ALIASES)}; "
                                    f"known fluids: {', '.join(PRESETS)}")
