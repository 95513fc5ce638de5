"""Typed errors of the planning package.

Every error a user can provoke with bad input (a domain, problem or plan
text, or an unsolvable problem) is one of these. They derive from
:class:`PlanningError`, itself an :class:`anchoring.errors.AnchoringError`, so
a caller can catch the whole family at once. The CLI maps
:class:`NoPlanError` to exit code 1 and every other planning error to 2.
"""

from __future__ import annotations

from anchoring.errors import AnchoringError, ParseError

__all__ = [
    "BudgetExceeded",
    "InvalidConfigError",
    "InvalidDomainError",
    "InvalidProblemError",
    "NoPlanError",
    "PlanningError",
    "PlanningParseError",
    "UndefinedNameError",
]


class PlanningError(AnchoringError):
    """Base class of every error raised by :mod:`planning`."""


class PlanningParseError(ParseError, PlanningError):
    """A domain, problem or plan text does not follow the syntax.

    The message names the file, line and column and what was expected
    (see :class:`anchoring.errors.ParseError`).
    """


class UndefinedNameError(PlanningError, ValueError):
    """An action, fluent or object that the domain or problem does not declare.

    Parameters
    ----------
    message : str
        What is undefined and where it was used.
    kind : str
        ``"action"``, ``"fluent"``, ``"object"`` or ``"variable"``.
    name : str
        The undefined name.
    """

    def __init__(self, message: str, kind: str = "", name: str = "") -> None:
        super().__init__(message)
        self.kind = kind
        self.name = name


class InvalidDomainError(PlanningError, ValueError):
    """A domain that parses but cannot be used (an unbound parameter, bad weights...)."""


class InvalidConfigError(PlanningError, ValueError):
    """A configuration value that cannot be used, e.g. a recovery loop's semantics.

    Raised by :class:`planning.recovery.RecoveryConfig` for a ``semantics``
    that is not a :class:`belief.worlds.Semantics` member.
    """


class InvalidProblemError(PlanningError, ValueError):
    """A problem that parses but cannot be planned for.

    For example a hypothesis with a non-positive weight, a hypothesis that
    contradicts the initial facts, an effect on a known fluent that depends on
    a hidden fluent without an observation telling the cases apart, or
    effects on hidden fluents whose reachable worlds cannot be enumerated
    (see :mod:`planning.grounding`).
    """


class NoPlanError(PlanningError):
    """No plan reaches the goal; :attr:`reason` says why.

    :attr:`proven` is True when the planner proved that no plan of any length
    exists (two hypotheses that need different conclusions and that no action
    tells apart, or no action that observes anything); False when the search
    only found none within its depth.
    """

    def __init__(self, reason: str, *, proven: bool = False) -> None:
        super().__init__(reason)
        self.reason = reason
        self.proven = proven


class BudgetExceeded(PlanningError):
    """The search ran out of its time or node budget before finding any plan."""
