"""Build the gtsam belief of a formulated situation (paper §4 -> factor graph).

:func:`belief_from_hypotheses` turns one or more
:class:`~belief.hypotheses.HypothesisSet` values (one per symbol anchored at
the same time) into an :class:`~belief.discrete.AnchorBelief`:

* ``(anchor s)`` over the candidates and ``f``, the latent root fluents (the
  unobserved properties and unknown relations the hypotheses constrain) and
  the dependent fluents (``mark-visible-from``, a missing object's
  ``visible-from``);
* each root fluent's prior and each dependent fluent's conditional
  ``P(child | parents)``, once even when several symbols share the fluent;
* structure factors so that the belief's worlds are exactly the hypotheses'
  worlds with their weights. In the *decomposed* layout (incautious
  hypotheses whose candidates constrain disjoint fluents) each candidate i
  contributes an indicator factor on ``(anchor s, L_i)``: D+_i must hold
  when ``anchor s = pi_i`` and D-_i otherwise; ``(anchor s)`` gets the
  hypotheses' priors divided by the prior probability of their formulas
  (so that ``P(anchor s)`` is exactly the hypotheses' prior). Otherwise
  (cautious mode, shared fluents) one *joint* factor over ``(anchor s)`` and
  every root holds ``sum_h w_h [h] / P_prior(h)``;
* mutual exclusion between the symbols.
"""

from __future__ import annotations

import itertools
from collections.abc import Mapping, Sequence

import numpy as np

from anchoring.vocabulary import BOOLEAN
from belief.discrete import AnchorBelief
from belief.errors import BeliefError, BeliefTooLarge
from belief.formula import atoms_of, holds, models
from belief.hypothesis_set import Coupling, GoalKind, HypothesisKind, HypothesisSet
from belief.keys import Atom, KeyRegistry
from belief.relational_percepts import percepts_of
from belief.sensor_models import ObservationModel, mark_detector

__all__ = [
    "anchor_weights",
    "belief_from_hypotheses",
    "chain_values",
    "hypothesis_probabilities",
    "rank_hypotheses",
    "structure_layout",
    "view_evidence",
]

_MAX_JOINT = 1 << 20
_MAX_DENSE_PARENTS = 8
"""An ``any_of`` coupling with more parents is entered as a chain (:func:`_any_chain`);
up to this many, as the dense table it always was (the same factor as before)."""


def structure_layout(hset: HypothesisSet) -> str:
    """``"decomposed"`` when the per-candidate factors are exact, else ``"joint"``."""
    if hset.goal is GoalKind.VISIBLE_FROM:
        return "joint"
    if any(h.kind is HypothesisKind.TWO_MATCH for h in hset.hypotheses):
        return "joint"
    seen: set[Atom] = set()
    for c in hset.candidates:
        mine = set(atoms_of(c.plus)) | set(atoms_of(c.minus))
        if mine & seen:
            return "joint"
        seen |= mine
    return "decomposed"


def belief_from_hypotheses(
    hsets: HypothesisSet | Sequence[HypothesisSet],
    *,
    layout: str = "auto",
    exclusion: bool = True,
    registry: KeyRegistry | None = None,
) -> AnchorBelief:
    """The gtsam belief whose worlds are the hypotheses' worlds.

    Parameters
    ----------
    hsets : HypothesisSet or sequence of them
        One per symbol anchored at the same time. A fluent that several
        sets share (a ball related to two cans) gets its prior and its
        conditional once.
    layout : {"auto", "decomposed", "joint"}
        Structure factors (see the module docstring); ``"auto"`` picks
        decomposed when it is exact.
    exclusion : bool
        Add mutual exclusion between the symbols.
    registry : KeyRegistry, optional
        A registry to allocate the keys in.
    """
    sets = [hsets] if isinstance(hsets, HypothesisSet) else list(hsets)
    belief = AnchorBelief(registry)
    done: set[Atom] = set()
    for h in sets:
        _add(belief, h, layout, done)
    if exclusion:
        belief.exclude_all()
    return belief


def _add(belief: AnchorBelief, h: HypothesisSet, layout: str, done: set[Atom]) -> None:
    for f in h.fluents:
        belief.declare(f.atom, f.values)
    for f in h.fluents:
        if f.atom in h.roots and f.atom not in done:
            belief.add_factor([f.atom], f.prior, f"prior of ({' '.join(f.atom)})", kind="prior")
            done.add(f.atom)
    for c in h.couplings:
        if c.child not in done:
            if c.any_of is not None and len(c.parents) > _MAX_DENSE_PARENTS:
                _any_chain(belief, c)
            else:
                belief.add_factor([*c.parents, c.child], c.dense(),
                                  f"P({' '.join(c.child)} | parents)", kind="coupling")  # fmt: skip
            done.add(c.child)
    if h.goal is GoalKind.VISIBLE_FROM:
        return
    anchor = h.anchor_atom
    belief.declare_symbol(h.symbol, h.domain(anchor)[:-1])
    chosen = structure_layout(h) if layout == "auto" else layout
    if chosen == "decomposed":
        _decomposed(belief, h)
    elif chosen == "joint":
        _joint(belief, h)
    else:
        raise BeliefError(f"layout must be 'auto', 'decomposed' or 'joint', not {layout!r}")


def _any_chain(belief: AnchorBelief, c: Coupling) -> None:
    """An ``any_of`` coupling as a chain of binary "some parent so far" fluents.

    ``a_1 = x_1``, ``a_k = a_(k-1) or x_k``, ``P(child | a_n)``: exact, and
    every factor has at most three axes, where the dense table over ``n``
    parents has ``2**n`` rows (issue 12.5).
    """
    assert c.any_of is not None
    v = c.any_of
    name = " ".join(c.child)
    prev, hit = c.parents[0], v  # hit: the value index of prev meaning "some parent has v"
    for k, x in enumerate(c.parents[1:], 2):
        aux = _chain_atom(c, k)
        belief.declare(aux, BOOLEAN)
        t = np.zeros((2, 2, 2))
        for i, j in itertools.product(range(2), repeat=2):
            t[i, j, 0 if (i == hit or j == v) else 1] = 1.0
        belief.add_factor([prev, x, aux], t, f"some parent of ({name}) among the first {k}",
                          kind="coupling")  # fmt: skip
        prev, hit = aux, 0
    rows = np.empty_like(c.table)
    rows[hit], rows[1 - hit] = c.table[0], c.table[1]
    belief.add_factor([prev, c.child], rows, f"P({name} | some parent)", kind="coupling")


def _chain_atom(c: Coupling, k: int) -> Atom:
    """The chain fluent "some of the first ``k`` parents of ``c`` has the ``any_of`` value"."""
    return (f"{c.child[0]}-any", *c.child[1:], str(k))


def chain_values(
    belief: AnchorBelief, hset: HypothesisSet, world: Mapping[Atom, str]
) -> dict[Atom, str]:
    """The values of ``belief``'s chain fluents (:func:`_any_chain`) in a world of ``hset``.

    A world of the hypotheses assigns every fluent of ``hset`` but not these
    auxiliary ones. They are functions of the parents (``t`` when one of the
    first ``k`` parents has the coupling's ``any_of`` value), so the chain's
    factors are 1 at these values and 0 at any other: evaluating the graph at
    the world completed with them is the sum over them.
    """
    out: dict[Atom, str] = {}
    for c in hset.couplings:
        if c.any_of is None or _chain_atom(c, 2) not in belief.registry:
            continue
        some = False
        for k, x in enumerate(c.parents, 1):
            some = some or hset.domain(x).index(world[x]) == c.any_of
            if k >= 2:
                out[_chain_atom(c, k)] = BOOLEAN[0] if some else BOOLEAN[1]
    return out


def _prior_of(h: HypothesisSet, atoms: Sequence[Atom], w: Mapping[Atom, str]) -> float:
    p = 1.0
    for a in atoms:
        spec = next(f for f in h.fluents if f.atom == a)
        p *= spec.prior[spec.values.index(w[a])]
    return p


def _joint(belief: AnchorBelief, h: HypothesisSet) -> None:
    """One factor on (anchor s, roots): sum over hypotheses of w_h [h] / P_prior(h)."""
    atoms = [h.anchor_atom, *h.roots]
    shape = [len(h.domain(a)) for a in atoms]
    if int(np.prod(shape, dtype=np.float64)) > _MAX_JOINT:
        raise BeliefTooLarge(
            f"the joint structure factor of {h.symbol!r} would have {np.prod(shape):.0f} "
            "entries; use incautious hypotheses over disjoint fluents (decomposed layout)"
        )
    doms = {a: h.domain(a) for a in atoms}
    t = np.zeros(shape)
    for hyp in h.hypotheses:
        sat = list(models(hyp.formula, doms, over=atoms))
        z = sum(_prior_of(h, h.roots, w) for w in sat)
        for w in sat:
            t[tuple(doms[a].index(w[a]) for a in atoms)] += hyp.weight / z
    belief.add_factor(atoms, t, f"hypotheses of {h.symbol} (joint)", kind="structure")


def _decomposed(belief: AnchorBelief, h: HypothesisSet) -> None:
    """Per candidate i, [anchor = pi_i] [D+_i] + [anchor != pi_i] [D-_i]; a corrected prior."""
    anchor = h.anchor_atom
    avals = h.domain(anchor)
    prior = np.zeros(len(avals))
    for hyp in h.hypotheses:
        prior[avals.index(hyp.anchor or "f")] += hyp.weight
    # P_prior(D+_i), P_prior(D-_i) under the independent root priors
    p_plus, p_minus = [], []
    for c in h.candidates:
        mine = [a for a in h.roots if a in set(atoms_of(c.plus)) | set(atoms_of(c.minus))]
        doms = [h.domain(a) for a in mine]
        t = np.zeros((len(avals), *(len(d) for d in doms)))
        pp = pm = 0.0
        for idx in itertools.product(*(range(len(d)) for d in doms)):
            w = {a: d[i] for a, d, i in zip(mine, doms, idx, strict=True)}
            q = _prior_of(h, mine, w)
            plus, minus = holds(c.plus, w), holds(c.minus, w)
            pp += q * plus
            pm += q * minus
            for i, a in enumerate(avals):
                t[(i, *idx)] = float(plus if a == c.anchor else minus)
        p_plus.append(pp)
        p_minus.append(pm)
        belief.add_factor([anchor, *mine], t, f"D+/D- of candidate {c.candidate.to_text()}",
                          kind="structure")  # fmt: skip
    for i, a in enumerate(avals):
        z = float(np.prod([p_plus[j] if c.anchor == a else p_minus[j]
                           for j, c in enumerate(h.candidates)]))  # fmt: skip
        prior[i] = prior[i] / z if z > 0 else 0.0
    belief.add_factor([anchor], prior, f"hypothesis priors of {h.symbol}", kind="prior")


def anchor_weights(h: HypothesisSet) -> Mapping[str, float]:
    """``P(anchor s = x)`` of the hypotheses' priors."""
    out: dict[str, float] = {v: 0.0 for v in h.domain(h.anchor_atom)}
    for hyp in h.hypotheses:
        out[hyp.anchor or "f"] += hyp.weight
    return out


def view_evidence(
    hset: HypothesisSet, *, p_det: float = 0.9, p_fa: float = 0.02
) -> list[tuple[ObservationModel, str]]:
    """The looks already made: each partial percept's mark was *not* seen from its viewpoint.

    For every percept with a hidden ``mark-visible-from`` fluent whose
    :attr:`~anchoring.Percept.viewpoint` is one of the hypothesis set's
    places, a ``(mark! pi = f)`` observation from there. Enter them with
    :meth:`~belief.discrete.AnchorBelief.observe` to start the belief from
    what the robot has seen.
    """
    view = hset.viewpoints
    if view is None:
        return []
    out = []
    atoms = {f.atom for f in hset.fluents}
    for p in percepts_of(hset):
        if p.viewpoint is None or p.viewpoint not in view.places:
            continue
        for prop in p.unobserved | {a[0] for a in atoms if len(a) == 2 and a[1] == p.id}:
            child = (f"{prop}-{view.fluent_name}", p.id)
            if child in atoms:
                out.append((mark_detector(p.id, p.viewpoint, view, p_det=p_det, p_fa=p_fa,
                                          prop=prop), "f"))  # fmt: skip
    return out


def hypothesis_probabilities(belief: AnchorBelief, hset: HypothesisSet) -> dict[str, float]:
    """``P(h)`` of each of the hypothesis set's hypotheses under the (updated) belief.

    Exact through the dense joint when it fits; otherwise, when each hypothesis is
    one value of ``(anchor s)`` (incautious hypotheses: the structure factors make
    H_i equivalent to ``anchor s = pi_i``), from gtsam's anchor marginal.

    Raises
    ------
    BeliefTooLarge
        Neither way applies (cautious hypotheses over a belief too large to densify).
    """
    try:
        dense = belief.to_dense()
    except BeliefTooLarge:
        anchors = [h.anchor for h in hset.hypotheses]
        if hset.goal is GoalKind.VISIBLE_FROM or len(set(anchors)) != len(anchors):
            raise
        marg = belief.anchor_marginal(hset.symbol)
        return {h.name: marg[h.anchor or "f"] for h in hset.hypotheses}
    return {h.name: dense.probability(h.formula) for h in hset.hypotheses}


def rank_hypotheses(
    belief: AnchorBelief, hset: HypothesisSet, k: int | None = None
) -> list[tuple[str, float]]:
    """The ``k`` most probable hypotheses (all by default), best first."""
    ranked = sorted(hypothesis_probabilities(belief, hset).items(), key=lambda x: -x[1])
    return ranked if k is None else ranked[:k]
