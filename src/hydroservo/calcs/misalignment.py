"""Angular misalignment stack-up of the assembled servojack (seed 000 §3.3).

Seed 000 §3.3 lists the angular error of the piston shaft about the true axis of
the servojack (between the piston centre and the rod-end bearing) contributed by
each part -- piston, piston shaft, cylinder tube, rod end -- and states

* the total theoretical **worst-case** angular error, 3.08 arc-min: the
  arithmetic sum of the component errors (all at their limit, all in one sense);
* the **probable** worst case "in terms of 3-sigma values", 1.30 arc-min: the
  root-sum-square of the component tolerances, each tolerance taken as 3 sigma;
* the **allowable** error, 1.76 arc-min: the angle of the shaft in the rod-end
  bearing before metal-to-metal contact (about 0.030 in lateral deflection with
  the jack fully extended).

Model (docs/physics/misalignment.md): each component error ``e_i`` is an angle in
the plane of the largest error; the assembled error is ``S = sum(e_i)``
(small angles add).  Worst case ``sum(|t_i|)``.  Statistically the ``e_i`` are
independent, zero-mean, with ``sigma_i = t_i / 3`` (normal, tolerance = 3 sigma,
the seed's convention) or ``sigma_i = t_i / sqrt(3)`` (uniform over +/- t_i);
then ``sigma_S = sqrt(sum(sigma_i^2))`` exactly, and for normal components
``3 sigma_S = sqrt(sum(t_i^2))`` is the seed's RSS.  ``S`` is exactly normal
for normal components, so ``P(|S| <= 3 sigma_S) = 99.73 %``; for uniform ones
the same holds to the central-limit approximation.

OCR note (seed 000 page 82-83): the component list as OCR'd reads 0.027, 0.074,
0.027, 0.27, 0.40, 0.26, 0.27, 0.76, 0.49 arc-min, which sums to 2.578' (not
3.08') with RSS 1.095' (not 1.30').  No single missing line reproduces both
printed totals (a missing 0.50' gives 3.08' but RSS 1.20'; a missing 0.70' gives
RSS 1.30' but sum 3.28').  One OCR digit error does: the cylinder end squareness
"0.26" read for 0.76 gives 3.078' -> 3.08' and RSS 1.307' -> 1.30' (the seed
truncates); 0.27 -> 0.77 on the shaft straightness or cylinder mounting line
gives 3.078' and 1.311'.  examples/cae-series500.toml therefore uses 0.76' for
the cylinder end squareness and says so; the as-printed list stays testable.

Assumptions: small angles (errors add linearly; tan x ~ x below 1e-3 rad);
components independent; all in one plane (a 3-D model with random directions
would give a Rayleigh-like magnitude and a smaller probable error).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

from hydroservo.calcs.registry import L, O, Q, T, calc
from hydroservo.errors import InputError

_SEED = "seed 000 §3.3 (misalignment: worst case, 3-sigma, allowable)"

#: standard deviation per unit tolerance for each tolerance convention
SIGMA_PER_TOLERANCE = {"normal": 1.0 / 3.0, "uniform": 1.0 / math.sqrt(3.0)}


def worst_case_angle(tolerances: Sequence[float]) -> float:
    """Worst-case stack-up: every component at its limit in the same sense, ``sum |t_i|``.

    Source: seed 000 §3.3 ("total theoretical worst case angular error").
    """
    return float(sum(abs(t) for t in tolerances))


def stack_sigma(tolerances: Sequence[float], distribution: str = "normal") -> float:
    """Standard deviation of the summed error of independent zero-mean components.

    ``sigma_i = t_i / 3`` for ``normal`` (tolerance = 3 sigma, seed 000 §3.3),
    ``t_i / sqrt(3)`` for ``uniform`` over +/- t_i; ``sigma = sqrt(sum sigma_i^2)``
    (variance of a sum of independent variables).
    """
    if distribution not in SIGMA_PER_TOLERANCE:
        raise InputError("distribution", distribution, f"must be one of {', '.join(SIGMA_PER_TOLERANCE)}")
    k = SIGMA_PER_TOLERANCE[distribution]
    return float(k * math.sqrt(sum(t * t for t in tolerances)))


def root_sum_square(tolerances: Sequence[float]) -> float:
    """``sqrt(sum t_i^2)``: the seed's "probable worst case in terms of 3-sigma values"
    when every tolerance is a 3-sigma value (seed 000 §3.3)."""
    return float(math.sqrt(sum(t * t for t in tolerances)))


@calc(
    "misalignment_stackup",
    title="Angular misalignment stack-up: worst case, 3 sigma and allowable",
    source=_SEED,
    params=[
        L("tolerances", "rad", doc="worst-case angular error (tolerance) of each component"),
        Q("allowable", "rad", doc="permissible angular error (shaft in the rod-end bearing before metal contact)"),
        T("distribution", ("normal", "uniform"), default="normal",
          doc="tolerance convention: normal (tolerance = 3 sigma) or uniform over +/- tolerance"),
        L("errors", "rad", default=None, doc="actual signed error of each component in one assembly (default 0)"),
    ],
    outputs=[
        O("misalignment.component_count", "", doc="number of components"),
        O("misalignment.worst_case", "rad", "arcmin", doc="sum of the component tolerances"),
        O("misalignment.root_sum_square", "rad", "arcmin", doc="root-sum-square of the tolerances"),
        O("misalignment.sigma", "rad", "arcmin", doc="standard deviation of the assembled error"),
        O("misalignment.three_sigma", "rad", "arcmin", doc="probable worst case, 3 sigma of the assembled error"),
        O("misalignment.allowable", "rad", "arcmin", doc="permissible angular error"),
        O("misalignment.worst_case_ratio", "", doc="worst case / allowable"),
        O("misalignment.three_sigma_ratio", "", doc="3 sigma / allowable"),
        O("misalignment.worst_case_margin", "rad", "arcmin", doc="allowable - worst case"),
        O("misalignment.three_sigma_margin", "rad", "arcmin", doc="allowable - 3 sigma"),
        O("misalignment.assembly_error", "rad", "arcmin", doc="signed sum of the actual component errors"),
        O("misalignment.assembly_error_magnitude", "rad", "arcmin", doc="|sum of the actual component errors|"),
        O("misalignment.assembly_ratio", "", doc="|assembly error| / allowable"),
        O("misalignment.variance_shares", "", doc="each component's share of the 3-sigma variance, t_i^2 / sum t^2"),
    ],
)
def misalignment_stackup(tolerances, allowable, distribution="normal", errors=None):
    """Worst-case sum, RSS / 3-sigma stack and allowable check of angular errors.

    Source: seed 000 §3.3 (worst case 3.08', 3-sigma 1.30', allowable 1.76');
    statistics of a sum of independent errors (``stack_sigma``).  SI (radians) in
    and out.  ``errors`` (same order as ``tolerances``) is one assembly's actual
    signed component errors; their sum is what a Monte Carlo study samples.
    See the module docstring for the OCR correction of the seed's component list.
    """
    tol = [float(t) for t in tolerances]
    for i, t in enumerate(tol):
        if not t >= 0.0:
            raise InputError(f"tolerances[{i}]", t, "must be a non-negative angle (a tolerance is a magnitude)")
    if not allowable > 0.0:
        raise InputError("allowable", allowable, "must be a positive angle")
    if errors is None:
        err = [0.0] * len(tol)
    else:
        err = [float(e) for e in errors]
        if len(err) != len(tol):
            raise InputError("errors", errors, f"must give one error per component ({len(tol)}), got {len(err)}")
    wc = worst_case_angle(tol)
    rss = root_sum_square(tol)
    sig = stack_sigma(tol, distribution)
    s = float(sum(err))
    ss = rss * rss
    return {
        "misalignment.component_count": float(len(tol)),
        "misalignment.worst_case": wc,
        "misalignment.root_sum_square": rss,
        "misalignment.sigma": sig,
        "misalignment.three_sigma": 3.0 * sig,
        "misalignment.allowable": float(allowable),
        "misalignment.worst_case_ratio": wc / allowable,
        "misalignment.three_sigma_ratio": 3.0 * sig / allowable,
        "misalignment.worst_case_margin": allowable - wc,
        "misalignment.three_sigma_margin": allowable - 3.0 * sig,
        "misalignment.assembly_error": s,
        "misalignment.assembly_error_magnitude": abs(s),
        "misalignment.assembly_ratio": abs(s) / allowable,
        "misalignment.variance_shares": [t * t / ss if ss > 0 else 0.0 for t in tol],
    }
