"""Numba signatures of the model functions the compiled solver calls, and of the kernel itself.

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

import warnings

import numba as nb
import numpy as np
from numba import types
from numba.core.errors import NumbaExperimentalFeatureWarning
from numba.core.ccallback import CFunc
from numba.core.dispatcher import Dispatcher
from numba.experimental.function_type import _get_jit_address, _get_wrapper_address

from hydroservo._startup import load_cached_kernels_without_refresh

load_cached_kernels_without_refresh()  # a cached kernel loads without numba's target refresh (hydroservo._startup)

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
        was ~80 ns of the channel's ~180 ns right-hand side (docs/performance.md).
        """
        opts = {"cache": True, "error_model": "numpy"}
        if allocation_free:
            opts["_nrt"] = False

        def wrap(f):
            return nb.njit(signature, **opts)(f)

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


# The kernel makes first-class function values (``_from_addresses``); numba flags that
# feature as experimental each time it compiles them (a cache miss), which would only be noise.
warnings.filterwarnings("ignore", message="First-class function type feature is experimental",
                        category=NumbaExperimentalFeatureWarning)

#: a model function as the kernel takes it: int64 ``[c_address, jit_address]`` (see :func:`addresses`)
ADDRESS_TYPE = types.int64[::1]


def _from_addresses(fntype):
    """A nopython intrinsic ``(c_address, jit_address) -> fntype``: the first-class function
    value numba would unbox from a compiled function object, built from its two addresses.

    numba's value of a ``FunctionType`` is the struct (``c_addr``: the cfunc wrapper, C calling
    convention; ``py_addr``: the Python object, used only to box the value or to recover a
    missing ``c_addr``; ``jit_addr``: the function itself, numba's calling convention, which
    carries exceptions back).  A call goes through ``jit_addr`` when it is not null
    (``numba.core.lowering._lower_call_FunctionType``), else through ``c_addr``.  Unboxing a
    function argument costs ~3.4 us (numba imports a module, unpickles the signature and asks
    two Python functions for the addresses, every call); an int64 array costs ~0.2 us, and the
    addresses are looked up once per function object (:func:`addresses`).
    """
    from llvmlite import ir
    from numba.core import cgutils
    from numba.extending import intrinsic

    @intrinsic
    def from_addresses(typingctx, c_addr, jit_addr):
        if not (isinstance(c_addr, types.Integer) and isinstance(jit_addr, types.Integer)):
            return None

        def codegen(context, builder, signature, args):
            voidptr = context.get_value_type(types.voidptr)
            fn = cgutils.create_struct_proxy(fntype)(context, builder)
            fn.c_addr = builder.inttoptr(args[0], voidptr)
            fn.py_addr = ir.Constant(voidptr, None)  # never boxed: the kernel only calls it
            fn.jit_addr = builder.inttoptr(args[1], voidptr)
            return fn._getvalue()

        return fntype(types.int64, types.int64), codegen

    return from_addresses


as_rhs = _from_addresses(RHS_TYPE)
as_jac = _from_addresses(JAC_TYPE)
as_events = _from_addresses(EVENTS_TYPE)
as_dfdt = _from_addresses(DFDT_TYPE)
as_handler = _from_addresses(HANDLER_TYPE)

_ADDRESSES: dict = {}


def addresses(fn, signature) -> np.ndarray:
    """``fn`` as the kernel takes it: int64 ``[c_address, jit_address]`` for ``signature``.

    - a numba dispatcher: its cfunc wrapper and its compiled function (compiled for
      ``signature`` now if it is not yet, or numba's typing error if it cannot be); the kernel
      calls the compiled function, so an exception raised in it reaches the caller;
    - a ``cfunc`` of exactly ``signature`` (the stand-ins below): its address, no jit address;
    - an object of numba's wrapper-address protocol: ``__wrapper_address__()``, no jit address
      (its ``signature()``, if it has one, must be ``signature``).

    Looked up once per function object and signature object (the array is cached with
    references to both, so the compiled code it points to stays alive).
    """
    key = (id(fn), id(signature))  # hashing a numba Signature walks its types: ~3 us
    hit = _ADDRESSES.get(key)
    if hit is not None and hit[0] is fn and hit[1] is signature:
        return hit[2]
    if isinstance(fn, Dispatcher):
        pair = (_get_wrapper_address(fn, signature), _get_jit_address(fn, signature))
    elif isinstance(fn, CFunc):
        if fn._sig != signature:
            raise TypeError(f"cfunc {fn.__name__} has signature {fn._sig}, the solver needs {signature}")
        pair = (fn.address, 0)
    elif hasattr(fn, "__wrapper_address__"):
        own = getattr(fn, "signature", None)
        if callable(own) and own() != signature:
            raise TypeError(f"{fn!r} has signature {own()}, the solver needs {signature}")
        pair = (int(fn.__wrapper_address__()), 0)
    else:
        raise TypeError(f"{fn!r} is not a numba-compiled function")
    if pair[0] <= 0:
        raise TypeError(f"{fn!r} has no compiled address for {signature}")
    arr = np.array(pair, dtype=np.int64)
    _ADDRESSES[key] = (fn, signature, arr)
    return arr


class DirectCall:
    """Call a dispatcher compiled for exactly one signature through its compiled entry point.

    A numba dispatcher resolves the type of every argument on every call before it picks
    the compiled version (~20 us for a kernel of many arguments).  The compiled entry
    point skips the resolution but trusts its arguments, so each array is checked here (type,
    dtype, rank, C order: ~0.2 us); an argument that fails goes through the dispatcher, which
    converts it or raises numba's usual ``TypeError``.  Scalars are converted with checks by
    the entry point itself.  (Function arguments are not accepted: the kernel takes model
    functions as address arrays, :func:`addresses`.)
    """

    def __init__(self, dispatcher):
        self.dispatcher = dispatcher
        self._entry = None
        self._arrays: tuple = ()

    def _resolve(self) -> None:
        ovs = self.dispatcher.overloads
        if len(ovs) != 1:  # pragma: no cover - the kernel is compiled for one signature
            self._entry = self.dispatcher
            return
        (sig, cres), = ovs.items()
        self._arrays = tuple((i, np.dtype(t.dtype.name), t.ndim) for i, t in enumerate(sig)
                             if isinstance(t, types.Array) and t.layout == "C")
        if len(self._arrays) + sum(isinstance(t, (types.Integer, types.Float)) for t in sig) \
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
        return self._entry(*args)


# --- stand-ins for the optional functions --------------------------------
#
# numba ``cfunc`` objects: the kernel calls them through their C wrapper (no jit
# address, :func:`addresses`).  They never raise, so the wrapper's lack of
# exception propagation does not matter here.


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


# --- the kernel's signature ----------------------------------------------------------------
#
# The driver loop, solver_kernel.integrate, runs every method (Rosenbrock and BDF) with its
# arguments packed in a few arrays (solver_options: the slots of each).

KERNEL_RETURN = types.Tuple(
    (
        types.float64[:, ::1],  # out
        types.int64,  # n_valid
        types.float64,  # t_final (last accepted t)
        types.float64[::1],  # y_final (last accepted y)
        types.int64,  # status
        types.int64,  # fail_component
        types.float64,  # h_last
        types.int64[::1],  # stats
        types.float64[::1],  # event times
        types.int64[::1],  # event indices
        types.int64[::1],  # event directions
        types.int64,  # number of events (may exceed the log size)
    )
)

KERNEL_SIGNATURE = KERNEL_RETURN(
    types.int64[:, ::1],  # functions: rows FN_* of [c_address, jit_address] (addresses())
    types.int64[::1],  # options: integer options, slots IO_* (solver_options)
    types.float64[::1],  # reals: real options, slots FO_*
    types.float64[:, ::1],  # tableau: the Rosenbrock tableau, packed (solver_options.pack_tableau)
    types.int64[::1],  # color_ptr: column groups for the finite-difference Jacobian
    types.int64[::1],  # color_cols
    types.boolean[:, ::1],  # pattern: sparsity of df/dy
    types.int64[::1],  # directions of the switching functions
    types.float64[::1],  # y0
    types.float64[::1],  # p (modified in place by handlers)
    types.float64[::1],  # t_eval
    types.float64[::1],  # rtol
    types.float64[::1],  # atol
    types.float64[::1],  # tstops
)


@nb.njit(cache=True, error_model="numpy", inline="always")
def model_functions(rhs_at, jac_at, dfdt_at, events_at, handler_at):
    """The kernel's model functions from their address arrays (solver_types.addresses)."""
    return (as_rhs(rhs_at[0], rhs_at[1]), as_jac(jac_at[0], jac_at[1]), as_dfdt(dfdt_at[0], dfdt_at[1]),
            as_events(events_at[0], events_at[1]), as_handler(handler_at[0], handler_at[1]))
