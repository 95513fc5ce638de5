"""Typed errors of the simulated world.

Every error a user can provoke with bad input to :mod:`sensors` is one of
these; each message names the object, place or parameter that was wrong. They
all derive from :class:`SensorError` (itself an
:class:`anchoring.errors.AnchoringError`), and the ones that are plain bad
values also derive from :class:`ValueError`.
"""

from __future__ import annotations

from anchoring.errors import AnchoringError

__all__ = [
    "EmptyViewError",
    "InvalidWorldError",
    "ObjectOverlapError",
    "PlaceInsideObjectError",
    "SensorError",
    "UnknownKindError",
    "UnknownObjectError",
    "UnknownPerceptIdError",
    "UnknownPlaceError",
]


class SensorError(AnchoringError):
    """Base class of every error raised by :mod:`sensors`."""


class InvalidWorldError(SensorError, ValueError):
    """A world, object, place or parameter with malformed data."""


class ObjectOverlapError(InvalidWorldError):
    """Two objects (or an object and an obstacle) occupy the same floor space."""


class PlaceInsideObjectError(InvalidWorldError):
    """A place (a robot pose) lies inside an object, an obstacle or outside every room."""


class UnknownKindError(InvalidWorldError, KeyError):
    """An object kind that is not registered (see :func:`sensors.objects.register_kind`)."""

    def __str__(self) -> str:  # KeyError quotes its argument
        return str(self.args[0]) if self.args else ""


class UnknownPlaceError(SensorError, KeyError):
    """A place name the world does not define."""

    def __str__(self) -> str:
        return str(self.args[0]) if self.args else ""


class UnknownObjectError(SensorError, KeyError):
    """An object name the world does not contain."""

    def __str__(self) -> str:
        return str(self.args[0]) if self.args else ""


class UnknownPerceptIdError(SensorError, KeyError):
    """A percept id the simulated perception never assigned (never seen)."""

    def __str__(self) -> str:
        return str(self.args[0]) if self.args else ""


class EmptyViewError(SensorError):
    """The camera's rays hit no geometry at all (looking at nothing)."""
