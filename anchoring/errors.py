"""Typed errors of the anchoring core.

Every error a user can provoke with bad input is one of these, and each message
says what was wrong and where (the symbol, property, percept or text position).
They all derive from :class:`AnchoringError`, so a caller can catch the whole
family at once; errors that are also plain value errors derive from
:class:`ValueError` too, so generic code that expects one keeps working.
"""

from __future__ import annotations

__all__ = [
    "AnchoringError",
    "ContradictoryDescriptionError",
    "DescriptionError",
    "DescriptionInsufficient",
    "InvalidMeasurementError",
    "InvalidPerceptError",
    "InvalidTrackError",
    "InvalidValueError",
    "ParseError",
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
