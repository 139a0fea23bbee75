"""Exceptions that the CLI turns into clear messages (exit status 2, no traceback)."""

from __future__ import annotations


class HydroservoError(Exception):
    """Base class of every error hydroservo raises on purpose."""


class InputError(HydroservoError, ValueError):
    """A user-supplied value is wrong: names the field, the value and what was expected."""

    def __init__(self, field: str, value: object, expected: str):
        self.field = field
        self.value = value
        self.expected = expected
        super().__init__(f"{field} = {value!r} {expected}" if field else f"{value!r} {expected}")


class DesignFileError(HydroservoError):
    """A design file (or cases file) failed validation; carries every problem found."""

    def __init__(self, path: str, problems: list[str]):
        self.path = path
        self.problems = problems
        lines = "\n".join(f"  - {p}" for p in problems)
        super().__init__(f"{path}: {len(problems)} problem(s)\n{lines}")


class CalculationError(HydroservoError):
    """A calculation cannot produce a finite, meaningful result for its inputs."""


def did_you_mean(name: str, options, prefix: str = "; ", *, listing: str | None = None,
                 cutoff: float = 0.6, key=None, aliases=None) -> str:
    """The hint an unknown-name message ends with: ``"; did you mean 'x'?"`` for the
    closest of ``options`` (:func:`difflib.get_close_matches`), else, when
    ``listing`` names them (``"expected one of"``), ``"; expected one of: a, b"``,
    else ``""``.  ``key`` normalises names before comparing (e.g. case and
    punctuation of valve or fluid names); the suggestion is the option as written.
    ``aliases`` maps further accepted spellings to the option each one names."""
    import difflib

    opts = list(options)
    pairs = [(o, o) for o in opts] + list((aliases or {}).items())
    keyed = {(key(k) if key else k): v for k, v in pairs}
    close = difflib.get_close_matches(key(name) if key else name, list(keyed), n=1, cutoff=cutoff)
    if close:
        return f"{prefix}did you mean '{keyed[close[0]]}'?"
    if listing:
        return f"{prefix}{listing}: {', '.join(map(str, opts))}"
    return ""
