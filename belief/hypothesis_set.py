"""The data of a formulated recovery situation: viewpoints, fluents, hypotheses.

Paper §4, "Formulating the initial situations and goals": the result of steps
1-3 for one symbol, as plain data: the candidates' D_i, D+_i, D-_i; the
hypotheses with their priors and their worlds; the hidden fluents with their
domains and priors; and the places from which a viewpoint-dependent property
or a missing object may be seen. :func:`belief.hypotheses.formulate` makes it.
"""

from __future__ import annotations

import itertools
from collections.abc import Mapping
from dataclasses import dataclass, field
from enum import Enum

import numpy as np

from anchoring._markdown import markdown_table
from anchoring.description import ObjectDescription
from anchoring.relational import RelationalCandidate
from belief.errors import BeliefError
from belief.formula import Formula
from belief.keys import Atom
from belief.weighted import WeightedWorld, merge_worlds, render_hypotheses, worlds_table

__all__ = [
    "NOWHERE",
    "CandidateExtensions",
    "Coupling",
    "FluentSpec",
    "GoalKind",
    "Hypothesis",
    "HypothesisKind",
    "HypothesisSet",
    "Viewpoints",
]

NOWHERE = "f"
"""The value of a visible-from fluent when the object (or mark) is not around."""


@dataclass(frozen=True, slots=True)
class Viewpoints:
    """Where a viewpoint-dependent property or a missing object might be seen from.

    Parameters
    ----------
    places : sequence of str
        Place names the robot can observe from (``r1_2``, ``r1_3``, ``r1_4``).
    sides : sequence of str, optional
        The sides a mark can face. Without them the hidden fluent is the
        paper's ``(mark-visible-from pi = place)`` itself; with them it is
        ``(mark-side pi = side)`` and ``visible`` says which place sees which
        side.
    visible : mapping of str to collection of str, optional
        ``place -> sides`` seen from it (required with ``sides``).
    """

    places: tuple[str, ...]
    sides: tuple[str, ...] | None = None
    visible: Mapping[str, frozenset[str]] | None = None

    def __post_init__(self) -> None:
        places = tuple(self.places)
        if not places or len(set(places)) != len(places) or NOWHERE in places:
            raise BeliefError(f"places must be distinct, non-empty and not {NOWHERE!r}: {places}")
        object.__setattr__(self, "places", places)
        if self.sides is not None:
            sides = tuple(self.sides)
            if not sides or NOWHERE in sides or len(set(sides)) != len(sides):
                raise BeliefError(f"sides must be distinct, non-empty and not 'f': {sides}")
            if self.visible is None:
                raise BeliefError("a side table needs `visible`: place -> sides seen from it")
            vis = {p: frozenset(self.visible.get(p, ())) for p in places}
            bad = {s for v in vis.values() for s in v} - set(sides)
            if bad:
                raise BeliefError(f"visible names unknown sides {sorted(bad)}")
            object.__setattr__(self, "sides", sides)
            object.__setattr__(self, "visible", vis)

    @property
    def hidden_values(self) -> tuple[str, ...]:
        """The domain of the hidden visibility fluent (places or sides, then ``f``)."""
        return (*(self.sides if self.sides is not None else self.places), NOWHERE)

    def sees(self, place: str, value: str) -> bool:
        """Whether, from ``place``, a mark whose hidden value is ``value`` is visible."""
        if value == NOWHERE:
            return False
        if self.sides is None or self.visible is None:
            return value == place
        return value in self.visible[place]

    @property
    def fluent_name(self) -> str:
        """``mark-visible-from`` (places) or ``mark-side`` (sides)."""
        return "visible-from" if self.sides is None else "side"


@dataclass(frozen=True, slots=True)
class FluentSpec:
    """A hidden fluent: its domain and (for a root) its prior."""

    atom: Atom
    values: tuple[str, ...]
    prior: tuple[float, ...]


@dataclass(frozen=True, slots=True)
class Coupling:
    """A dependent fluent's conditional ``P(child | parents)``.

    ``table`` has shape ``(*parent cardinalities, child cardinality)``; each
    row sums to 1.
    """

    child: Atom
    parents: tuple[Atom, ...]
    table: np.ndarray
    any_of: int | None = None
    """``None``: ``table`` is dense over the parents. An index ``v``: the child
    depends on its parents only through whether *some* parent has value index
    ``v``, and ``table`` has shape ``(2, child cardinality)`` (row 0: some parent
    has it, row 1: none has). A missing object related to every candidate has
    one parent per candidate, so with percepts piling up (fresh ids per look) a
    dense table over ``2**n`` parent values cannot exist (issue 12.5: numpy's
    64-dimension limit at 65 candidates, and ``2**20`` rows well before)."""

    def row(self, index: tuple[int, ...]) -> np.ndarray:
        """``P(child | parents = index)`` (value indices, in the order of ``parents``)."""
        if self.any_of is None:
            return np.asarray(self.table[index])
        return np.asarray(self.table[0 if self.any_of in index else 1])

    def dense(self) -> np.ndarray:
        """The table over every parent value (exponential in the parents of an ``any_of``)."""
        if self.any_of is None:
            return self.table
        n = len(self.parents)
        k = self.table.shape[1]
        out = np.empty((2,) * n + (k,))
        for idx in itertools.product(range(2), repeat=n):
            out[idx] = self.row(idx)
        return out


class HypothesisKind(Enum):
    """Which of the paper's hypotheses this is."""

    MATCH = "match"
    """H_i: candidate i matches, the others do not."""
    NO_MATCH = "no-match"
    """No candidate matches: (anchor s = f)."""
    TWO_MATCH = "two-match"
    """Cautious mode: two candidates match, so (anchor s = f)."""
    VISIBLE_FROM = "visible-from"
    """Case 1: the object is visible from some place (or nowhere, f)."""


class GoalKind(Enum):
    """The planning goal the paper gives for the situation."""

    ANCHOR = "anchor"
    """The action (anchor s x) has been done, with (nec (anchor s = x)) before."""
    VISIBLE_FROM = "visible-from"
    """(exists (?x) (nec (visible-from s = ?x)))."""


@dataclass(frozen=True, slots=True)
class CandidateExtensions:
    """Step 1-2 for one relational candidate: D_i, D+_i and D-_i."""

    candidate: RelationalCandidate
    described: Formula
    plus: Formula
    minus: Formula

    @property
    def anchor(self) -> str:
        """The primary percept of the candidate."""
        return self.candidate.percept.id


@dataclass(frozen=True, slots=True)
class Hypothesis:
    """One hypothesis of step 3, with its prior weight and its worlds."""

    name: str
    kind: HypothesisKind
    formula: Formula
    weight: float
    worlds: tuple[WeightedWorld, ...]
    anchor: str | None = None

    def __str__(self) -> str:
        return f"{self.name}: {self.formula.to_text()}"


@dataclass(frozen=True)
class HypothesisSet:
    """The initial situation of a recovery problem (paper §4), as plain data.

    Attributes
    ----------
    symbol : str
        The symbol to anchor.
    description : ObjectDescription
        The combined description D.
    candidates : tuple of CandidateExtensions
        D_i, D+_i, D-_i for each relational candidate.
    hypotheses : tuple of Hypothesis
        The consistent hypotheses, named h1, h2, ... in order.
    fluents : tuple of FluentSpec
        Every hidden fluent with its domain; the anchor fluent comes last.
    couplings : tuple of Coupling
        Dependent fluents (visible-from) and their conditionals.
    roots : tuple of atom
        The fluents the hypotheses' formulas constrain.
    goal : GoalKind
        What the planner must achieve.
    dropped : tuple of str
        Hypotheses that no world satisfies, with their formulas.
    viewpoints : Viewpoints or None
        Where marks and missing objects may be seen from.
    cautious : bool
        Whether the two-match hypotheses were added.
    """

    symbol: str
    description: ObjectDescription
    candidates: tuple[CandidateExtensions, ...]
    hypotheses: tuple[Hypothesis, ...]
    fluents: tuple[FluentSpec, ...]
    couplings: tuple[Coupling, ...]
    roots: tuple[Atom, ...]
    goal: GoalKind
    dropped: tuple[str, ...] = ()
    viewpoints: Viewpoints | None = None
    cautious: bool = False
    p_none: float = 0.1
    p_multiple: float = 0.5
    _domains: Mapping[Atom, tuple[str, ...]] = field(default_factory=dict, repr=False)

    @property
    def anchor_atom(self) -> Atom:
        """``("anchor", symbol)`` (or ``("visible-from", symbol)`` in case 1)."""
        return self.fluents[-1].atom

    def domain(self, atom: Atom) -> tuple[str, ...]:
        """The values of a fluent."""
        return self._domains[atom]

    def worlds(self) -> list[WeightedWorld]:
        """All worlds of all hypotheses, identical worlds merged, weights summing to 1."""
        return merge_worlds(w for h in self.hypotheses for w in h.worlds)

    def to_ptl(self) -> str:
        """The worlds as a ptl-problem ``:hypotheses`` list."""
        return render_hypotheses(self.worlds())

    def text(self) -> str:
        """The paper's printout: D, D_i, D+_i, D-_i and the hypotheses."""
        lines = [f"D = {self.description.to_text()}"]
        for i, c in enumerate(self.candidates, 1):
            lines.append(f"c{i} = {c.candidate.to_text()}")
            lines.append(f"  D{i}  = {c.described.to_text()}")
            lines.append(f"  D+{i} = {c.plus.to_text()}")
            lines.append(f"  D-{i} = {c.minus.to_text()}")
        for h in self.hypotheses:
            lines.append(f"{h.name}: {h.formula.to_text()}   [{h.kind.value}, p={h.weight:.4g}]")
            for w in h.worlds:
                lines.append(f"    {w.to_ptl()}")
        for d in self.dropped:
            lines.append(f"(inconsistent, dropped) {d}")
        return "\n".join(lines)

    def __str__(self) -> str:
        return self.text()

    def _repr_markdown_(self) -> str:
        table = markdown_table(
            ["hypothesis", "kind", "prior", "formula"],
            [[h.name, h.kind.value, f"{h.weight:.4g}", f"`{h.formula}`"] for h in self.hypotheses],
        )
        return f"**{self.symbol}**: `{self.description.to_text()}`\n\n{table}\n\n" + worlds_table(
            self.worlds()
        )
