"""Keep numba's on-disk cache of the compiled kernels consistent with their sources.

numba checks a cached function against the time stamp of its own source file only.  The
kernels inline functions across modules (the platform's right-hand side inlines
``channel_model.evaluate``, which reads offsets of ``layout``; the channel inlines the
orifice and bulk-modulus laws of ``calcs`` and ``fluids``), so after an edit of one of those
modules a cached caller would run the old code on the new parameter layout -- wrong numbers
(seen: NaN from the platform after a channel parameter was added).  At import, a hash of
every source file of the packages that hold compiled code is compared with the one stored
beside the cache; when it differs, their cached objects are removed and numba compiles
afresh on first use.  Costs a few milliseconds; does nothing where the cache lives elsewhere
(``NUMBA_CACHE_DIR``) or the package folder is read-only.
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

#: packages whose modules hold numba-compiled functions (``cache=True``)
PACKAGES = ("simulation", "platform", "calcs", "fluids", "cueing")
STAMP = ".kernel-sources.sha256"


def _sources(root: Path) -> list[Path]:
    return sorted(p for pkg in PACKAGES for p in (root / pkg).glob("*.py"))


def source_hash(root: Path) -> str:
    h = hashlib.sha256()
    for p in _sources(root):
        h.update(p.name.encode())
        h.update(p.read_bytes())
    return h.hexdigest()


def ensure_consistent_cache(root: Path | None = None) -> bool:
    """Remove the cached kernels if any compiled package's source changed since they were
    stored; True if it removed them."""
    if os.environ.get("NUMBA_CACHE_DIR"):
        return False
    root = root or Path(__file__).resolve().parents[1]
    stamp = root / "simulation" / "__pycache__" / STAMP
    try:
        digest = source_hash(root)
        if stamp.is_file() and stamp.read_text(encoding="ascii").strip() == digest:
            return False
        removed = False
        for pkg in PACKAGES:
            cache = root / pkg / "__pycache__"
            for f in [*cache.glob("*.nbi"), *cache.glob("*.nbc")]:
                f.unlink(missing_ok=True)
                removed = True
        stamp.parent.mkdir(exist_ok=True)
        tmp = stamp.with_suffix(f".{os.getpid()}.tmp")
        tmp.write_text(digest + "\n", encoding="ascii")
        os.replace(tmp, stamp)
        return removed
    except OSError:  # a read-only installation: numba's own checks are all there is
        return False
