"""Hard end-stop contacts of a channel run, judged against the structure.

Seed 000 §4.0: the cushions must absorb "the full impact of any servojack reaching the end
of its stroke at maximum velocity, driven by full system pressure".  Whether they do is read
off the simulation: every contact of the piston with a hard stop (the contact stiffness of
:func:`hydroservo.simulation.channel._stop_stiffness`, the structure's own) is reported with
its impact velocity and peak stop force, and that force is compared with the structural
limits of the foundation calculations (:func:`hydroservo.analysis.limits.structural_limits`):

* the rod load (:func:`rod_load`: what it takes to decelerate the load; a cap-end impact puts
  the rod in compression, a rod-end one in tension) against the rod's allowable buckling load
  (seed 000 §2.2.2, eqs. 2.1-2.3, at the required safety factor) and the rod section's tensile
  allowable load;
* the peak chamber pressure (a cushion's trapped oil included) against the cylinder body's
  allowable pressure (§2.2.1).

The limits are computed only when a run touches a stop or exceeds the design pressure (they
cost a few tenths of a second: the stepped-column eigenproblem); the rod load is compared with
the design's own ``load.max_rod_load`` in every run.
"""

from __future__ import annotations

import numpy as np

from hydroservo.units import format_quantity

#: a contact episode: the piston beyond a stop by more than this fraction of the stroke
#: (the stop spring's static deflection under the held load is far smaller than an impact's)
CONTACT_FRACTION = 1e-9


def stop_contacts(t: np.ndarray, x: np.ndarray, v: np.ndarray, f_stop: np.ndarray, stroke: float) -> list[dict]:
    """Episodes of contact with either stop: ``end`` ('cap' below x = 0, 'rod' beyond the
    stroke), ``time`` of first contact, ``impact_velocity`` (speed at the last sample before
    contact, linearly interpolated to the contact point), ``peak_force`` (largest |stop force|
    during the episode)."""
    out = []
    tol = CONTACT_FRACTION * stroke
    for end, inside in (("cap", x < -tol), ("rod", x > stroke + tol)):
        if not inside.any():
            continue
        idx = np.flatnonzero(inside)
        starts = idx[np.r_[True, np.diff(idx) > 1]]
        ends = idx[np.r_[np.diff(idx) > 1, True]]
        for i0, i1 in zip(starts, ends):
            j = max(i0 - 1, 0)
            x_stop = 0.0 if end == "cap" else stroke
            if i0 > 0 and x[i0] != x[j]:  # interpolate the speed at the stop face
                w = (x_stop - x[j]) / (x[i0] - x[j])
                vi = v[j] + w * (v[i0] - v[j])
                ti = t[j] + w * (t[i0] - t[j])
            else:
                vi, ti = v[i0], t[i0]
            out.append({"end": end, "time": float(ti), "impact_velocity": float(abs(vi)),
                        "peak_force": float(np.max(np.abs(f_stop[i0:i1 + 1])))})
    out.sort(key=lambda c: c["time"])
    return out


def end_stop_metrics(contacts: list[dict]) -> dict:
    """``stop_contacts`` (count), ``impact_velocity`` and ``peak_stop_force`` (worst episode;
    None without contact)."""
    if not contacts:
        return {"stop_contacts": 0.0, "impact_velocity": None, "peak_stop_force": None}
    return {"stop_contacts": float(len(contacts)),
            "impact_velocity": max(c["impact_velocity"] for c in contacts),
            "peak_stop_force": max(c["peak_force"] for c in contacts)}


def rod_load(mass: float, acceleration: np.ndarray, force_load: np.ndarray) -> np.ndarray:
    """Axial force the rod carries into the load, + pushing it outward (rod in compression):
    the load's equation of motion m a = F_rod + F_load solved for F_rod (F_load: gravity, spring,
    damper and external force on the load).  At a stop the hydraulic and stop forces meet on
    the piston; the rod feels only what it takes to decelerate the load."""
    return mass * acceleration - force_load


def assess(design, contacts: list[dict], peak_pressure: float, design_pressure: float,
           rod_compression: float, rod_tension: float, derived=None) -> tuple[dict, list[str]]:
    """Margins against the structure (``margin_*`` = allowable / peak; below 1 the structure is
    overloaded) and the warnings a user must see: every hard-stop impact, and every rod load or
    pressure beyond its allowable.  The limits are computed only when a stop was reached, the
    pressure exceeded the design pressure; the rod load is always compared with the design's
    ``load.max_rod_load`` where it has one.  ``derived``: the design's areas and fluid state
    (the channel's), for the limits' calculation."""
    metrics: dict = {}
    warnings: list[str] = []
    for c in contacts:
        warnings.append(f"hard stop reached at the {c['end']} end at t = {c['time']:.4g} s: impact at "
                        f"{format_quantity(c['impact_velocity'], 'm/s')}, peak stop force {format_quantity(c['peak_force'], 'N')}")
    max_rod = getattr(design.load, "max_rod_load", None)
    if max_rod is not None:  # the design's own maximum rod load (seed 000 §2.2: 6,400 lbf)
        peak = max(rod_compression, rod_tension)
        metrics["margin_max_rod_load"] = max_rod / peak if peak > 0.0 else None
        if peak > max_rod:
            warnings.append(f"peak rod load {format_quantity(peak, 'N')} exceeds the design's maximum rod load "
                            f"{format_quantity(max_rod, 'N')} (load.max_rod_load)")
    if not (contacts or peak_pressure > design_pressure):
        return metrics, warnings
    from hydroservo.analysis.limits import structural_limits

    lim = structural_limits(design, derived)
    for name, peak, key in (("compression", rod_compression, "rod_allowable_load"),
                            ("tension", rod_tension, "rod_tensile_allowable_load")):
        if key not in lim or not peak > 0.0:
            continue
        allow = lim[key]["value"]
        metrics[f"margin_rod_{name}"] = allow / peak
        if peak > allow:
            warnings.append(f"peak rod {name} {format_quantity(peak, 'N')} exceeds the allowable "
                            f"{format_quantity(allow, 'N')} ({lim[key]['label']})")
    if "cylinder_allowable_pressure" in lim and peak_pressure > 0.0:
        allow = lim["cylinder_allowable_pressure"]["value"]
        metrics["margin_chamber_pressure"] = allow / peak_pressure
        if peak_pressure > allow:
            warnings.append(f"peak chamber pressure {format_quantity(peak_pressure, 'Pa')} exceeds the allowable "
                            f"{format_quantity(allow, 'Pa')} ({lim['cylinder_allowable_pressure']['label']})")
    return metrics, warnings


__all__ = ["stop_contacts", "end_stop_metrics", "rod_load", "assess"]
