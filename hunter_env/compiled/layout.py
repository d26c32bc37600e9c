"""Named slots of a flat float64 array that compiled code reads by index.

The controller's parameters, state and report and the score tracker's state are each one float64
array, which numba-compiled code indexes with module-level integers (numba folds them into
constants). A :class:`Layout` hands those integers out in declaration order, so each array's
layout is its list of declarations: adding a gain is one line, and no two names can share a slot.

    PARAMS = Layout("controller parameters")
    P_DT = PARAMS.slot("dt")             # 0
    P_HIP_X = PARAMS.block("hip_x", 4)   # the first of 4 consecutive slots
    N_PARAMS = PARAMS.size
"""

from __future__ import annotations


class Layout:
    """The slots of one flat array, allocated in the order they are declared."""

    def __init__(self, name: str) -> None:
        self.name = name
        #: the array's length so far (its final length once every slot is declared)
        self.size = 0
        #: name -> its slots, in declaration order
        self.fields: dict[str, slice] = {}

    def block(self, name: str, width: int) -> int:
        """Declare ``width`` consecutive slots named ``name``; the index of the first."""
        if name in self.fields:
            raise ValueError(f"{self.name}: {name!r} is declared twice")
        if width < 1:
            raise ValueError(f"{self.name}: {name!r} needs at least one slot, got {width}")
        start = self.size
        self.fields[name] = slice(start, start + width)
        self.size += width
        return start

    def slot(self, name: str) -> int:
        """Declare one slot named ``name``; its index."""
        return self.block(name, 1)

    def names(self) -> tuple[str, ...]:
        """The declared names, in order."""
        return tuple(self.fields)
