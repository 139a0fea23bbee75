"""Start-up shortcuts: the three places where hydroservo changes how a library loads.

Each one makes a command start faster and changes no result; each is tied to the library
version it was written against and skipped for any other; and all of them are switched off
by setting ``HYDROSERVO_PLAIN_STARTUP=1`` in the environment, which leaves the libraries
exactly as they ship (slower starts, same numbers; the test suite runs a command that way).

1. :func:`import_pint` -- pint imports dask (~0.1-0.2 s) only to let a Quantity wrap dask
   arrays, which hydroservo never does; dask is hidden while pint loads.
2. :func:`load_cached_kernels_without_refresh` -- numba "refreshes" its CPU target before it
   loads a function from the disk cache (~0.24 s of imports plus ~0.2 s probing
   scipy.linalg's BLAS); loading cached object code needs none of it.
3. the console entry (:func:`hydroservo.cli.main.main`): the garbage collector paused for
   the first second (imports allocate hundreds of thousands of long-lived objects), and the
   process ended with ``os._exit`` after the atexit handlers and a flush of the standard
   streams, skipping the interpreter's teardown of numba, numpy and scipy (~0.25 s).

This module imports nothing from hydroservo: every layer may use it.
"""

from __future__ import annotations

import os
import sys

#: the environment variable that switches every shortcut off
PLAIN_ENV = "HYDROSERVO_PLAIN_STARTUP"

#: numba versions the cache shortcut was written against (major.minor)
NUMBA_VERSIONS = ("0.68",)


def enabled() -> bool:
    """False when the user asked for the libraries' own start-up (``HYDROSERVO_PLAIN_STARTUP=1``)."""
    return os.environ.get(PLAIN_ENV, "").strip().lower() in ("", "0", "false", "no")


def _version_ok(version: str, supported: tuple[str, ...]) -> bool:
    return any(version == v or version.startswith(v + ".") for v in supported)


def import_pint():
    """Import pint with dask hidden from its optional-dependency probe (a ``None`` entry in
    ``sys.modules`` makes the probe find nothing); the studies import dask themselves
    afterwards, unaffected."""
    hide = enabled() and "dask" not in sys.modules
    if hide:
        sys.modules["dask"] = None  # type: ignore[assignment]
    try:
        import pint
    finally:
        if hide:
            del sys.modules["dask"]
    return pint


def load_cached_kernels_without_refresh() -> bool:
    """Let numba load cached machine code without first initialising its whole CPU target;
    True if the shortcut is in place.

    The cached library is complete object code, linked against the C helpers the target
    context registers when it is created and against the reference-counting runtime, which is
    initialised here.  Anything that really compiles goes through numba's compiler, which
    refreshes the context itself (``CompilerBase.__init__``), so a cache miss compiles exactly
    as before.  The method replaced is ``numba.core.caching.Cache.load_overload`` (numba 0.68:
    refresh, then ``_load_overload`` under an I/O guard); with another numba, or without the
    two private methods it calls, numba's own method stays.
    ``tests/test_simulation.py::test_cli_simulate_start_path_stays_light`` checks that a
    cached start never refreshes."""
    import numba
    from numba.core import caching

    if getattr(caching.Cache.load_overload, "_hydroservo", False):
        return True
    if not (enabled() and _version_ok(numba.__version__, NUMBA_VERSIONS)
            and hasattr(caching.Cache, "_load_overload")
            and hasattr(caching.Cache, "_guard_against_spurious_io_errors")):
        return False
    from numba.core.runtime import rtsys

    def load_overload(self, sig, target_context):
        rtsys.initialize(target_context)  # cached code calls the runtime's allocator
        with self._guard_against_spurious_io_errors():
            return self._load_overload(sig, target_context)

    load_overload._hydroservo = True
    caching.Cache.load_overload = load_overload
    return True
