"""Packed layouts: the named fields of a flat array, their places computed once from their sizes.

The compiled kernels take their parameters and state in flat float arrays (one argument each:
every argument of the tick costs dispatch time) and read them at module-level ints and slices,
which numba compiles in as constants. A :class:`Layout` declares such an array once, as its fields'
names and sizes in order; each module then binds its constants from it
(``POSITION = COMMAND.part("position")``), so no offset is numbered by hand and a field added in
the middle moves the ones after it.
"""

from __future__ import annotations

from drill_env.errors import BadValueError


class Layout:
    """Fields laid end to end: a bare name is one number, ``(name, size)`` a run of ``size``.

    Args:
        what: what the array holds, for error messages.
        fields: the fields in order, each a name or a ``(name, size)`` pair with ``size >= 1``.
    """

    def __init__(self, what: str, *fields: str | tuple[str, int]) -> None:
        self.what = what
        self._places: dict[str, tuple[int, int]] = {}
        offset = 0
        for field in fields:
            name, size = (field, 1) if isinstance(field, str) else field
            if name in self._places:
                raise BadValueError(f"{what}: field {name!r} declared twice")
            if size < 1:
                raise BadValueError(f"{what}: field {name!r} must have a size of at least 1, got {size}")
            self._places[name] = (offset, size)
            offset += size
        self.size = offset
        """How many numbers the array holds."""

    @property
    def names(self) -> tuple[str, ...]:
        """The fields' names, in order."""
        return tuple(self._places)

    def _place(self, name: str) -> tuple[int, int]:
        try:
            return self._places[name]
        except KeyError:
            known = ", ".join(self._places)
            raise BadValueError(f"{self.what} has no field {name!r} (fields: {known})") from None

    def index(self, name: str) -> int:
        """The offset of a field of one number."""
        offset, size = self._place(name)
        if size != 1:
            raise BadValueError(f"{self.what}: field {name!r} holds {size} numbers; use part()")
        return offset

    def part(self, name: str) -> slice:
        """The slice a field of several numbers takes."""
        offset, size = self._place(name)
        return slice(offset, offset + size)

    def offset(self, name: str) -> int:
        """Where a field starts, for indexing into it by position (``offset + i``)."""
        return self._place(name)[0]
