"""Numba signatures of the model functions the compiled solver calls.

The solver kernel takes the model's functions as *first-class function*
arguments typed with these signatures (``numba.types.FunctionType``).  That
keeps the kernel independent of the model: it is compiled once, cached on disk
(``cache=True``) and called through a function pointer for every model, so a
new model never recompiles the solver and a second process starts from the
cache.  A model function may be any ``numba.njit`` dispatcher whose Python
signature matches; numba compiles (and, with ``cache=True``, caches) it for the
signature below the first time it is passed.  The decorators here do that
eagerly and set ``error_model="numpy"`` so that ``x / 0.0`` gives ``inf``
(which the solver reports as status 3) instead of raising ``ZeroDivisionError``
out of compiled code.

Functions (all arrays float64, C-contiguous; ``p`` is the model's flat
parameter vector, which event handlers may modify)::

    rhs(t, y, p, dydt)              -> None   write f(t, y) into dydt
    jac(t, y, p, J)                 -> None   write df/dy into J (n x n, pre-zeroed)
    dfdt(t, y, p, ft)               -> None   write df/dt into ft
    events(t, y, p, g)              -> None   write the n_events switching functions into g
    handler(t, y, p, index, direction) -> int  react to an event (may change y and p);
                                               return 0 to continue, 1 to stop
"""

from __future__ import annotations

import numba as nb
import numpy as np
from numba import types
from numba.core.ccallback import CFunc
from numba.core.types.function_type import WrapperAddressProtocol
from numba.experimental.function_type import _get_wrapper_address


def _load_cached_code_without_refresh() -> None:
    """Let numba load cached machine code without first initialising its whole CPU target.

    Before it loads a function from the disk cache numba "refreshes" the target context:
    it imports every module that implements a Python or NumPy feature in nopython code
    (``numba.np.npyimpl``, ``arraymath``, ``linalg``, the random generators, typed
    containers, ...; ~0.24 s, and ~0.1 s more to tear them down at exit), and through
    ``arraymath`` probes ``scipy.linalg.cython_blas`` (~0.2 s more).  Loading cached code
    needs none of it: the cached library is complete object code, linked against the C
    helpers that the context registers when it is created and against the reference-counting
    runtime, which is still initialised here.  Anything that really compiles goes through
    numba's compiler, which refreshes the context itself (``CompilerBase.__init__``), so a
    cache miss compiles exactly as before.  This keeps a second ``hydroservo simulate`` off
    all of that (the issue's < 2 s second start; docs/performance.md, fifth round).

    The method replaced is ``numba.core.caching.Cache.load_overload`` (numba 0.68: refresh,
    then ``_load_overload`` under an I/O guard); ``tests/test_simulation.py::
    test_cli_simulate_start_path_stays_light`` checks that a cached start never refreshes.
    """
    from numba.core import caching
    from numba.core.runtime import rtsys

    if getattr(caching.Cache.load_overload, "_hydroservo", False):
        return

    def load_overload(self, sig, target_context):
        rtsys.initialize(target_context)  # cached code calls the runtime's allocator
        with self._guard_against_spurious_io_errors():
            return self._load_overload(sig, target_context)

    load_overload._hydroservo = True
    caching.Cache.load_overload = load_overload


_load_cached_code_without_refresh()

_vec = types.float64[::1]
_mat = types.float64[:, ::1]

RHS_SIGNATURE = types.void(types.float64, _vec, _vec, _vec)
JAC_SIGNATURE = types.void(types.float64, _vec, _vec, _mat)
EVENTS_SIGNATURE = RHS_SIGNATURE
DFDT_SIGNATURE = RHS_SIGNATURE
HANDLER_SIGNATURE = types.int64(types.float64, _vec, _vec, types.int64, types.int64)

RHS_TYPE = types.FunctionType(RHS_SIGNATURE)
JAC_TYPE = types.FunctionType(JAC_SIGNATURE)
EVENTS_TYPE = types.FunctionType(EVENTS_SIGNATURE)
DFDT_TYPE = types.FunctionType(DFDT_SIGNATURE)
HANDLER_TYPE = types.FunctionType(HANDLER_SIGNATURE)

#: handler return values
CONTINUE = 0
STOP = 1


def _decorator(signature):
    def deco(fn=None, *, allocation_free: bool = False):
        """``@deco`` or ``@deco(allocation_free=True)``.

        ``allocation_free`` compiles without numba's reference-counting runtime (the
        ``_nrt=False`` compiler flag): no array may be allocated inside (numba refuses to
        compile one that does), and in exchange the array views the function makes cost
        nothing -- with the runtime each view is an atomic increment and decrement, which
        was ~80 ns of the channel's ~180 ns right-hand side (docs/performance.md).  Such a
        function must not raise either: ``solve()`` passes it to the kernel by its compiled
        address (:func:`by_address`), which saves ~0.1 ms per call but does not carry a
        Python exception back.
        """
        opts = {"cache": True, "error_model": "numpy"}
        if allocation_free:
            opts["_nrt"] = False

        def wrap(f):
            disp = nb.njit(signature, **opts)(f)
            if allocation_free:
                disp._address_signature = signature  # solve() may pass it by address (by_address)
            return disp

        return wrap if fn is None else wrap(fn)

    return deco


#: ``@rhs_function`` compiles ``rhs(t, y, p, dydt)`` eagerly for the solver (cached).
rhs_function = _decorator(RHS_SIGNATURE)
#: ``@jac_function`` compiles ``jac(t, y, p, J)``.
jac_function = _decorator(JAC_SIGNATURE)
#: ``@events_function`` compiles ``events(t, y, p, g)``.
events_function = _decorator(EVENTS_SIGNATURE)
#: ``@dfdt_function`` compiles ``dfdt(t, y, p, ft)``.
dfdt_function = _decorator(DFDT_SIGNATURE)
#: ``@handler_function`` compiles ``handler(t, y, p, index, direction) -> int``.
handler_function = _decorator(HANDLER_SIGNATURE)


class _Address(WrapperAddressProtocol):
    """A compiled function by its address and signature (numba's wrapper-address protocol)."""

    def __init__(self, address: int, signature):
        self._address, self._signature = address, signature

    def __wrapper_address__(self):
        return self._address

    def signature(self):
        return self._signature


_BY_ADDRESS: dict = {}


def by_address(fn):
    """The kernel argument for a model function: an ``allocation_free`` dispatcher or a
    ``cfunc`` as its cached compiled address (numba otherwise looks the address up again on
    every call of the kernel: ~40-60 us per dispatcher argument, and for a cfunc a comparison
    of signatures, ~2 us), anything else unchanged."""
    sig = getattr(fn, "_address_signature", None)
    if sig is None and isinstance(fn, CFunc):
        sig = fn._sig
    if sig is None:
        return fn
    key = id(fn)
    hit = _BY_ADDRESS.get(key)
    if hit is None or hit[0] is not fn:
        hit = (fn, _Address(_get_wrapper_address(fn, sig), sig))
        _BY_ADDRESS[key] = hit
    return hit[1]


class DirectCall:
    """Call a dispatcher compiled for exactly one signature through its compiled entry point.

    A numba dispatcher resolves the type of every argument on every call before it picks
    the compiled version; for the solver kernels (37 arguments, five of them functions
    whose ``typeof`` builds a ``FunctionType`` each time) that costs ~90 us per call, half of
    a short simulation's fixed cost (docs/performance.md).  The compiled entry point skips
    the resolution but trusts its arguments, so each array is checked here (type, dtype,
    rank, C order: ~0.2 us), and each function must be a compiled function of exactly the
    declared signature (a :func:`by_address` address or a ``cfunc``); any other argument goes
    through the dispatcher, which converts it or raises numba's usual ``TypeError``.  Scalars
    are converted with checks by the entry point itself.
    """

    def __init__(self, dispatcher):
        self.dispatcher = dispatcher
        self._entry = None
        self._arrays: tuple = ()
        self._functions: tuple = ()
        self._checked: dict = {}  # (position, id) -> function whose signature matched

    def _resolve(self) -> None:
        ovs = self.dispatcher.overloads
        if len(ovs) != 1:  # pragma: no cover - the kernels are compiled for one signature
            self._entry = self.dispatcher
            return
        (sig, cres), = ovs.items()
        self._arrays = tuple((i, np.dtype(t.dtype.name), t.ndim) for i, t in enumerate(sig)
                             if isinstance(t, types.Array) and t.layout == "C")
        self._functions = tuple((i, t.signature) for i, t in enumerate(sig) if isinstance(t, types.FunctionType))
        if len(self._arrays) + len(self._functions) + sum(isinstance(t, (types.Integer, types.Float)) for t in sig) \
                != len(sig):  # pragma: no cover - an argument type this class does not check
            self._entry = self.dispatcher
            return
        self._entry = cres.entry_point

    def __call__(self, *args):
        if self._entry is None:
            self._resolve()
        for i, dt, nd in self._arrays:
            a = args[i]
            if not (type(a) is np.ndarray and a.dtype == dt and a.ndim == nd and a.flags.c_contiguous):
                return self.dispatcher(*args)
        checked = self._checked
        for i, sig in self._functions:
            fn = args[i]
            if checked.get((i, id(fn))) is not fn:  # numba's Signature.__eq__ is slow: check once
                if _signature_of(fn) != sig:
                    return self.dispatcher(*args)
                checked[(i, id(fn))] = fn
        return self._entry(*args)


def _signature_of(fn):
    """The signature of a compiled function known to carry exactly one, else None."""
    if isinstance(fn, _Address):
        return fn._signature
    if isinstance(fn, CFunc):
        return fn._sig
    return None


# --- stand-ins for the optional functions --------------------------------
#
# These are numba ``cfunc`` objects rather than jit dispatchers: passing a
# dispatcher as a first-class function costs ~50 us per solve() call (numba
# looks its addresses up again each time), a cfunc only an attribute read.
# They never raise, so the cfunc wrapper's lack of exception propagation
# does not matter here.  (Model functions stay dispatchers so that an
# exception raised in them reaches the caller.)


def _stand_in(signature):
    def deco(fn):
        return nb.cfunc(signature, cache=True, error_model="numpy")(fn)

    return deco


@_stand_in(JAC_SIGNATURE)
def no_jac(t, y, p, J):  # pragma: no cover - never called (use_jac = 0)
    pass


@_stand_in(DFDT_SIGNATURE)
def no_dfdt(t, y, p, ft):  # pragma: no cover - never called unless time_mode = 2
    pass


@_stand_in(EVENTS_SIGNATURE)
def no_events(t, y, p, g):  # pragma: no cover - never called (n_events = 0)
    pass


@_stand_in(HANDLER_SIGNATURE)
def stop_at_event(t, y, p, index, direction):
    """Default handler: stop at the first state event, pass through tstops.

    ``index >= 0`` is a state event, ``index = -(k + 1)`` is tstops[k].
    """
    if index >= 0:
        return STOP
    return CONTINUE


@_stand_in(HANDLER_SIGNATURE)
def continue_at_event(t, y, p, index, direction):
    """Handler that only records events: restart there and go on."""
    return CONTINUE
