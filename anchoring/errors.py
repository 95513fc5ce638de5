"""Typed errors of the anchoring core.

Every error a user can provoke with bad input is one of these, and each message
says what was wrong and where (the symbol, property, percept or text position).
They all derive from :class:`AnchoringError`, so a caller can catch the whole
family at once; errors that are also plain value errors derive from
:class:`ValueError` too, so generic code that expects one keeps working.

:class:`RobotError` is the one exception here that is *not* the library's: a
robot (its driver) raises it when it cannot do what it was asked. It lives in
this bottom layer because both sides of the robot protocol need it: ``sensors``
(the simulated robot) raises it, ``planning.recovery`` (which never imports
``sensors``) catches it.
"""

from __future__ import annotations

__all__ = [
    "AnchoringError",
    "ContradictoryDescriptionError",
    "DescriptionError",
    "DescriptionInsufficient",
    "DuplicatePerceptError",
    "InvalidMeasurementError",
    "InvalidParameterError",
    "InvalidPerceptError",
    "InvalidTrackError",
    "InvalidValueError",
    "ParseError",
    "RobotError",
    "UndeclaredSymbolError",
    "UnknownPropertyError",
    "UnknownSymbolError",
]


class AnchoringError(Exception):
    """Base class of every error raised by the anchoring core."""


class ParseError(AnchoringError, ValueError):
    """A text in the paper's syntax could not be read.

    Parameters
    ----------
    message : str
        What was expected, and what was found instead.
    source : str
        The file name (or ``"<string>"``) the text came from.
    line, column : int
        1-based position of the offending token.
    """

    def __init__(self, message: str, source: str, line: int, column: int) -> None:
        self.reason = message
        self.source = source
        self.line = line
        self.column = column
        super().__init__(f"{source}:{line}:{column}: {message}")


class DescriptionError(AnchoringError, ValueError):
    """A description is malformed (beyond plain syntax)."""


class UnknownPropertyError(DescriptionError):
    """A property or relation name that the vocabulary does not declare."""


class InvalidValueError(DescriptionError):
    """A property value outside the property's declared domain."""


class UndeclaredSymbolError(DescriptionError):
    """A relation names a symbol that the description never describes."""


class ContradictoryDescriptionError(DescriptionError):
    """A symbol is described twice with values that cannot both hold."""


class UnknownSymbolError(AnchoringError, KeyError):
    """A symbol that has no anchor (or no description) where one was required."""

    def __str__(self) -> str:  # KeyError quotes its argument; keep the sentence readable
        return str(self.args[0]) if self.args else ""


class InvalidPerceptError(AnchoringError, ValueError):
    """A percept with malformed data (NaN position, bad covariance, bad distribution)."""


class DuplicatePerceptError(InvalidPerceptError):
    """One report holds two percepts with the same id *and* the same modality.

    Percepts that share an id but come from different sensors are one object
    seen twice and are merged (:func:`anchoring.relational.merge_percepts`);
    two from the same sensor are two detections under one name, and merging
    them would depend on their order. :attr:`duplicates` lists the
    ``(id, modality)`` pairs, sorted.
    """

    def __init__(self, message: str, duplicates: tuple[tuple[str, str], ...] = ()) -> None:
        super().__init__(message)
        self.duplicates = duplicates


class InvalidParameterError(AnchoringError, ValueError):
    """A constructor parameter with a bad value: a NaN rate, a bad vocabulary entry...

    The message names the parameter, its owner and the value.
    """


class InvalidMeasurementError(AnchoringError, ValueError):
    """A robot-relative measurement, odometry step or pose fix with bad values."""


class InvalidTrackError(AnchoringError, ValueError):
    """A position track started or updated with malformed numbers (shapes, NaN, not PD)."""


class DescriptionInsufficient(AnchoringError):
    """Case 5 of the paper's table: several percepts fully match a definite description.

    No observation can help; the description must be made more precise. The
    situation that raised it is kept in :attr:`situation` for inspection.
    """

    def __init__(self, message: str, situation: object | None = None) -> None:
        super().__init__(message)
        self.situation = situation


class RobotError(Exception):
    """A robot could not do what it was asked: a driver or its hardware failed.

    Raised by an implementation of :class:`planning.recovery.robot.Robot` (a
    real robot's driver, or the simulated one of :mod:`sensors`), never by the
    library's own reasoning: a camera whose driver gives no frame, a sensor
    that does not answer within its driver's timeout, a detection that cannot
    be made into a valid :class:`~anchoring.percept.Percept` (the driver
    raises this error with the :class:`InvalidPerceptError` as its cause), or
    a report that breaks the protocol. The recovery loop reports it as a
    clean failure with its message as the reason (the robot could not go on);
    any other exception out of a robot call stays an internal error.
    Deliberately not an :class:`AnchoringError`: it is not the library's.
    """
