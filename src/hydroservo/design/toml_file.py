"""Reading a TOML input file (design, platform, study, cases, valve datasheet): one place that
turns every way a file can be unreadable into a :class:`~hydroservo.errors.DesignFileError`
naming the file, so no loader lets a traceback through.

Handled: a missing file, a folder, a file without read permission or another OS error, bytes
that are not UTF-8 (a binary file), a UTF-8 byte-order mark (accepted: editors on some systems
write one), invalid TOML, and nesting so deep that the parser recurses past Python's limit
(``tomllib`` raises RecursionError on a few thousand nested arrays)."""

from __future__ import annotations

import tomllib
from pathlib import Path
from typing import Any

from hydroservo.errors import DesignFileError


def read_toml(path: str | Path) -> dict[str, Any]:
    """The parsed contents of the TOML file at ``path``; DesignFileError on any problem."""
    p = Path(path)
    if p.is_dir():
        raise DesignFileError(str(p), ["is a folder, not a file"])
    try:
        text = p.read_text(encoding="utf-8-sig")  # -sig: a leading byte-order mark is dropped
    except FileNotFoundError:
        raise DesignFileError(str(p), ["file not found"]) from None
    except UnicodeDecodeError as exc:
        raise DesignFileError(str(p), [f"is not a UTF-8 text file (byte {exc.start}: {exc.reason})"]) from None
    except OSError as exc:
        raise DesignFileError(str(p), [f"cannot be read: {exc.strerror or exc}"]) from None
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise DesignFileError(str(p), [f"is not valid TOML: {exc}"]) from None
    except RecursionError:
        raise DesignFileError(str(p), ["is nested too deeply to read (arrays or tables thousands of levels deep)"]) from None


__all__ = ["read_toml"]
