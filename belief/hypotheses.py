"""The paper's hypothesis formulation, steps 1-3, for any anchoring situation.

Paper §4, "Formulating the initial situations and goals":

1. a combined description D of the requested object and its related objects,
   and for each relational candidate a description D_i of its perceived
   objects (unobserved properties print with every value: ``(mark pi2 = t f)``);
2. for each D_i the matching and mismatching extensions D+_i and D-_i: for
   every partially matching perceived object, its unobserved properties
   constrained to match (D+) or some of them not to (D-); several partial
   candidates for one related object combine with "at least one matches"
   (a disjunction of their D+) and "all mismatch" (a conjunction of their
   D-); the primary's and every related object's parts combine into
   D+_i = D+_i,0 ∧ (∧_k D+_i,k) and D-_i = D-_i,0 ∨ (∨_k D-_i,k);
3. the hypotheses H_i = D+_i ∧ (∧_{j≠i} D-_j) ∧ (anchor s = pi_i), the "no
   object matches" hypothesis ∧_j D-_j ∧ (anchor s = f) and, in the cautious
   mode, D+_i ∧ D+_j ∧ (anchor s = f) for every pair of candidates.

Hypotheses then subdivide into *worlds*: a viewpoint-dependent property (the
mark) that is present is visible from one of the given places, so
``(mark-visible-from pi2 = r1_2)`` etc. (and ``= f`` when there is no mark).
Case 1 (no candidate for the primary) gives the hypotheses ``(visible-from
s = pos)``, with ``pos = f`` for "nowhere around", and a related object with no
candidate gives the same for it, with the relation to each primary
candidate part of the hypothesis (``(near pi1 b1 = t)``).

The result, a :class:`HypothesisSet`, is plain data: formulas, fluents with
domains and priors, and weighted worlds that print as a ptl-problem's
``:hypotheses``.
"""

import itertools
from collections.abc import Iterator, Mapping, Sequence

import numpy as np

from anchoring.cases import Result
from anchoring.description import ObjectDescription, RelationConstraint
from anchoring.errors import DescriptionInsufficient
from anchoring.matching import MatchKind
from anchoring.relational import RelationalCandidate, SecondaryCandidates, Situation
from anchoring.vocabulary import BOOLEAN, DEFAULT_VOCABULARY, Vocabulary
from belief.errors import BeliefError, InconsistentEvidence
from belief.formula import FALSE, TRUE, Fact, Formula, conj, disj, models, neg
from belief.hypothesis_set import (
    NOWHERE,
    CandidateExtensions,
    Coupling,
    FluentSpec,
    GoalKind,
    Hypothesis,
    HypothesisKind,
    HypothesisSet,
    Viewpoints,
)
from belief.keys import Atom
from belief.weighted import WeightedWorld

__all__ = ["formulate", "iter_formulas"]


# --------------------------------------------------------------------------- building
class _Builder:
    def __init__(
        self,
        vocabulary: Vocabulary,
        viewpoints: Viewpoints | None,
        domains: Mapping[str, Sequence[str]],
        priors: Mapping[str, Mapping[str, float]],
        p_absent: float,
    ) -> None:
        self.vocab = vocabulary
        self.view = viewpoints
        self.domains_by_name = {k: tuple(v) for k, v in domains.items()}
        self.priors_by_name = priors
        self.p_absent = p_absent
        self.fluents: dict[Atom, FluentSpec] = {}
        self.couplings: dict[Atom, Coupling] = {}
        self.missing: dict[str, list[Atom]] = {}  # missing secondary -> relation atoms
        self.child_domains: dict[Atom, tuple[str, ...]] = {}

    # property domains and priors
    def domain(self, name: str, wanted: tuple[str, ...]) -> tuple[str, ...]:
        if name in self.domains_by_name:
            dom = self.domains_by_name[name]
        else:
            spec = self.vocab.properties.get(name)
            dom = spec.values if spec is not None and spec.values else (*wanted, "other")
        missing = [w for w in wanted if w not in dom]
        if missing:
            raise BeliefError(f"wanted values {missing} of {name!r} are not in its domain {dom}")
        return tuple(dom)

    def root(self, atom: Atom, values: tuple[str, ...], name: str) -> None:
        if atom in self.fluents:
            return
        given = self.priors_by_name.get(name)
        if given is None:
            prior = np.full(len(values), 1.0 / len(values))
        else:
            prior = np.array([float(given.get(v, 0.0)) for v in values])
            if prior.sum() <= 0:
                raise BeliefError(f"prior of {name!r} puts no mass on {values}")
            prior = prior / prior.sum()
        self.fluents[atom] = FluentSpec(atom, values, tuple(float(x) for x in prior))

    def property_parts(self, name: str, pid: str, wanted: tuple[str, ...]) -> tuple[Fact, Formula]:
        dom = self.domain(name, wanted)
        atom = (name, pid)
        self.root(atom, dom, name)
        spec = self.vocab.properties.get(name)
        if (
            self.view is not None
            and spec is not None
            and spec.viewpoint_dependent
            and tuple(dom) == BOOLEAN
        ):
            self.visibility_coupling((name, pid))
        rest = tuple(v for v in dom if v not in wanted)
        plus = Fact(atom, wanted)
        if not rest:
            return plus, FALSE
        closed = (spec is not None and spec.values is not None) or name in self.domains_by_name
        minus: Formula = Fact(atom, rest) if closed else neg(plus)
        return plus, minus

    def visibility_coupling(self, atom: Atom) -> None:
        """``(name-visible-from args)``: a present feature is seen from one of the places."""
        assert self.view is not None
        child = (f"{atom[0]}-{self.view.fluent_name}", *atom[1:])
        hv = self.view.hidden_values
        t = np.zeros((2, len(hv)))
        t[0, :-1] = 1.0 / (len(hv) - 1)  # present: one of the places / sides
        t[1, -1] = 1.0  # absent: visible from nowhere
        self.couplings[child] = Coupling(child, (atom,), t)
        self.child_domains[child] = hv

    def relation_parts(self, atom: Atom, wanted: tuple[str, ...]) -> tuple[Formula, Formula]:
        self.root(atom, BOOLEAN, atom[0])
        spec = self.vocab.relations.get(atom[0])
        if self.view is not None and spec is not None and spec.viewpoint_dependent:
            self.visibility_coupling(atom)
        rest = tuple(v for v in BOOLEAN if v not in wanted)
        return Fact(atom, wanted), (Fact(atom, rest) if rest else FALSE)

    # D_i, D+_i, D-_i of one (sub)candidate
    def node(
        self,
        cand: RelationalCandidate,
        desc: ObjectDescription,
        parent: str | None,
        relations: tuple[RelationConstraint, ...] = (),
    ) -> tuple[list[Formula], Formula, Formula]:
        pid = cand.percept.id
        described: list[Formula] = []
        plus: list[Formula] = []
        minus: list[Formula] = []
        if parent is not None:
            for rm, rc in zip(cand.relations, relations, strict=True):
                atom = _relation_atom(rc.name, parent, pid, rc.inverse)
                if rm.kind is MatchKind.PARTIAL:
                    p_, m_ = self.relation_parts(atom, rm.wanted)
                    plus.append(p_)
                    minus.append(m_)
                    described.append(Fact(atom, BOOLEAN))
                else:
                    described.append(Fact(atom, rm.wanted))
        for pm in cand.match.properties:
            if pm.kind is MatchKind.PARTIAL:
                p_, m_ = self.property_parts(pm.name, pid, pm.wanted)
                plus.append(p_)
                minus.append(m_)
                described.append(Fact((pm.name, pid), self.domain(pm.name, pm.wanted)))
            else:
                seen = tuple(v for v, q in (pm.observed or {}).items() if q > 0) or pm.wanted
                described.append(Fact((pm.name, pid), seen))
        sec_plus: list[Formula] = []
        sec_minus: list[Formula] = []
        for link, lst in zip(desc.secondaries, cand.secondaries, strict=True):
            d_k, p_k, m_k = self.secondary(lst, link.description, pid)
            described.extend(d_k)
            sec_plus.append(p_k)
            sec_minus.append(m_k)
        return described, conj(*plus, *sec_plus), disj(*minus, *sec_minus)

    def secondary(
        self, lst: SecondaryCandidates, desc: ObjectDescription, parent: str
    ) -> tuple[list[Formula], Formula, Formula]:
        if not lst.candidates:
            if self.view is None:
                raise BeliefError(
                    f"secondary {lst.symbol!r} of {parent!r} has no candidate: the visible-from "
                    "hypotheses need `viewpoints` (the places it might be seen from)"
                )
            plus: list[Formula] = []
            minus: list[Formula] = []
            described: list[Formula] = []
            for rc in lst.relations:
                atom = _relation_atom(rc.name, parent, lst.symbol, rc.inverse)
                p_, m_ = self.relation_parts(atom, rc.values)
                self.missing.setdefault(lst.symbol, []).append(atom)
                plus.append(p_)
                minus.append(m_)
                described.append(Fact(atom, BOOLEAN))
            return described, conj(*plus), disj(*minus)
        described = []
        pluses: list[Formula] = []
        minuses: list[Formula] = []
        for c in lst.candidates:
            d_j, p_j, m_j = self.node(c, desc, parent, lst.relations)
            described.extend(d_j)
            pluses.append(p_j)
            minuses.append(m_j)
        return described, disj(*pluses), conj(*minuses)

    def missing_couplings(self) -> None:
        assert self.view is not None or not self.missing
        for sym, rel_atoms in self.missing.items():
            assert self.view is not None
            child = ("visible-from", sym)
            places = self.view.places
            n = len(places) + 1
            # Not dense over the relation atoms (one per candidate): the object is
            # around when it is related (= t) to some candidate, absent with
            # p_absent otherwise (issue 12.5).
            t = np.zeros((2, n))
            t[0, :-1] = 1.0 / len(places)
            t[1, :-1] = (1.0 - self.p_absent) / len(places)
            t[1, -1] = self.p_absent
            self.couplings[child] = Coupling(child, tuple(rel_atoms), t, any_of=0)
            self.child_domains[child] = (*places, NOWHERE)


def _relation_atom(name: str, parent: str, child: str, inverse: bool) -> Atom:
    return (name, child, parent) if inverse else (name, parent, child)


def _text(parts: Sequence[Formula]) -> str:
    return "(and " + " ".join(p.to_text() for p in parts) + ")"


def _world_weights(
    formula: Formula,
    order: Sequence[Atom],
    domains: Mapping[Atom, tuple[str, ...]],
    roots: Mapping[Atom, FluentSpec],
    couplings: Sequence[Coupling],
) -> list[tuple[float, dict[Atom, str]]]:
    """The worlds of a hypothesis with their unnormalized weights.

    The formula constrains the roots and the anchor; the dependent fluents
    are expanded over the values their conditional allows (weight > 0).
    """
    children = {c.child for c in couplings}
    top = [a for a in order if a not in children]
    out = []
    for w in models(formula, domains, over=top):
        p = 1.0
        for a, spec in roots.items():
            p *= spec.prior[spec.values.index(w[a])]
        if p <= 0:
            continue
        options: list[list[tuple[str, float]]] = []
        for c in couplings:
            row = c.row(tuple(domains[a].index(w[a]) for a in c.parents))
            options.append(
                [(v, float(q)) for v, q in zip(domains[c.child], row, strict=True) if q > 0]
            )
        for combo in itertools.product(*options):
            full = dict(w)
            q = p
            for c, (v, pv) in zip(couplings, combo, strict=True):
                full[c.child] = v
                q *= pv
            out.append((q, {a: full[a] for a in order}))
    return out


def formulate(
    situation: Situation,
    vocabulary: Vocabulary = DEFAULT_VOCABULARY,
    *,
    viewpoints: Viewpoints | Sequence[str] | None = None,
    cautious: bool | None = None,
    domains: Mapping[str, Sequence[str]] | None = None,
    priors: Mapping[str, Mapping[str, float]] | None = None,
    p_none: float = 0.1,
    p_multiple: float = 0.5,
    p_absent: float = 0.5,
) -> HypothesisSet:
    """Formulate the initial situation of a recovery problem (paper §4, steps 1-3).

    Parameters
    ----------
    situation : Situation
        The classified anchoring situation (:func:`anchoring.find_situation`).
    vocabulary : Vocabulary
        The vocabulary the situation was found with (domains, which
        properties are viewpoint-dependent).
    viewpoints : Viewpoints or sequence of str, optional
        Places a mark or a missing object may be seen from; needed for the
        visible-from subdivision, case 1 and missing related objects.
    cautious : bool, optional
        Add the "two candidates match" hypotheses (default: the situation's
        own cautious flag).
    domains : mapping of str to sequence of str, optional
        Domains of open properties (``{"odor": ("ethanol", "water")}``);
        by default an open property's domain is its wanted values plus ``other``.
    priors : mapping of str to mapping of str to float, optional
        Priors of unobserved properties by name (default uniform).
    p_none : float
        Prior mass of the hypotheses with ``(anchor s = f)``.
    p_multiple : float
        In cautious mode, the part of ``p_none`` given to the two-match hypotheses.
    p_absent : float
        Prior that a missing object is nowhere around (case 1 and missing secondaries).

    Returns
    -------
    HypothesisSet

    Raises
    ------
    DescriptionInsufficient
        The situation is a conflict (case 5): no observation can help.
    BeliefError
        Case 1 or a missing secondary without viewpoints.
    """
    if situation.result is Result.CONFLICT:
        raise DescriptionInsufficient(
            f"{situation.outcome}: the description of {situation.symbol!r} is insufficient; "
            "no hypotheses can be formulated",
            situation,
        )
    if not 0.0 < p_none < 1.0 or not 0.0 <= p_multiple < 1.0 or not 0.0 < p_absent < 1.0:
        raise BeliefError("p_none and p_absent must be in (0, 1), p_multiple in [0, 1)")
    view = (
        viewpoints
        if viewpoints is None or isinstance(viewpoints, Viewpoints)
        else Viewpoints(tuple(viewpoints))
    )
    is_cautious = situation.cautious if cautious is None else cautious
    if not situation.candidates:
        return _case_one(situation, view, p_absent)
    b = _Builder(vocabulary, view, domains or {}, priors or {}, p_absent)
    exts = []
    for cand in situation.candidates:
        described, plus, minus = b.node(cand, situation.description, None)
        exts.append(CandidateExtensions(cand, conj(*described), plus, minus))
    b.missing_couplings()
    s = situation.symbol
    anchor_atom: Atom = ("anchor", s)
    anchor_vals = (*(e.anchor for e in exts), NOWHERE)
    # step 3: the hypotheses with their priors
    degrees = np.array([max(e.candidate.degree, 1e-12) for e in exts])
    raw: list[tuple[HypothesisKind, Formula, float, str, str]] = []
    for i, e in enumerate(exts):
        parts = [x.plus if j == i else x.minus for j, x in enumerate(exts)]
        parts.append(Fact(anchor_atom, (e.anchor,)))
        w = (1 - p_none) * degrees[i] / degrees.sum()
        raw.append((HypothesisKind.MATCH, conj(*parts), w, e.anchor, _text(parts)))
    pairs = list(itertools.combinations(range(len(exts)), 2)) if is_cautious else []
    share = p_multiple if pairs else 0.0
    parts = [*(x.minus for x in exts), Fact(anchor_atom, (NOWHERE,))]
    raw.append((HypothesisKind.NO_MATCH, conj(*parts), p_none * (1 - share), NOWHERE, _text(parts)))
    for i, j in pairs:
        parts = [exts[i].plus, exts[j].plus, Fact(anchor_atom, (NOWHERE,))]
        w = p_none * share / len(pairs)
        raw.append((HypothesisKind.TWO_MATCH, conj(*parts), w, NOWHERE, _text(parts)))
    fluents = [*b.fluents.values()]
    doms: dict[Atom, tuple[str, ...]] = {fs.atom: fs.values for fs in fluents}
    couplings = list(b.couplings.values())
    doms.update(b.child_domains)
    # printing order: each root followed by its dependent fluents, the anchor last
    order: list[Atom] = []
    for fs in fluents:
        order.append(fs.atom)
        order.extend(c.child for c in couplings if c.parents == (fs.atom,))
    order.extend(c.child for c in couplings if c.child not in order)
    order.append(anchor_atom)
    doms[anchor_atom] = anchor_vals
    all_specs = [
        *fluents,
        *(FluentSpec(c.child, doms[c.child], ()) for c in couplings),
        FluentSpec(anchor_atom, anchor_vals, ()),
    ]
    specs_in_order = tuple(next(x for x in all_specs if x.atom == a) for a in order)
    return _finish(
        s, situation.description, tuple(exts), raw, specs_in_order, couplings,
        {fs.atom: fs for fs in fluents}, doms, order, GoalKind.ANCHOR, view, is_cautious,
        p_none, p_multiple,
    )  # fmt: skip


def _finish(
    symbol: str,
    description: ObjectDescription,
    exts: tuple[CandidateExtensions, ...],
    raw: Sequence[tuple[HypothesisKind, Formula, float, str, str]],
    specs: tuple[FluentSpec, ...],
    couplings: Sequence[Coupling],
    roots: Mapping[Atom, FluentSpec],
    doms: Mapping[Atom, tuple[str, ...]],
    order: Sequence[Atom],
    goal: GoalKind,
    view: Viewpoints | None,
    cautious: bool,
    p_none: float,
    p_multiple: float,
) -> HypothesisSet:
    kept: list[tuple[HypothesisKind, Formula, float, str, list[tuple[float, dict[Atom, str]]]]]
    kept = []
    dropped = []
    for kind, f, w, anchor, text in raw:
        ws = _world_weights(f, order, doms, roots, couplings)
        if not ws or w <= 0:
            dropped.append(text)
            continue
        kept.append((kind, f, w, anchor, ws))
    if not kept:
        # every hypothesis is ruled out by what was observed: for a definite description,
        # several candidates whose observed properties all match it (the paper's case 5)
        full = tuple(e.candidate.percept.id for e in exts if e.plus == TRUE)
        raise InconsistentEvidence(
            f"no hypothesis for {symbol!r} is consistent with the observations"
            + (f": {', '.join(full)} all match its description" if len(full) > 1 else ""),
            tuple(f"{pid} matches {symbol}" for pid in full),
        )
    total = sum(k[2] for k in kept)
    hyps = []
    for n, (kind, f, w, anchor, ws) in enumerate(kept, 1):
        z = sum(p for p, _ in ws)
        name = f"h{n}"
        worlds = tuple(WeightedWorld(w / total * p / z, wd, name) for p, wd in ws)
        hyps.append(Hypothesis(name, kind, f, w / total, worlds, anchor))
    return HypothesisSet(
        symbol, description, exts, tuple(hyps), specs, tuple(couplings), tuple(roots),
        goal, tuple(dropped), view, cautious, p_none, p_multiple, dict(doms),
    )  # fmt: skip


def _case_one(situation: Situation, view: Viewpoints | None, p_absent: float) -> HypothesisSet:
    if view is None:
        raise BeliefError(
            f"case 1 for {situation.symbol!r}: the visible-from hypotheses need `viewpoints`"
        )
    atom: Atom = ("visible-from", situation.symbol)
    vals = (*view.places, NOWHERE)
    prior = tuple([(1 - p_absent) / len(view.places)] * len(view.places) + [p_absent])
    spec = FluentSpec(atom, vals, prior)
    raw = [
        (HypothesisKind.VISIBLE_FROM, Fact(atom, (v,)), p, v, Fact(atom, (v,)).to_text())
        for v, p in zip(vals, prior, strict=True)
    ]
    return _finish(
        situation.symbol, situation.description, (), raw, (spec,), (), {atom: spec},
        {atom: vals}, (atom,), GoalKind.VISIBLE_FROM, view, False, p_absent, 0.0,
    )  # fmt: skip


def iter_formulas(hset: HypothesisSet) -> Iterator[tuple[str, str]]:
    """``(name, formula text)`` of every hypothesis (handy in tests and notebooks)."""
    for h in hset.hypotheses:
        yield h.name, h.formula.to_text()
