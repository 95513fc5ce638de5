"""Relational anchoring candidates and the classification of a whole situation.

Paper §3, "Relational properties and ambiguity". The anchoring process first
considers every candidate percept for the primary object on its
non-relational properties; then, for each such candidate and each secondary
object, it collects the (possibly empty) list of percepts that match the
secondary's description *and* satisfy the relation to the primary candidate.
A relational anchoring candidate is the list ``(pi1 (pi2 ...) ...)``.

A candidate is *completely matching* when the table of cases gives "Ok" both
for the primary percept viewed as a single-element list (a full match: case 3)
and for each secondary list (with the secondary's own definiteness); it is
*partially matching* when some list gives "Fail" but none gives "Conflict";
and it is a *conflict* when some list gives "Conflict" (a definite secondary
with several full matches: "a more accurate description would be needed").
Nested relations recurse: each percept in a secondary list is itself a
relational candidate for the secondary symbol. The whole situation is then
classified by the table of cases on the numbers of complete and partial
relational candidates (conflicting candidates count as full ones, and make the
situation's result a conflict: observing cannot resolve them).

The paper's worked example ("g1 is a garbage can near a red ball with a
mark", a can and a ball seen, no mark) comes out as: primary case 3 (one full
match), the ball's list case 2 (one partial match), so the candidate is
partial and the situation is case 2, fail, observe.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Iterator, Sequence
from dataclasses import dataclass
from enum import Enum

from anchoring._markdown import markdown_table
from anchoring.cases import CaseOutcome, Result, case_of, classify
from anchoring.description import ObjectDescription, RelationConstraint
from anchoring.errors import DuplicatePerceptError, InvalidPerceptError
from anchoring.matching import (
    Match,
    MatchKind,
    RelationDegree,
    RelationMatch,
    match,
    match_relation,
    relation_degree,
)
from anchoring.percept import Percept
from anchoring.vocabulary import DEFAULT_VOCABULARY, Vocabulary

__all__ = [
    "CandidateKind",
    "Gate",
    "RelationalCandidate",
    "SecondaryCandidates",
    "Situation",
    "check_report",
    "find_situation",
    "merge_percepts",
]

Gate = Callable[[Percept], tuple[MatchKind, float]]
"""An extra test on primary candidates (Reacquire's position gate): the kind
(``NONE`` rejects, ``PARTIAL`` means it cannot be tested, ``FULL`` passes)
and a degree multiplied into the candidate's degree."""


class CandidateKind(Enum):
    """Classification of one relational anchoring candidate."""

    COMPLETE = "complete"
    PARTIAL = "partial"
    CONFLICT = "conflict"


@dataclass(frozen=True, slots=True)
class SecondaryCandidates:
    """The candidate list of one secondary object, for one parent percept."""

    symbol: str
    relations: tuple[RelationConstraint, ...]
    candidates: tuple[RelationalCandidate, ...]
    outcome: CaseOutcome

    def ids(self) -> tuple[str, ...]:
        """The percept ids of the list."""
        return tuple(c.percept.id for c in self.candidates)


@dataclass(frozen=True, slots=True)
class RelationalCandidate:
    """One percept as a candidate for a symbol, with its secondary lists.

    Attributes
    ----------
    symbol : str
        The symbol this percept is a candidate for.
    percept : Percept
        The candidate percept.
    match : Match
        The percept against the symbol's own (unary) properties.
    relations : tuple of RelationMatch
        For a secondary: its relations to the parent percept.
    secondaries : tuple of SecondaryCandidates
        One list per secondary object of the symbol's description.
    own : CaseOutcome
        The percept as a single-element list: case 3 (ok) when it fully
        matches (relations to the parent included), case 2 (fail) otherwise.
    kind : CandidateKind
        Complete, partial or conflict.
    degree : float
        The product of the match degree, the known relation degrees and the
        gate's degree (secondaries do not enter: they have their own lists).
    """

    symbol: str
    percept: Percept
    match: Match
    relations: tuple[RelationMatch, ...]
    secondaries: tuple[SecondaryCandidates, ...]
    own: CaseOutcome
    kind: CandidateKind
    degree: float

    def to_text(self) -> str:
        """The paper's list form, e.g. ``(pi1 (pi2))``; nested lists recurse."""
        if not self.secondaries:
            return self.percept.id
        parts = []
        for s in self.secondaries:
            parts.append("(" + " ".join(c.to_text() for c in s.candidates) + ")")
        return f"({self.percept.id} {' '.join(parts)})"

    def __str__(self) -> str:
        return self.to_text()

    def failures(self) -> Iterator[tuple[str, str | None, CaseOutcome]]:
        """Every failing part: ``(symbol, percept id or None, outcome)``.

        The percept's own partial match yields ``(symbol, id, own)``; a
        secondary list that does not give "Ok" yields ``(secondary, None,
        outcome)`` (case 1: search for it; case 2/4: observe its candidates),
        and the candidates in the lists are visited recursively.
        """
        if not self.own.ok:
            yield self.symbol, self.percept.id, self.own
        for s in self.secondaries:
            if not s.outcome.ok:
                yield s.symbol, None, s.outcome
            for c in s.candidates:
                yield from c.failures()

    def percepts(self) -> tuple[str, ...]:
        """Every percept id in the candidate, depth first."""
        out = [self.percept.id]
        for s in self.secondaries:
            for c in s.candidates:
                out.extend(c.percepts())
        return tuple(out)


def _explain(cand: RelationalCandidate) -> Iterator[str]:
    """Say, for a report, why each part of a candidate is not a complete match."""
    if not cand.own.ok:
        gaps = [f"does not show {name}" for name in cand.match.missing]
        gaps += [f"({r.name}) cannot be established" for r in cand.relations if r.degree is None]
        gaps = gaps or ["has no position to compare with the predicted one"]
        yield f"{cand.symbol}: percept {cand.percept.id} {', '.join(gaps)} (partial)"
    for s in cand.secondaries:
        if not s.outcome.ok:
            n = len(s.candidates)
            seen = f"{n} candidate{'s' if n != 1 else ''}" if n else "no candidate in view"
            rel = "/".join(r.name for r in s.relations)
            yield f"{s.symbol} ({rel} {cand.percept.id}): {seen}: {s.outcome}"
        for c in s.candidates:
            yield from _explain(c)


def check_report(percepts: Iterable[Percept]) -> list[Percept]:
    """One report's percepts as a list, checked: the library's one rule for duplicate ids.

    Percepts that share an id and come from different sensors (modalities) are
    one object seen by several sensors, merged by :func:`merge_percepts`. Two
    that share the id *and* the modality are two detections under one name:
    merging them would depend on their order (the later position wins), so
    they are refused, with :class:`~anchoring.errors.DuplicatePerceptError`
    naming every such pair. Anything that is not a :class:`Percept` is an
    :class:`~anchoring.errors.InvalidPerceptError`. (Ids themselves are
    checked by :class:`Percept`: no whitespace, parentheses or control
    characters.)
    """
    out = list(percepts)
    seen: set[tuple[str, str]] = set()
    twice: set[tuple[str, str]] = set()
    for p in out:
        if not isinstance(p, Percept):
            raise InvalidPerceptError(f"expected a Percept, got {type(p).__name__}: {p!r}")
        key = (p.id, p.modality)
        (twice if key in seen else seen).add(key)
    if twice:
        dup = tuple(sorted(twice))
        which = ", ".join(f"{pid} ({modality})" for pid, modality in dup)
        raise DuplicatePerceptError(
            f"two percepts under one id from one sensor in one report: {which}", dup
        )
    return out


def merge_percepts(percepts: Iterable[Percept]) -> list[Percept]:
    """Merge percepts that share an id (one object seen by several sensors, or in several looks).

    The percepts of one id are merged (:meth:`Percept.merged`) in the order of
    their time and then modality, so the merged percepts do not depend on the
    order of the list, except for two of one id, modality and time, which one
    report may not hold (:func:`check_report`, which the public entry points
    :func:`find_situation` and :class:`~anchoring.anchors.AnchorStore` apply
    first). The list keeps the ids' order of first appearance.
    """
    groups: dict[str, list[Percept]] = {}
    for p in percepts:
        if not isinstance(p, Percept):
            raise InvalidPerceptError(f"expected a Percept, got {type(p).__name__}: {p!r}")
        groups.setdefault(p.id, []).append(p)
    out = []
    for group in groups.values():
        group.sort(key=lambda p: (p.time, p.modality))
        merged = group[0]
        for p in group[1:]:
            merged = merged.merged(p)
        out.append(merged)
    return out


def _list_outcome(
    cands: Sequence[RelationalCandidate], desc: ObjectDescription, cautious: bool
) -> CaseOutcome:
    n_conf = sum(c.kind is CandidateKind.CONFLICT for c in cands)
    n_full = sum(c.kind is CandidateKind.COMPLETE for c in cands) + n_conf
    n_part = sum(c.kind is CandidateKind.PARTIAL for c in cands)
    if n_conf:
        out = classify(n_full, n_part, desc.definiteness, cautious=cautious)
        return CaseOutcome(case_of(n_full, n_part), Result.CONFLICT, out.action)
    return classify(n_full, n_part, desc.definiteness, cautious=cautious)


class _Search:
    def __init__(
        self,
        percepts: Sequence[Percept],
        vocabulary: Vocabulary,
        cautious: bool,
        relate: RelationDegree = relation_degree,
    ) -> None:
        self.percepts = percepts
        self.vocab = vocabulary
        self.cautious = cautious
        self.relate = relate

    def candidates(
        self,
        desc: ObjectDescription,
        exclude: frozenset[str],
        parent: Percept | None = None,
        relations: tuple[RelationConstraint, ...] = (),
        gate: Gate | None = None,
    ) -> list[RelationalCandidate]:
        own_desc = desc.own()
        out: list[RelationalCandidate] = []
        for p in self.percepts:
            if p.id in exclude:
                continue
            m = match(own_desc, p, self.vocab)
            if m.kind is MatchKind.NONE:
                continue
            degree = m.degree
            own_full = m.kind is MatchKind.FULL
            rms: tuple[RelationMatch, ...] = ()
            if parent is not None:
                rms = tuple(
                    match_relation(r, parent, p, self.vocab, relate=self.relate) for r in relations
                )
                if any(r.kind is MatchKind.NONE for r in rms):
                    continue
                own_full = own_full and all(r.kind is MatchKind.FULL for r in rms)
                for r in rms:
                    if r.degree is not None:
                        degree *= r.degree
            if gate is not None:
                gkind, gdeg = gate(p)
                if gkind is MatchKind.NONE:
                    continue
                own_full = own_full and gkind is MatchKind.FULL
                degree *= gdeg
            secs = []
            for link in desc.secondaries:
                sub = self.candidates(link.description, exclude | {p.id}, p, link.relations)
                secs.append(
                    SecondaryCandidates(
                        link.description.symbol,
                        link.relations,
                        tuple(sub),
                        _list_outcome(sub, link.description, self.cautious),
                    )
                )
            own = (
                classify(1, 0, desc.definiteness) if own_full else classify(0, 1, desc.definiteness)
            )
            if any(s.outcome.result is Result.CONFLICT for s in secs):
                kind = CandidateKind.CONFLICT
            elif own.ok and all(s.outcome.ok for s in secs):
                kind = CandidateKind.COMPLETE
            else:
                kind = CandidateKind.PARTIAL
            out.append(RelationalCandidate(desc.symbol, p, m, rms, tuple(secs), own, kind, degree))
        return out


@dataclass(frozen=True, slots=True)
class Situation:
    """An anchoring situation for one symbol, classified by the table of cases.

    Attributes
    ----------
    symbol : str
        The primary symbol to anchor.
    description : ObjectDescription
        Its (combined) description.
    candidates : tuple of RelationalCandidate
        Every relational candidate (percepts that do not match are left out).
    outcome : CaseOutcome
        The table applied to the counts of complete and partial candidates.
    primary : CaseOutcome
        The table applied to the primary's non-relational matches only.
    cautious : bool
        Whether case 4 was treated cautiously.
    """

    symbol: str
    description: ObjectDescription
    candidates: tuple[RelationalCandidate, ...]
    outcome: CaseOutcome
    primary: CaseOutcome
    cautious: bool = False

    @property
    def case(self) -> int:
        """The case number, 1-5."""
        return int(self.outcome.case)

    @property
    def result(self) -> Result:
        """Ok, fail or conflict."""
        return self.outcome.result

    @property
    def ok(self) -> bool:
        """True when a percept can be anchored without recovery."""
        return self.outcome.ok

    @property
    def complete(self) -> tuple[RelationalCandidate, ...]:
        """The completely matching candidates."""
        return tuple(c for c in self.candidates if c.kind is CandidateKind.COMPLETE)

    @property
    def partial(self) -> tuple[RelationalCandidate, ...]:
        """The partially matching candidates."""
        return tuple(c for c in self.candidates if c.kind is CandidateKind.PARTIAL)

    @property
    def conflicts(self) -> tuple[RelationalCandidate, ...]:
        """The candidates whose secondary lists conflict."""
        return tuple(c for c in self.candidates if c.kind is CandidateKind.CONFLICT)

    @property
    def selected(self) -> RelationalCandidate | None:
        """The candidate to anchor when the result is "Ok" (else ``None``).

        With several complete candidates (an indefinite description, case 5)
        the one with the highest degree is chosen, the first seen on ties.
        """
        if not self.ok or not self.complete:
            return None
        best = self.complete[0]
        for c in self.complete[1:]:
            if c.degree > best.degree:
                best = c
        return best

    def to_text(self) -> str:
        """The candidates in the paper's list form: ``((pi1 (pi2)) (pi3 (pi4)))``."""
        return "(" + " ".join(c.to_text() for c in self.candidates) + ")"

    def __str__(self) -> str:
        lines = [
            f"anchoring {self.symbol}: {self.description}",
            f"  primary candidates: {self.primary}",
            f"  situation: {self.outcome} "
            f"({len(self.complete)} complete, {len(self.partial)} partial, "
            f"{len(self.conflicts)} conflicting)",
        ]
        for c in self.candidates:
            lines.append(f"  {c.kind.value:9s} {c.to_text()}  degree {c.degree:.3g}")
            lines.extend(f"            {why}" for why in _explain(c))
        return "\n".join(lines)

    def _repr_markdown_(self) -> str:
        rows = [
            [f"`{c.to_text()}`", c.kind.value, f"{c.degree:.3g}", "; ".join(_explain(c)) or "-"]
            for c in self.candidates
        ]
        table = markdown_table(["candidate", "kind", "degree", "failing parts"], rows)
        return f"**{self.symbol}**: {self.outcome} (primary: {self.primary})\n\n{table}"


def find_situation(
    description: ObjectDescription,
    percepts: Iterable[Percept],
    vocabulary: Vocabulary = DEFAULT_VOCABULARY,
    *,
    cautious: bool = False,
    gate: Gate | None = None,
    relate: RelationDegree = relation_degree,
) -> Situation:
    """Collect the relational candidates of a description and classify the situation.

    Parameters
    ----------
    description : ObjectDescription
        The description of the symbol to anchor (its primary).
    percepts : iterable of Percept
        What the sensors currently report; percepts sharing an id are merged.
    vocabulary : Vocabulary
        Declares properties, relations and their matching rules.
    cautious : bool
        Treat case 4 with a definite description cautiously (observe the
        partial candidates) instead of taking the complete one.
    gate : Gate, optional
        An extra test on primary candidates (Reacquire's position gate).
    relate : RelationDegree
        The degree of a relation between two percepts (default
        :func:`~anchoring.matching.relation_degree`, from their positions or reports).

    Returns
    -------
    Situation
        The candidates, the situation's case, result and recovery action, and
        the primary's own case.

    Examples
    --------
    >>> from anchoring.syntax import parse_description
    >>> d = parse_description(
    ...     "(and (shape g1 = garbage-can) (near g1 b1 = t) (shape b1 = ball) (mark b1 = t))")
    >>> can = Percept("pi1", properties={"shape": "garbage-can"}, position=[0.0, 0.0])
    >>> ball = Percept("pi2", properties={"shape": "ball"}, position=[0.4, 0.0])
    >>> s = find_situation(d, [can, ball])
    >>> str(s.primary), str(s.outcome), s.to_text()
    ('case 3: ok, -', 'case 2: fail, observe', '((pi1 (pi2)))')
    """
    description.check(vocabulary)
    merged = merge_percepts(check_report(percepts))
    search = _Search(merged, vocabulary, cautious, relate)
    cands = search.candidates(description, frozenset(), gate=gate)
    own_desc = description.own()
    n_full = n_part = 0
    for p in merged:
        kind = match(own_desc, p, vocabulary).kind
        if kind is not MatchKind.NONE and gate is not None:
            gkind, _ = gate(p)
            if gkind is MatchKind.NONE:
                continue
            if gkind is MatchKind.PARTIAL:
                kind = MatchKind.PARTIAL
        n_full += kind is MatchKind.FULL
        n_part += kind is MatchKind.PARTIAL
    primary = classify(n_full, n_part, description.definiteness, cautious=cautious)
    return Situation(
        description.symbol,
        description,
        tuple(cands),
        _list_outcome(cands, description, cautious),
        primary,
        cautious,
    )
