"""Checks of the files and folders a command will write, made before it computes anything.

A simulation that runs for a minute and then cannot write ``--out`` (a folder of that
name exists, the folder above does not, the suffix names no format) would lose its
result.  The ``*_option`` callbacks check each such option while the command line is
parsed, before any work: a bad path is a usage error (exit status 2, no traceback,
"Invalid value for '--out': ...").  :func:`writing` turns an operating-system error
while writing (a full disk) into a clear message as well.
"""

from __future__ import annotations

import contextlib
import os
from pathlib import Path

import typer

from hydroservo.errors import HydroservoError, InputError

#: formats of the time-history tables (``SimulationResult.write`` and the cue tables)
TABLE_SUFFIXES = (".parquet", ".csv")


def figure_suffixes() -> tuple[str, ...]:
    """The file types matplotlib can save (``.png``, ``.svg``, ``.pdf``, ...)."""
    from matplotlib.backend_bases import FigureCanvasBase

    return tuple("." + k for k in sorted(FigureCanvasBase.get_supported_filetypes()))


def _writable_parent(path: Path) -> None:
    parent = path.parent if str(path.parent) else Path(".")
    if not parent.is_dir():
        raise InputError("", str(path), f"cannot be written: the folder {str(parent)!r} does not exist")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise InputError("", str(path), f"cannot be written: no permission to write in {str(parent)!r}")


def check_output_file(path: Path | None, suffixes: tuple[str, ...]) -> None:
    """``path`` (if given) can be created or replaced as a file of one of ``suffixes``."""
    if path is None:
        return
    if path.is_dir():
        raise InputError("", str(path), "is a folder; give a file name")
    if path.suffix.lower() not in suffixes:
        raise InputError("", str(path), f"must end in one of {', '.join(suffixes)}")
    if path.exists() and not os.access(path, os.W_OK):
        raise InputError("", str(path), "cannot be replaced: no permission to write it")
    _writable_parent(path)


def check_figure(path: Path | None) -> None:
    """``path`` (if given) can be written as a matplotlib figure."""
    if path is not None:
        check_output_file(path, figure_suffixes())


def check_output_dir(path: Path | None) -> None:
    """``path`` (if given) is an existing folder, or one that can be created."""
    if path is None:
        return
    if path.exists() and not path.is_dir():
        raise InputError("", str(path), "is a file; give a folder")
    probe = path
    while not probe.exists():  # the nearest existing ancestor must be a writable folder
        probe = probe.parent
    if not probe.is_dir() or not os.access(probe, os.W_OK | os.X_OK):
        raise InputError("", str(path), f"cannot be created or written: {str(probe)!r} is not a writable folder")


def _callback(check):
    def callback(value):
        try:
            check(value)
        except InputError as exc:
            raise typer.BadParameter(str(exc)) from None
        return value

    return callback


#: ``callback=`` of an option naming a time-history table (.parquet or .csv)
table_option = _callback(lambda p: check_output_file(p, TABLE_SUFFIXES))
#: ``callback=`` of an option naming a TOML file to write
toml_option = _callback(lambda p: check_output_file(p, (".toml",)))
#: ``callback=`` of an option naming a figure
figure_option = _callback(check_figure)
#: ``callback=`` of an option naming an output folder
folder_option = _callback(check_output_dir)


@contextlib.contextmanager
def writing(option: str, path):
    """Turn an operating-system error while writing ``path`` into a clear error."""
    try:
        yield
    except OSError as exc:
        reason = exc.strerror or str(exc)
        raise HydroservoError(f"{option} {str(path)!r}: could not be written ({reason})") from None
