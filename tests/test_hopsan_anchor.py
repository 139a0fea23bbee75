"""The channel simulator against an independent tool: Hopsan 2.24's solution of the industrial
chirp (../shared/anchors/hopsan/, its README and reference.py), a cylinder that cavitates for
11.6 % of the run.  The matched design is benchmarks/designs/industrial-chirp-hopsan.toml."""

from pathlib import Path

import numpy as np
import pytest

from hydroservo.design import load_design
from hydroservo.fluids.bulk_modulus import P_ATM
from hydroservo.simulation.scenarios import simulate

ROOT = Path(__file__).resolve().parents[1]
ANCHOR = ROOT.parent / "shared" / "anchors" / "hopsan"
DESIGN = ROOT / "benchmarks" / "designs" / "industrial-chirp-hopsan.toml"
#: the anchor's reference: 0.15 m + 0.05 m sin(2 pi (0.5 + 0.5 t) t), a linear chirp 0.5 -> 10.5 Hz in 10 s
CHIRP = {"amplitude": "0.05 m", "f0": "0.5 Hz", "f1": "10.5 Hz", "duration": "10 s", "position": "0.15 m",
         "rate": "200 Hz"}

pytestmark = pytest.mark.skipif(not (ANCHOR / "industrial_chirp_hopsan_1e-6.csv").is_file(),
                                reason="the Hopsan anchor (../shared/anchors/hopsan/) is not beside this checkout")


def _anchor(name: str) -> np.ndarray:
    return np.loadtxt(ANCHOR / name, delimiter=",", skiprows=1)


def _run(cavitation: str | None = None, rtol: float = 1e-5):
    d = load_design(DESIGN)
    if cavitation is not None:
        d = d.model_copy(update={"fluid": d.fluid.model_copy(update={"cavitation": cavitation})})
    r = simulate(d, "chirp", CHIRP, rtol=rtol)
    t = r.column("t")
    # Hopsan's pressures are absolute
    return t, r.column("x"), r.column("p1") + P_ATM, r.column("p2") + P_ATM, r


def _errors(t, x, p1, p2, ref: np.ndarray, cols=(1, 2, 3)):
    tr = ref[:, 0]
    ex = np.abs(np.interp(tr, t, x) - ref[:, cols[0]])
    ep = np.maximum(np.abs(np.interp(tr, t, p1) - ref[:, cols[1]]), np.abs(np.interp(tr, t, p2) - ref[:, cols[2]]))
    return ex.max(), ep.max()


def test_matched_design_follows_hopsan_through_the_cavitating_chirp():
    """With the void cavitation model the simulation follows Hopsan's 1e-6 s run (itself within
    1 um and 0.003 bar of the anchor's continuous-time reference) within 20 um in position and
    0.5 bar in pressure over the whole 10 s at rtol 1e-5 (3.4 um, 0.18 bar; the loosest decade
    that meets it with margin: 1e-4 gives 20.3 um), and the chambers reach the 0 bar floor and
    open a void on the way."""
    t, x, p1, p2, r = _run()
    ex, ep = _errors(t, x, p1, p2, _anchor("industrial_chirp_hopsan_1e-6.csv"))
    assert ex < 20e-6 and ep < 0.5e5
    assert p1.min() == pytest.approx(0.0, abs=1.0)  # the floor: 0 Pa absolute, never below
    assert r.column("void_volume").max() > 1e-6      # a void of several cm^3 opens and refills
    ex_ref, ep_ref = _errors(t, x, p1, p2, _anchor("industrial_chirp_reference.csv"), cols=(1, 3, 4))
    assert ex_ref < 20e-6 and ep_ref < 0.5e5


def test_without_the_void_model_the_chirp_departs_from_hopsan():
    """The cavitation treatment is what carries the agreement: with no floor the pressures go
    below vacuum, the piston drifts by millimetres once p1 would cavitate (t > 2.5 s)."""
    t, x, p1, p2, _ = _run("none")
    ex, _ = _errors(t, x, p1, p2, _anchor("industrial_chirp_hopsan_1e-6.csv"))
    assert p1.min() < 0.0
    assert ex > 1e-3
