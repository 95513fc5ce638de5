"""Small logical formulas over fluents, printed in the paper's Lisp-like style.

Paper §4, "Formulating the initial situations and goals": the matching and
mismatching extensions D+ and D- of a candidate's description are formulas
over the unobserved properties of perceived objects, built with conjunction
(all of a candidate's properties match), disjunction ("at least one of the
partial candidates for a related object matches", and "some property
mismatches") and negation. A hypothesis is such a formula plus
``(anchor s = x)``.

A :class:`Fact` is one literal ``(mark pi2 = t)``; with several values,
``(odor pi3 = water acetone)``, it means "one of these". :func:`conj` and
:func:`disj` simplify while building (flattening, dropping ``true`` from a
conjunction, ``false`` from a disjunction). :func:`models` enumerates the
assignments that satisfy a formula (a hypothesis *as worlds*, which the
planner needs).

Why not :mod:`planning.formulas`: these are *world-level* formulas over
value sets, which :func:`models` enumerates; the planner's are *belief-level*
formulas with variables, quantifiers and the modalities ``nec``/``poss``,
evaluated on weighted worlds. ``belief`` may not import ``planning`` (DESIGN.md),
and neither language needs the other's features; both print in the paper's
syntax, and a hypothesis reaches the planner as worlds, never as a formula.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass
from typing import Union

from belief.errors import BeliefError
from belief.keys import Atom

__all__ = [
    "FALSE",
    "TRUE",
    "And",
    "Const",
    "Fact",
    "Formula",
    "Not",
    "Or",
    "atoms_of",
    "conj",
    "disj",
    "evaluate",
    "holds",
    "models",
    "neg",
]


@dataclass(frozen=True, slots=True)
class Fact:
    """``(name args... = v1 v2 ...)``: the fluent takes one of ``values``."""

    atom: Atom
    values: tuple[str, ...]

    def __post_init__(self) -> None:
        object.__setattr__(self, "atom", tuple(self.atom))
        vals = tuple(dict.fromkeys(self.values))
        if not vals or not self.atom:
            raise BeliefError(f"a fact needs an atom and at least one value, got {self!r}")
        object.__setattr__(self, "values", vals)

    def to_text(self) -> str:
        """``(mark pi2 = t)``."""
        return f"({' '.join(self.atom)} = {' '.join(self.values)})"

    def __str__(self) -> str:
        return self.to_text()


@dataclass(frozen=True, slots=True)
class Const:
    """``true`` or ``false``."""

    value: bool

    def to_text(self) -> str:
        """``true`` / ``false``."""
        return "true" if self.value else "false"

    def __str__(self) -> str:
        return self.to_text()


@dataclass(frozen=True, slots=True)
class Not:
    """``(not f)``."""

    part: Formula

    def to_text(self) -> str:
        """``(not ...)``."""
        return f"(not {self.part.to_text()})"

    def __str__(self) -> str:
        return self.to_text()


@dataclass(frozen=True, slots=True)
class And:
    """``(and f1 f2 ...)``."""

    parts: tuple[Formula, ...]

    def to_text(self) -> str:
        """``(and ...)``."""
        return "(and " + " ".join(p.to_text() for p in self.parts) + ")"

    def __str__(self) -> str:
        return self.to_text()


@dataclass(frozen=True, slots=True)
class Or:
    """``(or f1 f2 ...)``."""

    parts: tuple[Formula, ...]

    def to_text(self) -> str:
        """``(or ...)``."""
        return "(or " + " ".join(p.to_text() for p in self.parts) + ")"

    def __str__(self) -> str:
        return self.to_text()


Formula = Union[Fact, Const, Not, And, Or]  # noqa: UP007 (a runtime alias used in isinstance)

TRUE = Const(True)
FALSE = Const(False)


def conj(*parts: Formula) -> Formula:
    """The simplified conjunction of ``parts`` (``true`` when empty)."""
    out: list[Formula] = []
    for p in parts:
        if isinstance(p, Const):
            if not p.value:
                return FALSE
            continue
        for q in p.parts if isinstance(p, And) else (p,):
            if q not in out:
                out.append(q)
    if not out:
        return TRUE
    return out[0] if len(out) == 1 else And(tuple(out))


def disj(*parts: Formula) -> Formula:
    """The simplified disjunction of ``parts`` (``false`` when empty)."""
    out: list[Formula] = []
    for p in parts:
        if isinstance(p, Const):
            if p.value:
                return TRUE
            continue
        for q in p.parts if isinstance(p, Or) else (p,):
            if q not in out:
                out.append(q)
    if not out:
        return FALSE
    return out[0] if len(out) == 1 else Or(tuple(out))


def neg(f: Formula) -> Formula:
    """The simplified negation (constants flip, double negation cancels)."""
    if isinstance(f, Const):
        return Const(not f.value)
    if isinstance(f, Not):
        return f.part
    return Not(f)


def atoms_of(f: Formula) -> tuple[Atom, ...]:
    """The atoms a formula mentions, in first-seen order."""
    seen: dict[Atom, None] = {}

    def walk(g: Formula) -> None:
        if isinstance(g, Fact):
            seen.setdefault(g.atom, None)
        elif isinstance(g, Not):
            walk(g.part)
        elif isinstance(g, And | Or):
            for p in g.parts:
                walk(p)

    walk(f)
    return tuple(seen)


def evaluate(f: Formula, world: Mapping[Atom, str]) -> bool | None:
    """Three-valued truth of ``f`` in a (possibly partial) world; ``None``: undecided."""
    if isinstance(f, Fact):
        v = world.get(f.atom)
        return None if v is None else v in f.values
    if isinstance(f, Const):
        return f.value
    if isinstance(f, Not):
        r = evaluate(f.part, world)
        return None if r is None else not r
    rs = [evaluate(p, world) for p in f.parts]
    if isinstance(f, And):
        if any(r is False for r in rs):
            return False
        return True if all(r is True for r in rs) else None
    if any(r is True for r in rs):
        return True
    return False if all(r is False for r in rs) else None


def holds(f: Formula, world: Mapping[Atom, str]) -> bool:
    """Whether ``f`` is true in a complete world (an unassigned atom is an error)."""
    r = evaluate(f, world)
    if r is None:
        missing = [a for a in atoms_of(f) if a not in world]
        raise BeliefError(f"the world does not assign {missing} that {f} mentions")
    return r


def models(
    f: Formula,
    domains: Mapping[Atom, Sequence[str]],
    over: Sequence[Atom] | None = None,
) -> Iterator[dict[Atom, str]]:
    """Every assignment of ``over`` (default: the atoms of ``f``) that satisfies ``f``.

    Assignments are enumerated depth first in the order of ``over`` and of
    each domain, with pruning by three-valued evaluation, so the result is
    deterministic.
    """
    order = tuple(over) if over is not None else atoms_of(f)
    for a in order:
        if a not in domains:
            raise BeliefError(f"no domain for ({' '.join(a)})")
    world: dict[Atom, str] = {}

    def rec(i: int) -> Iterator[dict[Atom, str]]:
        r = evaluate(f, world)
        if r is False:
            return
        if i == len(order):
            if r is True:
                yield dict(world)
            return
        a = order[i]
        for v in domains[a]:
            world[a] = v
            yield from rec(i + 1)
        del world[a]

    yield from rec(0)
