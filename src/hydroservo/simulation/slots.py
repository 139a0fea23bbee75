"""Named slots of the flat float64 vectors the compiled models work on.

A layout module declares each slot on its own line, ``P_STROKE = PARAMS.add("stroke")``,
so that every index is a plain module-level integer a reader, a linter and numba all
see (numba freezes module globals at compile time: using them costs nothing), and the
offsets follow from the order of the lines: a new slot is one new line.
"""

from __future__ import annotations


class Slots:
    """Consecutive named slots of one vector: ``add`` returns the offset of the next
    ``length`` entries; ``slices`` maps each name to its slice, ``size`` is the end of the
    last slot.  ``start``: the offset of the first slot (a second region of the same vector,
    such as the work area after the parameters)."""

    def __init__(self, start: int = 0) -> None:
        self.slices: dict[str, slice] = {}
        self.start = start
        self.size = start

    def add(self, name: str, length: int = 1) -> int:
        if name in self.slices:
            raise ValueError(f"slot {name!r} declared twice")
        if length < 1:
            raise ValueError(f"slot {name!r} needs a positive length, got {length}")
        off = self.size
        self.slices[name] = slice(off, off + length)
        self.size += length
        return off

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(self.slices)
