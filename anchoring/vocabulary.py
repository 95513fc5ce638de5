"""Property and relation vocabularies: what a description may say, as data.

Paper §2 ("Matching"): matching compares the properties of a symbolic
description with those a sensor reports for a percept. Which properties
exist, which values each can take, which sensor observes it and how two values
compare are not wired into the matcher: they are declared here, so a user adds
a property (say ``material``, observed by a tactile sensor) by extending a
:class:`Vocabulary` without touching any other code.

Relations (paper §3, "Relational properties and ambiguity") are binary
properties between a primary and a secondary object. Their degree is either
computed from the percepts' estimated positions by a fuzzy membership on the
distance (``near`` is "a fuzzy relation on the estimated positions of
percepts"), or reported by a sensor (``touching``, which "cannot be
established ... from the current view" when the sensor does not report it).
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator, Mapping
from dataclasses import dataclass, field
from enum import Enum
from types import MappingProxyType

from anchoring._markdown import markdown_table
from anchoring.errors import InvalidParameterError, InvalidValueError, UnknownPropertyError
from anchoring.sexpr import is_atom

__all__ = [
    "BOOLEAN",
    "DEFAULT_VOCABULARY",
    "PropertySpec",
    "RelationMeasure",
    "RelationSpec",
    "Vocabulary",
]

BOOLEAN: tuple[str, str] = ("t", "f")
"""The paper's truth values: ``t`` (true) and ``f`` (false)."""

_RESERVED = frozenset({"and", "the", "a", "an", "=", "not", "or"})


def _check_name(name: str, what: str) -> None:
    if not is_atom(name) or name in _RESERVED:
        raise InvalidParameterError(
            f"{what} name {name!r} is not a valid atom of the paper's syntax"
        )


@dataclass(frozen=True, slots=True)
class PropertySpec:
    """A unary property that descriptions may constrain and sensors may observe.

    Parameters
    ----------
    name : str
        The property's name as written in descriptions, e.g. ``"shape"``.
    values : tuple of str, optional
        The closed domain of values, in printing order; ``None`` (default)
        leaves the domain open, so any atom is a value (shapes, odors).
    modality : str
        The sensor modality that observes it (``"vision"``, ``"olfaction"``):
        the recovery planner uses it to choose an observation action.
    viewpoint_dependent : bool
        True when a sensor can fail to see the property from one viewpoint
        although the object has it (the paper's mark). Such a property that
        is not reported makes a match *partial*, never a mismatch.
    similarity : mapping of (str, str) to float
        Graded agreement in [0, 1] between two *distinct* values (symmetric;
        unlisted pairs are 0, a value agrees with itself with 1). For example
        ``{("green", "olive"): 0.6}`` makes an olive percept a weak match for
        "green".
    threshold : float
        The degree at or above which an observed property counts as matching.
    """

    name: str
    values: tuple[str, ...] | None = None
    modality: str = "vision"
    viewpoint_dependent: bool = False
    similarity: Mapping[tuple[str, str], float] = field(default_factory=dict)
    threshold: float = 0.5

    def __post_init__(self) -> None:
        _check_name(self.name, "property")
        if self.values is not None:
            if not self.values:
                raise InvalidParameterError(f"property {self.name!r}: a closed domain needs values")
            for v in self.values:
                if not is_atom(v):
                    raise InvalidParameterError(
                        f"property {self.name!r}: value {v!r} is not a valid atom"
                    )
            if len(set(self.values)) != len(self.values):
                raise InvalidParameterError(
                    f"property {self.name!r}: repeated values in {self.values}"
                )
        sim: dict[tuple[str, str], float] = {}
        for (a, b), s in dict(self.similarity).items():
            if not 0.0 <= float(s) <= 1.0:
                raise InvalidParameterError(
                    f"property {self.name!r}: similarity {a}~{b} = {s} not in [0, 1]"
                )
            sim[(a, b)] = sim[(b, a)] = float(s)
        object.__setattr__(self, "similarity", MappingProxyType(sim))
        if not 0.0 < self.threshold <= 1.0:
            raise InvalidParameterError(
                f"property {self.name!r}: threshold {self.threshold} not in (0, 1]"
            )

    def compare(self, observed: str, wanted: str) -> float:
        """Agreement in [0, 1] between an observed and a wanted value."""
        if observed == wanted:
            return 1.0
        return self.similarity.get((observed, wanted), 0.0)

    def check_value(self, value: str, where: str = "") -> None:
        """Raise :class:`InvalidValueError` if ``value`` is outside a closed domain."""
        if self.values is not None and value not in self.values:
            at = f" {where}" if where else ""
            raise InvalidValueError(
                f"value {value!r} of property {self.name!r}{at} is not one of "
                f"{' '.join(self.values)}"
            )

    def order(self, values: Iterable[str]) -> tuple[str, ...]:
        """Deduplicate ``values`` into the domain's printing order (or first-seen order)."""
        seen = list(dict.fromkeys(values))
        if self.values is None:
            return tuple(seen)
        rank = {v: i for i, v in enumerate(self.values)}
        return tuple(sorted(seen, key=lambda v: rank.get(v, len(rank))))


class RelationMeasure(Enum):
    """How the degree of a relation between two percepts is obtained."""

    DISTANCE = "distance"
    """A fuzzy membership on the distance between the estimated positions."""
    OBSERVED = "observed"
    """Reported by a sensor in :attr:`Percept.relations`; unknown when absent."""


@dataclass(frozen=True, slots=True)
class RelationSpec:
    """A binary relation between a primary and a secondary object.

    Parameters
    ----------
    name : str
        The relation's name, e.g. ``"near"``.
    measure : RelationMeasure
        Where the degree comes from (distance membership or a sensor report).
    full, zero : float
        For :attr:`RelationMeasure.DISTANCE`: the membership is 1 at distances
        up to ``full`` metres, falls linearly, and is 0 from ``zero`` metres on.
    threshold : float
        The degree at or above which the relation counts as holding.
    symmetric : bool
        Whether ``(r a b)`` and ``(r b a)`` mean the same (``near`` is).
    viewpoint_dependent : bool
        True when a sensor sees the relation only from some viewpoints (the
        paper's ``touching``: "it cannot be established if two objects are
        touching from the current view"); the recovery then hypothesizes
        from where it can be seen, as for the mark.
    """

    name: str
    measure: RelationMeasure = RelationMeasure.DISTANCE
    full: float = 0.5
    zero: float = 1.5
    threshold: float = 0.5
    symmetric: bool = True
    viewpoint_dependent: bool = False

    def __post_init__(self) -> None:
        _check_name(self.name, "relation")
        if self.measure is RelationMeasure.DISTANCE and not 0.0 <= self.full < self.zero:
            raise InvalidParameterError(
                f"relation {self.name!r}: need 0 <= full < zero, got full={self.full} "
                f"zero={self.zero}"
            )
        if not 0.0 < self.threshold <= 1.0:
            raise InvalidParameterError(
                f"relation {self.name!r}: threshold {self.threshold} not in (0, 1]"
            )

    def membership(self, distance: float) -> float:
        """Fuzzy membership of a distance in the relation (distance measure only)."""
        if distance <= self.full:
            return 1.0
        if distance >= self.zero:
            return 0.0
        return (self.zero - distance) / (self.zero - self.full)


@dataclass(frozen=True, slots=True)
class Vocabulary:
    """The properties and relations that descriptions may use.

    A vocabulary is immutable; :meth:`extended` returns a new one with more
    (or redefined) entries.

    Examples
    --------
    >>> vocab = DEFAULT_VOCABULARY.extended(PropertySpec("material", modality="touch"))
    >>> vocab.property("material").modality
    'touch'
    """

    properties: Mapping[str, PropertySpec] = field(default_factory=dict)
    relations: Mapping[str, RelationSpec] = field(default_factory=dict)

    def __post_init__(self) -> None:
        both = set(self.properties) & set(self.relations)
        if both:
            raise InvalidParameterError(f"names used both as property and relation: {sorted(both)}")
        for key, spec in self.properties.items():
            if key != spec.name:
                raise InvalidParameterError(
                    f"property registered as {key!r} is named {spec.name!r}"
                )
        for key, rspec in self.relations.items():
            if key != rspec.name:
                raise InvalidParameterError(
                    f"relation registered as {key!r} is named {rspec.name!r}"
                )
        object.__setattr__(self, "properties", MappingProxyType(dict(self.properties)))
        object.__setattr__(self, "relations", MappingProxyType(dict(self.relations)))

    @classmethod
    def of(cls, *specs: PropertySpec | RelationSpec) -> Vocabulary:
        """Build a vocabulary from property and relation specs."""
        return cls().extended(*specs)

    def extended(self, *specs: PropertySpec | RelationSpec) -> Vocabulary:
        """Return a vocabulary with ``specs`` added (replacing same-named entries)."""
        props = dict(self.properties)
        rels = dict(self.relations)
        for s in specs:
            if isinstance(s, PropertySpec):
                rels.pop(s.name, None)
                props[s.name] = s
            else:
                props.pop(s.name, None)
                rels[s.name] = s
        return Vocabulary(props, rels)

    def property(self, name: str, where: str = "") -> PropertySpec:
        """The spec of a unary property, or :class:`UnknownPropertyError`."""
        try:
            return self.properties[name]
        except KeyError:
            raise UnknownPropertyError(self._unknown(name, where)) from None

    def relation(self, name: str, where: str = "") -> RelationSpec:
        """The spec of a relation, or :class:`UnknownPropertyError`."""
        try:
            return self.relations[name]
        except KeyError:
            raise UnknownPropertyError(self._unknown(name, where)) from None

    def is_relation(self, name: str) -> bool:
        """True when ``name`` is a declared relation."""
        return name in self.relations

    def _unknown(self, name: str, where: str) -> str:
        at = f" {where}" if where else ""
        kind = "relation" if name in self.relations else "property"
        known = ", ".join(sorted(self.properties)) or "none"
        rels = ", ".join(sorted(self.relations)) or "none"
        return (
            f"unknown {kind} {name!r}{at}: the vocabulary declares the properties {known} "
            f"and the relations {rels} (extend it with Vocabulary.extended)"
        )

    def __iter__(self) -> Iterator[str]:
        yield from self.properties
        yield from self.relations

    def _repr_markdown_(self) -> str:
        rows = []
        for p in self.properties.values():
            vals = " ".join(p.values) if p.values else "(open)"
            note = "viewpoint-dependent" if p.viewpoint_dependent else ""
            rows.append([p.name, "property", vals, p.modality, note])
        for r in self.relations.values():
            note = (
                f"membership 1 up to {r.full} m, 0 from {r.zero} m"
                if r.measure is RelationMeasure.DISTANCE
                else "reported by a sensor"
            )
            rows.append([r.name, "relation", "t f", r.measure.value, note])
        return markdown_table(["name", "kind", "values", "modality", "note"], rows)


DEFAULT_VOCABULARY = Vocabulary.of(
    PropertySpec("shape"),
    PropertySpec(
        "color",
        similarity={("red", "orange"): 0.4, ("green", "olive"): 0.6, ("blue", "cyan"): 0.5},
    ),
    PropertySpec("mark", BOOLEAN, viewpoint_dependent=True),
    PropertySpec("odor", modality="olfaction"),
    PropertySpec("size", ("small", "medium", "large")),
    RelationSpec("near", RelationMeasure.DISTANCE, full=0.6, zero=1.4),
    RelationSpec("touching", RelationMeasure.OBSERVED, viewpoint_dependent=True),
)
"""The vocabulary of the paper's experiments.

``shape``, ``color`` and ``odor`` have open domains (any garbage can, gas
bottle, cup ... ; any substance); ``mark`` is boolean and viewpoint-dependent;
``near`` holds with degree 1 up to 0.6 m between estimated centres and 0 from
1.4 m (0.5 at 1.0 m, the crisp threshold); ``touching`` must be reported by a
sensor.
"""
