"""The analog command filter in front of the servo loop (seed 000 §6.7: "In order to eliminate
digital noise ... 5th order elliptical filters are installed in the analog computer outputs";
§7.1: cut-off at 10 Hz, "clearly the limiting factor on the system response").

One design function serves the cueing command chain (:mod:`hydroservo.cueing.drive`) and the
channel simulator, which integrates the filter's states with the jack's (so that `simulate`,
`linearize` and `bode` see the same filter).  The filter must be strictly proper (odd elliptic
orders): the loop reads the filtered position c0 = C x and its derivatives c1 = C A x + C B u,
c2 = C A^2 x + C A B u + C B u', c3 = C A^3 x + C A^2 B u + C A B u' + C B u''.
"""

from __future__ import annotations

import math

import numpy as np

from hydroservo.errors import InputError
from hydroservo.simulation import layout as L


def elliptic(order: int, passband_ripple: float, stopband_attenuation: float, cutoff: float
             ) -> tuple[np.ndarray, np.ndarray]:
    """(b, a) of the analog elliptic low-pass, descending powers of s, unity DC gain:
    scipy.signal.ellip(order, rp, rs, 2 pi f_c, analog=True), whose gain first drops below -rp dB
    at the pass-band edge f_c (Hz) and stays below -rs dB in the stop band."""
    from scipy import signal   # only with a filter: the simulator's start path stays light

    b, a = signal.ellip(order, passband_ripple, stopband_attenuation, 2 * math.pi * cutoff,
                        btype="low", analog=True, output="ba")
    b = np.atleast_1d(b) / (b[-1] / a[-1])   # unity DC gain (no change for odd orders)
    return b, a


def state_space(b, a, field: str = "control.command_filter_order") -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(A, B, C) of a strictly proper filter b/a, its states scaled so that each one's peak in the
    unit-step response is 1 (well-scaled states for the solver's error control)."""
    from scipy import signal

    A, B, C, D = signal.tf2ss(b, a)
    if np.max(np.abs(D)) > 0:
        raise InputError(field, "even", "gives a biproper elliptic filter; use an odd order (the seed's is 5)")
    n = A.shape[0]
    if n > L.MAX_FILTER:
        raise InputError(field, n, f"is above the {L.MAX_FILTER} filter states the simulator holds")
    # peak of each state in the unit-step response, on a grid of 20 time constants of the slowest pole
    t_end = 20.0 / np.min(np.abs(np.linalg.eigvals(A).real))
    t = np.linspace(0.0, t_end, 4001)
    _, _, x = signal.lsim((A, B, np.eye(n), np.zeros((n, 1))), np.ones_like(t), t)
    s = np.maximum(np.max(np.abs(x), axis=0), 1e-300)
    T, Ti = np.diag(s), np.diag(1.0 / s)        # x = T z
    return Ti @ A @ T, Ti @ B[:, 0], (C @ T)[0]


def put_filter(p: np.ndarray, b, a) -> None:
    """Write the filter b/a into the channel parameter vector ``p`` (the ``cf_*`` slots)."""
    A, B, C = state_space(b, a)
    n = A.shape[0]
    Af = np.zeros((L.MAX_FILTER, L.MAX_FILTER))
    Af[:n, :n] = A
    p[L.P_CF_N] = n
    p[L.P_CF_A:L.P_CF_A + L.MAX_FILTER ** 2] = Af.ravel()
    for off, v in ((L.P_CF_B, B), (L.P_CF_C, C), (L.P_CF_CA, C @ A), (L.P_CF_CA2, C @ A @ A),
                   (L.P_CF_CA3, C @ A @ A @ A)):
        p[off:off + L.MAX_FILTER] = 0.0
        p[off:off + n] = v
    p[L.P_CF_CB] = C @ B
    p[L.P_CF_CAB] = C @ A @ B
    p[L.P_CF_CA2B] = C @ A @ A @ B


def steady_state(p: np.ndarray, u: float) -> np.ndarray:
    """Filter states at rest under a constant input u (-A^-1 B u); unity DC gain gives C x = u."""
    n = int(p[L.P_CF_N])
    A = p[L.P_CF_A:L.P_CF_A + L.MAX_FILTER ** 2].reshape(L.MAX_FILTER, L.MAX_FILTER)[:n, :n]
    return -np.linalg.solve(A, p[L.P_CF_B:L.P_CF_B + n]) * u
