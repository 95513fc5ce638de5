"""Matching a description against a percept: full, partial or none, and graded.

Paper §2, "Matching". *Definition*: given a percept π and a description δ, π
*fully matches* δ if each property in δ matches a property in π and
vice-versa; π *partially matches* δ if each property in δ that π observes
matches, but some property in δ is not observed in π; otherwise π does not
match δ. Properties that π observes and δ does not mention are unconstrained
by δ, so they cannot break a match ("vice-versa" is read that way: the
percept's properties must not contradict the description).

Each property also gets a graded *degree* in [0, 1]: the probability mass the
percept puts on values that agree with the description, each weighted by the
vocabulary's similarity between values. The property matches when its degree
reaches the vocabulary's threshold. The match's degree is the product of the
degrees of the observed properties (a likelihood when the percept's masses
are probabilities); unobserved properties are listed in
:attr:`Match.missing` and left to the belief layer, which holds them as
latent variables.

Relations (§3) are matched the same way between two percepts:
:func:`relation_degree` gives the fuzzy degree of ``near`` from the estimated
positions, or the degree a sensor reported, or ``None`` when it cannot be
established (no position, no report).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from enum import Enum

from anchoring.description import ObjectDescription, PropertyConstraint, RelationConstraint
from anchoring.percept import Percept
from anchoring.vocabulary import DEFAULT_VOCABULARY, RelationMeasure, RelationSpec, Vocabulary

__all__ = [
    "Match",
    "MatchKind",
    "PropertyMatch",
    "RelationDegree",
    "RelationMatch",
    "match",
    "match_relation",
    "relation_degree",
]


class MatchKind(Enum):
    """The Definition's three outcomes (for one property: matches, unobserved, mismatches)."""

    FULL = "full"
    PARTIAL = "partial"
    NONE = "none"


@dataclass(frozen=True, slots=True)
class PropertyMatch:
    """How one property of the description fares against the percept."""

    name: str
    wanted: tuple[str, ...]
    observed: dict[str, float] | None
    degree: float | None
    kind: MatchKind

    def __str__(self) -> str:
        if self.observed is None:
            return f"{self.name}: unobserved (wanted {' '.join(self.wanted)})"
        obs = " ".join(f"{v}:{p:.2g}" for v, p in self.observed.items())
        want = " ".join(self.wanted)
        return (
            f"{self.name}: {self.kind.value} (wanted {want}, saw {obs}, degree {self.degree:.3g})"
        )


@dataclass(frozen=True, slots=True)
class Match:
    """The match of one percept against one object's own (unary) description."""

    symbol: str
    percept: Percept
    kind: MatchKind
    degree: float
    properties: tuple[PropertyMatch, ...]

    @property
    def missing(self) -> tuple[str, ...]:
        """Names of the described properties that the percept does not observe."""
        return tuple(p.name for p in self.properties if p.kind is MatchKind.PARTIAL)

    @property
    def mismatched(self) -> tuple[str, ...]:
        """Names of the described properties the percept contradicts."""
        return tuple(p.name for p in self.properties if p.kind is MatchKind.NONE)

    def __str__(self) -> str:
        extra = f", missing {' '.join(self.missing)}" if self.missing else ""
        bad = f", mismatched {' '.join(self.mismatched)}" if self.mismatched else ""
        return (
            f"{self.percept.id} ~ {self.symbol}: {self.kind.value} ({self.degree:.3g}{extra}{bad})"
        )


def _property_match(
    constraint: PropertyConstraint, percept: Percept, vocabulary: Vocabulary, symbol: str
) -> PropertyMatch:
    spec = vocabulary.property(constraint.name, f"of symbol {symbol!r}")
    dist = percept.properties.get(constraint.name)
    if dist is None:
        return PropertyMatch(constraint.name, constraint.values, None, None, MatchKind.PARTIAL)
    degree = sum(
        mass * max(spec.compare(value, w) for w in constraint.values)
        for value, mass in dist.items()
    )
    degree = min(1.0, degree)
    kind = MatchKind.FULL if degree >= spec.threshold - 1e-12 else MatchKind.NONE
    return PropertyMatch(constraint.name, constraint.values, dict(dist), degree, kind)


def match(
    description: ObjectDescription,
    percept: Percept,
    vocabulary: Vocabulary = DEFAULT_VOCABULARY,
) -> Match:
    """Match a percept against the *own* properties of ``description``.

    Relations to secondary objects are not considered here (see
    :mod:`anchoring.relational`).

    Parameters
    ----------
    description : ObjectDescription
        The description; only its unary properties are used.
    percept : Percept
        The percept to test.
    vocabulary : Vocabulary
        Declares the properties, their thresholds and value similarities.

    Returns
    -------
    Match
        ``FULL`` when every described property is observed and matches,
        ``PARTIAL`` when those observed match but some are unobserved, and
        ``NONE`` when an observed property mismatches.

    Raises
    ------
    UnknownPropertyError
        The description uses a property the vocabulary does not declare.
    """
    pms = tuple(
        _property_match(c, percept, vocabulary, description.symbol) for c in description.properties
    )
    if any(p.kind is MatchKind.NONE for p in pms):
        kind = MatchKind.NONE
    elif any(p.kind is MatchKind.PARTIAL for p in pms):
        kind = MatchKind.PARTIAL
    else:
        kind = MatchKind.FULL
    degree = 1.0
    for p in pms:
        if p.degree is not None:
            degree *= p.degree
    return Match(description.symbol, percept, kind, degree, pms)


def relation_degree(spec: RelationSpec, subject: Percept, obj: Percept) -> float | None:
    """The degree in [0, 1] to which ``(spec subject obj)`` holds, or ``None`` if unknown.

    Distance relations use the estimated positions (unknown without them);
    observed relations use what either percept reports about the other (for a
    symmetric relation, a report in either direction counts).
    """
    if spec.measure is RelationMeasure.DISTANCE:
        d = subject.distance_to(obj)
        return None if d is None else spec.membership(d)
    deg = subject.relations.get((spec.name, obj.id))
    if deg is None and spec.symmetric:
        deg = obj.relations.get((spec.name, subject.id))
    return deg


RelationDegree = Callable[[RelationSpec, Percept, Percept], float | None]
"""How the degree of ``(spec subject obj)`` is computed: :func:`relation_degree` by default.

A caller that knows more about positions than the percepts carry passes its own
(the recovery loop's reads the pose graph's joint estimate for a distance
relation between two objects it has landmarks of, and is :func:`relation_degree`
otherwise: :meth:`planning.recovery.executor.ExecutionContext.relation_degree`)."""


@dataclass(frozen=True, slots=True)
class RelationMatch:
    """How one relation constraint fares between a parent and a child percept."""

    name: str
    wanted: tuple[str, ...]
    degree: float | None
    kind: MatchKind

    def __str__(self) -> str:
        d = "unknown" if self.degree is None else f"{self.degree:.3g}"
        return f"{self.name} = {' '.join(self.wanted)}: {self.kind.value} ({d})"


def match_relation(
    constraint: RelationConstraint,
    parent: Percept,
    child: Percept,
    vocabulary: Vocabulary = DEFAULT_VOCABULARY,
    *,
    relate: RelationDegree = relation_degree,
) -> RelationMatch:
    """Match one relation constraint between the parent's and the child's percepts.

    The degree of ``= t`` is the relation's degree (``relate``, default
    :func:`relation_degree`), of ``= f`` its complement, and of ``= t f`` 1. An
    unknown relation is a partial match.
    """
    spec = vocabulary.relation(constraint.name)
    subject, obj = (child, parent) if constraint.inverse else (parent, child)
    raw = relate(spec, subject, obj)
    if raw is None:
        return RelationMatch(constraint.name, constraint.values, None, MatchKind.PARTIAL)
    if set(constraint.values) == {"t", "f"}:
        deg = 1.0
    elif constraint.values == ("t",):
        deg = raw
    else:
        deg = 1.0 - raw
    kind = MatchKind.FULL if deg >= spec.threshold - 1e-12 else MatchKind.NONE
    return RelationMatch(constraint.name, constraint.values, deg, kind)
