"""The acceptance suite on design variants, side by side (seed 000 §3, §5.5).

* ``as-designed``: the platform file's actuators (Series 500: hydrostatic bearings, about
  38 lbf of friction, seed 000 §3; area-matched servovalve ports, §5.5);
* ``conventional``: the same jack with conventional seals, Coulomb friction about 300 lbf
  (seed 000 §3: "a conventional servojack ... 300 lbs");
* ``symmetric-valve``: the servovalve with equal port areas (port-area ratio 1) instead of
  ports matched to the piston area ratio, at the same rated flow.

The variants change only channel parameters of the coupled model (the friction law and
the valve's B-side edges), so the comparison isolates the effect the seed discusses.
"""

from __future__ import annotations

from hydroservo.design.acceptance import AcceptanceConfig
from hydroservo.acceptance.suite import TestResult, run_suite
from hydroservo.calcs.valve import land_coefficient_from_rating
from hydroservo.platform.dynamics import PlatformModel
from hydroservo.units import G_N

LBF = 4.4482216152605
CONVENTIONAL_FRICTION = 300.0 * LBF   # seed 000 §3


def variant(model: PlatformModel, name: str) -> PlatformModel:
    """A copy of ``model`` with the variant's channel parameters."""
    m = model.copy()
    if name == "as-designed":
        return m
    if name == "conventional":
        m.set_channel("coulomb", CONVENTIONAL_FRICTION)
        m.set_channel("stiction", CONVENTIONAL_FRICTION)
        return m
    if name == "symmetric-valve":
        sv = model.platform.actuators[0].servovalve
        m.set_channel("port_ratio", 1.0)
        m.set_channel("k_land", land_coefficient_from_rating(sv.rated_flow, sv.rated_pressure_drop, 1.0,
                                                             sv.rated_flow_convention, 1.0))
        return m
    from hydroservo.errors import InputError

    raise InputError("--compare", name, f"is not a variant (variants: {', '.join(VARIANTS)})")


VARIANTS = ("as-designed", "conventional", "symmetric-valve")
DEFAULT_TESTS = ("noise", "turnaround-bump", "describing-function", "requirements")


def summary(results: list[TestResult]) -> dict:
    """The headline numbers of one variant: reversal bump, worst noise ratio, acceleration
    bandwidth, spurious acceleration at the pilot."""
    by = {r.name: r for r in results}
    out = {}
    if "turnaround-bump" in by and by["turnaround-bump"].metrics:
        out["turnaround_bump_g"] = max(by["turnaround-bump"].metrics["bump_g"].values())
    if "noise" in by and by["noise"].metrics:
        out["worst_noise_ratio"] = by["noise"].metrics["worst_noise_ratio"]
    if "requirements" in by and by["requirements"].metrics:
        m = by["requirements"].metrics
        out["minus_3db_frequency"] = m["acceleration_response"]["minus_3db_frequency"]
        out["phase_90_frequency"] = m["acceleration_response"]["phase_90_frequency"]
        out["spurious_acceleration_g"] = m["spurious_acceleration"]["peak"] / G_N
        out["requirements_passed"] = by["requirements"].passed
    if "describing-function" in by and by["describing-function"].metrics:
        out["describing_function_gain_spread_db"] = max(by["describing-function"].metrics["gain_spread_db"].values())
    return out


def compare(model: PlatformModel, variants=VARIANTS, tests=DEFAULT_TESTS, config: AcceptanceConfig | None = None,
            quick: bool = False, progress=None) -> dict:
    """Run ``tests`` on each variant; returns {variant: {"results": [...], "summary": {...}}}."""
    out = {}
    for v in variants:
        res = run_suite(variant(model, v), list(tests), config, quick,
                        progress=(lambda n, v=v: progress(f"{v}: {n}")) if progress else None)
        out[v] = {"results": res, "summary": summary(res)}
    return out
