"""Weighted worlds: hypotheses as plain data, and their ptl-problem rendering.

A *world* assigns a value to every hidden fluent of an anchoring situation,
in the paper's vocabulary: ``{("anchor", "g1"): "pi1", ("mark", "pi2"): "t",
("mark-visible-from", "pi2"): "r1_2"}``. A list of weighted worlds is the
same content as a ``ptl-problem``'s ``:hypotheses`` (paper §4, "Formulating
the initial situations and goals"), and is what the planner's compiled
belief state is made from. :func:`render_hypotheses` prints them in that
syntax, ``((weight fact ...) ...)``, with facts printed like
``(mark pi2 = t)``.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from types import MappingProxyType

from anchoring._markdown import markdown_table
from belief.keys import Atom

__all__ = ["WeightedWorld", "fact_text", "merge_worlds", "render_hypotheses", "worlds_table"]


def fact_text(atom: Atom, value: str) -> str:
    """One fact in the paper's syntax: ``(mark pi2 = t)``."""
    return f"({' '.join(atom)} = {value})"


def _weight_text(w: float) -> str:
    return f"{w:.6g}"


@dataclass(frozen=True, slots=True)
class WeightedWorld:
    """One world (a full assignment of the hidden fluents) with its weight.

    Attributes
    ----------
    weight : float
        A probability (weights of a hypothesis list sum to 1) or a
        possibility degree (the largest is 1).
    facts : mapping of atom to str
        The value of every fluent, in printing order.
    hypothesis : str
        The name of the hypothesis the world belongs to (``"h1"``); worlds of
        overlapping hypotheses list them joined by ``"+"``.
    """

    weight: float
    facts: Mapping[Atom, str] = field(default_factory=dict)
    hypothesis: str = ""

    def __post_init__(self) -> None:
        object.__setattr__(self, "facts", MappingProxyType(dict(self.facts)))
        object.__setattr__(self, "weight", float(self.weight))

    def value(self, atom: Atom) -> str:
        """The value of one fluent."""
        return self.facts[atom]

    def to_ptl(self) -> str:
        """``(0.25 (anchor g1 = pi1) (mark pi2 = t))``."""
        facts = " ".join(fact_text(a, v) for a, v in self.facts.items())
        return f"({_weight_text(self.weight)} {facts})"

    def __str__(self) -> str:
        return self.to_ptl()


def render_hypotheses(worlds: Iterable[WeightedWorld], indent: str = " ") -> str:
    """The ``:hypotheses`` list of a ptl-problem: ``((weight fact ...) ...)``.

    One world per line; the first line opens the outer list.
    """
    items = [w.to_ptl() for w in worlds]
    if not items:
        return "()"
    return "(" + ("\n" + indent).join(items) + ")"


def worlds_table(worlds: Iterable[WeightedWorld]) -> str:
    """A markdown table of worlds: one column per fluent, plus weight and hypothesis."""
    ws = list(worlds)
    atoms: dict[Atom, None] = {}
    for w in ws:
        for a in w.facts:
            atoms.setdefault(a, None)
    head = ["hypothesis", "weight", *(" ".join(a) for a in atoms)]
    rows = [
        [w.hypothesis or "-", _weight_text(w.weight), *(w.facts.get(a, "") for a in atoms)]
        for w in ws
    ]
    return markdown_table(head, rows)


def merge_worlds(worlds: Iterable[WeightedWorld]) -> list[WeightedWorld]:
    """Sum the weights of identical worlds (same facts), keeping first-seen order."""
    out: dict[tuple[tuple[Atom, str], ...], WeightedWorld] = {}
    for w in worlds:
        key = tuple(w.facts.items())
        old = out.get(key)
        if old is None:
            out[key] = w
        else:
            names = old.hypothesis.split("+")
            name = old.hypothesis if w.hypothesis in names else f"{old.hypothesis}+{w.hypothesis}"
            out[key] = WeightedWorld(old.weight + w.weight, old.facts, name)
    return list(out.values())
