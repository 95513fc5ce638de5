"""Symbolic descriptions of objects: definite or indefinite, with properties and relations.

Paper §2 ("Definite and indefinite descriptions") and §3 ("Relational
properties and ambiguity"). A description denotes the *primary* object, the
one a symbol such as ``g1`` stands for; it constrains unary properties of the
primary (``(shape g1 = garbage-can)``) and relates it to *secondary* objects
(``(near g1 b1 = t)``), which are described in turn and may have secondaries
of their own, to any depth ("the red ball near the blue box touching the
green can").

The model is a tree of frozen :class:`ObjectDescription` values rooted at the
primary. Two ways build one: :func:`anchoring.syntax.parse_description` reads
the paper's syntax, and the builder functions :func:`the` and :func:`a` write
it in Python::

    d = the("g1").has("shape", "garbage-can").related(
        "near", a("b1").has("shape", "ball").has("mark", "t"))

Both print back in the paper's syntax (``str(d)``), and parsing the printed
text gives an equal description. A value list such as ``(mark pi2 = t f)``
means "any of these values" (with every value of the domain: unknown).
Definiteness is written ``(the s)`` / ``(a s)``; a symbol with no marker is
definite, so the paper's own descriptions parse unchanged.

Descriptions form a tree: every symbol but the primary is reached from the
primary through exactly one parent (possibly by several relations, "near and
left of"). A symbol related to two parents, or a cycle, is rejected with a
clear error; the paper's framework does not define anchoring for those.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass, replace
from enum import Enum

from anchoring._markdown import markdown_table
from anchoring.errors import ContradictoryDescriptionError, DescriptionError
from anchoring.sexpr import is_atom
from anchoring.vocabulary import BOOLEAN, DEFAULT_VOCABULARY, Vocabulary

__all__ = [
    "Definiteness",
    "Description",
    "ObjectDescription",
    "PropertyConstraint",
    "RelatedObject",
    "RelationConstraint",
    "a",
    "the",
]


class Definiteness(Enum):
    """Whether a description denotes a unique object ("the cup") or any ("a cup")."""

    DEFINITE = "the"
    INDEFINITE = "a"


def _values(values: tuple[str, ...], what: str) -> tuple[str, ...]:
    out = tuple(dict.fromkeys(values))
    if not out:
        raise DescriptionError(f"{what}: at least one value is required")
    for v in out:
        if not isinstance(v, str) or not v:
            raise DescriptionError(f"{what}: value {v!r} is not a non-empty string")
    return out


@dataclass(frozen=True, slots=True)
class PropertyConstraint:
    """``(name symbol = v1 v2 ...)``: the property takes one of ``values``."""

    name: str
    values: tuple[str, ...]

    def __post_init__(self) -> None:
        object.__setattr__(self, "values", _values(self.values, f"property {self.name!r}"))

    def literal(self, symbol: str) -> str:
        """The paper's literal for this constraint on ``symbol``."""
        return f"({self.name} {symbol} = {' '.join(self.values)})"


@dataclass(frozen=True, slots=True)
class RelationConstraint:
    """``(name parent child = t)`` (or ``(name child parent = t)`` when ``inverse``)."""

    name: str
    values: tuple[str, ...] = ("t",)
    inverse: bool = False

    def __post_init__(self) -> None:
        vals = _values(self.values, f"relation {self.name!r}")
        bad = [v for v in vals if v not in BOOLEAN]
        if bad:
            raise DescriptionError(
                f"relation {self.name!r}: values must be t or f, got {' '.join(bad)}"
            )
        object.__setattr__(self, "values", tuple(v for v in BOOLEAN if v in vals))

    def literal(self, parent: str, child: str) -> str:
        """The paper's literal for this relation between ``parent`` and ``child``."""
        a_, b_ = (child, parent) if self.inverse else (parent, child)
        return f"({self.name} {a_} {b_} = {' '.join(self.values)})"


@dataclass(frozen=True, slots=True)
class RelatedObject:
    """A secondary object and the relations that link it to its parent."""

    relations: tuple[RelationConstraint, ...]
    description: ObjectDescription

    def __post_init__(self) -> None:
        if not self.relations:
            raise DescriptionError(
                f"secondary object {self.description.symbol!r} needs at least one relation"
            )


@dataclass(frozen=True, slots=True)
class ObjectDescription:
    """The description of one object, and through its secondaries of related ones.

    Attributes
    ----------
    symbol : str
        The symbol that denotes the object (``"g1"``).
    definiteness : Definiteness
        "the" (unique) or "a" (any).
    properties : tuple of PropertyConstraint
        Constraints on the object's own unary properties, in writing order.
    secondaries : tuple of RelatedObject
        Related (secondary) objects, in writing order.
    """

    symbol: str
    definiteness: Definiteness = Definiteness.DEFINITE
    properties: tuple[PropertyConstraint, ...] = ()
    secondaries: tuple[RelatedObject, ...] = ()

    def __post_init__(self) -> None:
        if not is_atom(self.symbol):
            raise DescriptionError(f"symbol {self.symbol!r} is not a valid atom")
        names = [p.name for p in self.properties]
        dup = {n for n in names if names.count(n) > 1}
        if dup:
            raise ContradictoryDescriptionError(
                f"symbol {self.symbol!r} constrains {sorted(dup)} more than once; "
                "merge them with has()"
            )
        seen = {self.symbol}
        todo = [link.description for link in self.secondaries]
        while todo:  # iterative (see iter_objects), and quick: built bottom up, this is O(n^2)
            obj = todo.pop()
            if obj.symbol in seen:
                raise DescriptionError(
                    f"symbol {obj.symbol!r} appears twice in the description of "
                    f"{self.symbol!r}; descriptions must be trees rooted at the primary"
                )
            seen.add(obj.symbol)
            for link in obj.secondaries:
                todo.append(link.description)

    # ------------------------------------------------------------------ queries
    @property
    def definite(self) -> bool:
        """True for "the ..." descriptions."""
        return self.definiteness is Definiteness.DEFINITE

    def iter_objects(self) -> Iterator[ObjectDescription]:
        """This object and every secondary, depth first, in writing order.

        Iterative, like :meth:`literals`, equality and hashing: a chain of
        secondaries may be thousands of objects deep.
        """
        todo = [self]
        while todo:
            o = todo.pop()
            yield o
            todo.extend(link.description for link in reversed(o.secondaries))

    def _flat(self) -> tuple[object, ...]:
        """The tree in pre-order (equal descriptions give equal tuples)."""
        return tuple(
            (o.symbol, o.definiteness, o.properties, tuple(x.relations for x in o.secondaries))
            for o in self.iter_objects()
        )

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, ObjectDescription):
            return NotImplemented
        return self is other or self._flat() == other._flat()

    def __hash__(self) -> int:
        return hash(self._flat())

    def symbols(self) -> tuple[str, ...]:
        """Every symbol of the description, the primary first."""
        return tuple(o.symbol for o in self.iter_objects())

    def find(self, symbol: str) -> ObjectDescription:
        """The (sub)description of ``symbol``."""
        for o in self.iter_objects():
            if o.symbol == symbol:
                return o
        raise KeyError(f"symbol {symbol!r} is not in the description of {self.symbol!r}")

    def property(self, name: str) -> PropertyConstraint | None:
        """The constraint on the object's own property ``name``, if any."""
        for p in self.properties:
            if p.name == name:
                return p
        return None

    def own(self) -> ObjectDescription:
        """This object's description without its secondaries (the non-relational part)."""
        return replace(self, secondaries=())

    # ----------------------------------------------------------------- builders
    def has(self, name: str, *values: str) -> ObjectDescription:
        """Add (or narrow) the constraint ``(name symbol = values...)``.

        Constraining a property twice keeps the values common to both; none in
        common raises :class:`ContradictoryDescriptionError`.
        """
        if not values:
            raise DescriptionError(f"has({name!r}): give at least one value")
        new = PropertyConstraint(name, tuple(values))
        props = list(self.properties)
        for i, p in enumerate(props):
            if p.name == name:
                both = tuple(v for v in p.values if v in new.values)
                if not both:
                    raise ContradictoryDescriptionError(
                        f"symbol {self.symbol!r}: property {name!r} is both "
                        f"{' '.join(p.values)} and {' '.join(new.values)}"
                    )
                props[i] = PropertyConstraint(name, both)
                return replace(self, properties=tuple(props))
        return replace(self, properties=(*props, new))

    def related(
        self,
        name: str,
        other: ObjectDescription,
        *values: str,
        inverse: bool = False,
    ) -> ObjectDescription:
        """Relate this object to a secondary one: ``(name self other = values)``.

        Parameters
        ----------
        name : str
            The relation (``"near"``).
        other : ObjectDescription
            The secondary object's description (with its own secondaries).
        *values : str
            ``"t"`` (default) or ``"f"`` or both.
        inverse : bool
            Write the relation as ``(name other self = ...)``.
        """
        rel = RelationConstraint(name, tuple(values) or ("t",), inverse)
        links = list(self.secondaries)
        for i, link in enumerate(links):
            if link.description.symbol == other.symbol:
                if link.description != other:
                    raise ContradictoryDescriptionError(
                        f"symbol {other.symbol!r} is related to {self.symbol!r} twice with "
                        "different descriptions"
                    )
                for r in link.relations:
                    if r.name == name and r.inverse == inverse:
                        raise ContradictoryDescriptionError(
                            f"relation ({name} {self.symbol} {other.symbol}) is given twice"
                        )
                links[i] = RelatedObject((*link.relations, rel), other)
                return replace(self, secondaries=tuple(links))
        return replace(self, secondaries=(*links, RelatedObject((rel,), other)))

    def with_definiteness(self, definiteness: Definiteness) -> ObjectDescription:
        """The same description, definite or indefinite."""
        return replace(self, definiteness=definiteness)

    # ---------------------------------------------------------------- printing
    def literals(self) -> Iterator[str]:
        """The paper's literals, in canonical order (see :meth:`to_text`)."""
        todo: list[ObjectDescription | str] = [self]
        while todo:
            x = todo.pop()
            if isinstance(x, str):
                yield x
                continue
            if not x.definite:
                yield f"(a {x.symbol})"
            elif not x.properties:  # declare it: a symbol named only in relations is an error
                yield f"(the {x.symbol})"
            for p in x.properties:
                yield p.literal(x.symbol)
            for link in reversed(x.secondaries):
                child = link.description
                todo.append(child)
                todo.extend(r.literal(x.symbol, child.symbol) for r in reversed(link.relations))

    def to_text(self) -> str:
        """The description in the paper's syntax: ``(and lit ...)``.

        Each object's properties come first, then, for each secondary, the
        relation literals followed by the secondary's own description; the
        paper's example prints exactly as the paper writes it.
        """
        return "(and " + " ".join(self.literals()) + ")"

    def __str__(self) -> str:
        return self.to_text()

    def check(self, vocabulary: Vocabulary = DEFAULT_VOCABULARY) -> ObjectDescription:
        """Check every name and value against ``vocabulary``; return ``self``.

        Raises
        ------
        UnknownPropertyError, InvalidValueError
            Naming the symbol and the property.
        """
        for obj in self.iter_objects():
            for p in obj.properties:
                spec = vocabulary.property(p.name, f"of symbol {obj.symbol!r}")
                for v in p.values:
                    spec.check_value(v, f"of symbol {obj.symbol!r}")
            for link in obj.secondaries:
                for r in link.relations:
                    vocabulary.relation(
                        r.name, f"between {obj.symbol!r} and {link.description.symbol!r}"
                    )
        return self

    def _repr_markdown_(self) -> str:
        rows: list[list[str]] = []

        def walk(o: ObjectDescription, role: str) -> None:
            cons = [p.literal(o.symbol) for p in o.properties]
            for link in o.secondaries:
                cons += [r.literal(o.symbol, link.description.symbol) for r in link.relations]
            rows.append([o.symbol, role, o.definiteness.value, " ".join(cons) or "-"])
            for link in o.secondaries:
                walk(link.description, f"secondary of {o.symbol}")

        walk(self, "primary")
        table = markdown_table(["symbol", "role", "article", "constraints"], rows)
        return f"`{self.to_text()}`\n\n{table}"


Description = ObjectDescription
"""A description is the :class:`ObjectDescription` of its primary object."""


def the(symbol: str, **properties: str | tuple[str, ...]) -> ObjectDescription:
    """Start a definite description: ``the("g1", shape="garbage-can")``.

    Keyword arguments give properties whose names are Python identifiers; use
    :meth:`ObjectDescription.has` for others (``"mark-visible-from"``).
    """
    return _build(symbol, Definiteness.DEFINITE, properties)


def a(symbol: str, **properties: str | tuple[str, ...]) -> ObjectDescription:
    """Start an indefinite description: ``a("b1", shape="ball")``."""
    return _build(symbol, Definiteness.INDEFINITE, properties)


def _build(
    symbol: str, definiteness: Definiteness, properties: dict[str, str | tuple[str, ...]]
) -> ObjectDescription:
    d = ObjectDescription(symbol, definiteness)
    for name, value in properties.items():
        vals = (value,) if isinstance(value, str) else tuple(value)
        d = d.has(name, *vals)
    return d
