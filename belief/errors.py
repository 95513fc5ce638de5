"""Typed errors of the belief package.

They derive from :class:`anchoring.errors.AnchoringError`, so a recovery loop
can catch the anchoring family at once, and say plainly what went wrong.
The important one is :class:`InconsistentEvidence`: the paper's hypotheses
(§4, "Formulating the initial situations and goals") are all ruled out by the
evidence, so "no hypothesis is consistent" and the recovery loop must act
(re-observe, or re-formulate the situation).
"""

from __future__ import annotations

from anchoring.errors import AnchoringError

__all__ = [
    "BeliefError",
    "BeliefTooLarge",
    "InconsistentEvidence",
    "InvalidNoiseError",
    "PoseStampError",
    "UnknownFluentError",
]


class BeliefError(AnchoringError):
    """Base class of every error raised by :mod:`belief`."""


class InconsistentEvidence(BeliefError):
    """No hypothesis is consistent with the evidence (the product of all factors is 0).

    Attributes
    ----------
    provenance : tuple of str
        Where the evidence that made the belief inconsistent came from (e.g.
        ``("look-at pi2 from r1_2: mark seen",)``); empty when unknown.
    """

    def __init__(self, message: str, provenance: tuple[str, ...] = ()) -> None:
        super().__init__(message)
        self.provenance = provenance


class UnknownFluentError(BeliefError, KeyError):
    """A fluent atom (``("mark", "pi2")``) that the belief does not hold."""

    def __str__(self) -> str:
        return str(self.args[0]) if self.args else ""


class BeliefTooLarge(BeliefError, ValueError):
    """A dense table would exceed the configured number of entries."""


class InvalidNoiseError(BeliefError, ValueError):
    """A sensor model (:mod:`belief.sensor_model`) with bad parameters."""


class PoseStampError(BeliefError, ValueError):
    """A robot report stamped with a pose the pose graph does not have (or skips one)."""
