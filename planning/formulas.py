"""Formulas of the ptl language: fluent literals, connectives, quantifiers and modalities.

Paper §4 ("Recovery Planning for Anchoring"). State variables are functional
fluents written ``(f arg ... = value)``; a predicate written without ``=``,
``(perceived-object ?y)``, stands for ``(perceived-object ?y = t)``. Formulas
combine literals with ``and``, ``or``, ``not``, term equality ``(= ?x ?y)``,
the quantifiers ``(exists (?x ...) F)`` and ``(forall (?x ...) F)``, and the
belief modalities ``(nec F)`` (F holds in the belief state: necessarily, or
with probability at least the confidence threshold) and ``(poss F)`` (F holds
in some situation of the belief state). A formula that is not under a
modality, where a belief-level formula is expected (a precondition or a goal),
reads as ``(nec F)``.

Terms are strings: a variable starts with ``?``, anything else is a constant.
All values are frozen dataclasses and print back in the paper's syntax.

:mod:`belief.formula` is the other formula language of the library, on
purpose: world-level formulas over value sets (the hypotheses' D+ and D-),
enumerated into worlds before they reach the planner (see its docstring).
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from dataclasses import dataclass

__all__ = [
    "And",
    "Const",
    "Eq",
    "Exists",
    "Forall",
    "Formula",
    "Literal",
    "Nec",
    "Not",
    "NumericTerm",
    "Or",
    "Poss",
    "free_variables",
    "has_modality",
    "is_var",
    "iter_literals",
    "literal_text",
    "substitute",
]


def is_var(term: str) -> bool:
    """True for a variable (``?x``)."""
    return term.startswith("?")


def _sub(term: str, binding: Mapping[str, str]) -> str:
    return binding.get(term, term) if is_var(term) else term


def literal_text(fluent: str, args: tuple[str, ...], value: str) -> str:
    """The paper's literal ``(f a b = v)`` (``(f = v)`` for a 0-ary fluent)."""
    head = " ".join((fluent, *args))
    return f"({head} = {value})"


@dataclass(frozen=True, slots=True)
class Literal:
    """``(fluent args... = value)``; ``value`` may be a variable."""

    fluent: str
    args: tuple[str, ...]
    value: str

    def __str__(self) -> str:
        return literal_text(self.fluent, self.args, self.value)


@dataclass(frozen=True, slots=True)
class Eq:
    """``(= a b)``: two terms denote the same constant."""

    left: str
    right: str

    def __str__(self) -> str:
        return f"(= {self.left} {self.right})"


@dataclass(frozen=True, slots=True)
class Const:
    """The constants ``true`` and ``false``."""

    value: bool

    def __str__(self) -> str:
        return "true" if self.value else "false"


@dataclass(frozen=True, slots=True)
class And:
    """Conjunction (``(and)`` is true)."""

    items: tuple[Formula, ...]

    def __str__(self) -> str:
        return "(and" + "".join(" " + str(x) for x in self.items) + ")"


@dataclass(frozen=True, slots=True)
class Or:
    """Disjunction (``(or)`` is false)."""

    items: tuple[Formula, ...]

    def __str__(self) -> str:
        return "(or" + "".join(" " + str(x) for x in self.items) + ")"


@dataclass(frozen=True, slots=True)
class Not:
    """Negation."""

    item: Formula

    def __str__(self) -> str:
        return f"(not {self.item})"


@dataclass(frozen=True, slots=True)
class Exists:
    """``(exists (?x ...) body)``; variables range over the problem's constants."""

    variables: tuple[str, ...]
    body: Formula

    def __str__(self) -> str:
        return f"(exists ({' '.join(self.variables)}) {self.body})"


@dataclass(frozen=True, slots=True)
class Forall:
    """``(forall (?x ...) body)``."""

    variables: tuple[str, ...]
    body: Formula

    def __str__(self) -> str:
        return f"(forall ({' '.join(self.variables)}) {self.body})"


@dataclass(frozen=True, slots=True)
class Nec:
    """``(nec F)``: F holds in the belief state (see :mod:`belief.worlds` for the measures)."""

    body: Formula

    def __str__(self) -> str:
        return f"(nec {self.body})"


@dataclass(frozen=True, slots=True)
class Poss:
    """``(poss F)``: F holds in some situation with non-zero weight."""

    body: Formula

    def __str__(self) -> str:
        return f"(poss {self.body})"


Formula = Literal | Eq | Const | And | Or | Not | Exists | Forall | Nec | Poss


@dataclass(frozen=True, slots=True)
class NumericTerm:
    """A cost: a number, or a numeric fluent such as ``(distance ?from ?to)``."""

    number: float | None = None
    fluent: str | None = None
    args: tuple[str, ...] = ()

    def __str__(self) -> str:
        if self.fluent is None:
            return f"{self.number:g}"
        return "(" + " ".join((self.fluent, *self.args)) + ")"


def substitute(f: Formula, binding: Mapping[str, str]) -> Formula:
    """Replace free variables by constants (bound variables are left alone)."""
    if isinstance(f, Literal):
        return Literal(f.fluent, tuple(_sub(a, binding) for a in f.args), _sub(f.value, binding))
    if isinstance(f, Eq):
        return Eq(_sub(f.left, binding), _sub(f.right, binding))
    if isinstance(f, Const):
        return f
    if isinstance(f, And):
        return And(tuple(substitute(x, binding) for x in f.items))
    if isinstance(f, Or):
        return Or(tuple(substitute(x, binding) for x in f.items))
    if isinstance(f, Not):
        return Not(substitute(f.item, binding))
    if isinstance(f, Exists | Forall):
        inner = {k: v for k, v in binding.items() if k not in f.variables}
        return type(f)(f.variables, substitute(f.body, inner))
    if isinstance(f, Nec):
        return Nec(substitute(f.body, binding))
    return Poss(substitute(f.body, binding))


def iter_literals(f: Formula) -> Iterator[Literal]:
    """Every literal in ``f``, in writing order."""
    if isinstance(f, Literal):
        yield f
    elif isinstance(f, And | Or):
        for x in f.items:
            yield from iter_literals(x)
    elif isinstance(f, Not):
        yield from iter_literals(f.item)
    elif isinstance(f, Exists | Forall | Nec | Poss):
        yield from iter_literals(f.body)


def free_variables(f: Formula) -> set[str]:
    """The free variables of ``f``."""
    if isinstance(f, Literal):
        return {t for t in (*f.args, f.value) if is_var(t)}
    if isinstance(f, Eq):
        return {t for t in (f.left, f.right) if is_var(t)}
    if isinstance(f, Const):
        return set()
    if isinstance(f, And | Or):
        out: set[str] = set()
        for x in f.items:
            out |= free_variables(x)
        return out
    if isinstance(f, Not):
        return free_variables(f.item)
    if isinstance(f, Exists | Forall):
        return free_variables(f.body) - set(f.variables)
    return free_variables(f.body)


def has_modality(f: Formula) -> bool:
    """True when ``nec`` or ``poss`` occurs in ``f``."""
    if isinstance(f, Nec | Poss):
        return True
    if isinstance(f, And | Or):
        return any(has_modality(x) for x in f.items)
    if isinstance(f, Not):
        return has_modality(f.item)
    if isinstance(f, Exists | Forall):
        return has_modality(f.body)
    return False
