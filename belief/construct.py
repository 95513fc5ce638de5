"""Build the gtsam belief of a formulated situation (paper §4 -> factor graph).

:func:`belief_from_hypotheses` turns one or more
:class:`~belief.hypotheses.HypothesisSet` values (one per symbol anchored at
the same time) into an :class:`~belief.discrete.AnchorBelief`:

* ``(anchor s)`` over the candidates and ``f``, the latent root fluents (the
  unobserved properties and unknown relations the hypotheses constrain) and
  the dependent fluents (``mark-visible-from``, a missing object's
  ``visible-from``);
* structure factors so that the belief's worlds are exactly the hypotheses'
  worlds with their weights. In the *decomposed* layout (incautious
  hypotheses whose candidates constrain disjoint fluents) each candidate i
  contributes a factor on ``(anchor s, L_i)``: the root prior restricted to
  D+_i when ``anchor s = pi_i`` and to D-_i otherwise, each normalized, and
  ``(anchor s)`` gets the hypotheses' priors. Otherwise (cautious mode,
  shared fluents) one *joint* factor over ``(anchor s)`` and every root holds
  the hypotheses' weights. Dependent fluents enter through their conditionals
  ``P(child | parents)``;
* mutual exclusion between the symbols.
"""

from __future__ import annotations

import itertools
from collections.abc import Mapping, Sequence

import numpy as np

from belief.discrete import AnchorBelief
from belief.errors import BeliefError, BeliefTooLarge
from belief.formula import atoms_of, holds
from belief.hypotheses import GoalKind, HypothesisKind, HypothesisSet
from belief.keys import Atom, KeyRegistry

__all__ = ["anchor_weights", "belief_from_hypotheses", "structure_layout"]

_MAX_JOINT = 1 << 20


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
        One per symbol anchored at the same time.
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
    for h in sets:
        _add(belief, h, layout)
    if exclusion:
        belief.exclude_all()
    return belief


def _add(belief: AnchorBelief, h: HypothesisSet, layout: str) -> None:
    for f in h.fluents:
        belief.declare(f.atom, f.values)
    for c in h.couplings:
        belief.add_factor([*c.parents, c.child], c.table, f"P({' '.join(c.child)} | parents)",
                          kind="coupling")  # fmt: skip
    if h.goal is GoalKind.VISIBLE_FROM:
        spec = h.fluents[-1]
        belief.add_factor([spec.atom], spec.prior, f"prior of ({' '.join(spec.atom)})",
                          kind="prior")  # fmt: skip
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


def _joint(belief: AnchorBelief, h: HypothesisSet) -> None:
    atoms = [h.anchor_atom, *h.roots]
    shape = [len(h.domain(a)) for a in atoms]
    if int(np.prod(shape, dtype=np.float64)) > _MAX_JOINT:
        raise BeliefTooLarge(
            f"the joint structure factor of {h.symbol!r} would have {np.prod(shape):.0f} "
            "entries; use incautious hypotheses over disjoint fluents (decomposed layout)"
        )
    t = np.zeros(shape)
    for w in h.worlds():
        t[tuple(h.domain(a).index(w.facts[a]) for a in atoms)] += w.weight
    belief.add_factor(atoms, t, f"hypotheses of {h.symbol} (joint)", kind="structure")


def _decomposed(belief: AnchorBelief, h: HypothesisSet) -> None:
    anchor = h.anchor_atom
    avals = h.domain(anchor)
    prior = np.zeros(len(avals))
    for hyp in h.hypotheses:
        prior[avals.index(hyp.anchor or "f")] += hyp.weight
    belief.add_factor([anchor], prior, f"hypothesis priors of {h.symbol}", kind="prior")
    roots = {f.atom: f for f in h.fluents if f.atom in h.roots}
    for c in h.candidates:
        mine = [a for a in h.roots if a in set(atoms_of(c.plus)) | set(atoms_of(c.minus))]
        doms = [roots[a].values for a in mine]
        t = np.zeros((len(avals), *(len(d) for d in doms)))
        plus = np.zeros(t.shape[1:])
        minus = np.zeros(t.shape[1:])
        for idx in itertools.product(*(range(len(d)) for d in doms)):
            w = {a: d[i] for a, d, i in zip(mine, doms, idx, strict=True)}
            p = float(np.prod([roots[a].prior[i] for a, i in zip(mine, idx, strict=True)]))
            plus[idx] = p if holds(c.plus, w) else 0.0
            minus[idx] = p if holds(c.minus, w) else 0.0
        for i, a in enumerate(avals):
            part = plus if a == c.anchor else minus
            z = part.sum()
            t[i] = part / z if z > 0 else part
        belief.add_factor([anchor, *mine], t, f"D+/D- of candidate {c.candidate.to_text()}",
                          kind="structure")  # fmt: skip


def anchor_weights(h: HypothesisSet) -> Mapping[str, float]:
    """``P(anchor s = x)`` of the hypotheses' priors."""
    out: dict[str, float] = {v: 0.0 for v in h.domain(h.anchor_atom)}
    for hyp in h.hypotheses:
        out[hyp.anchor or "f"] += hyp.weight
    return out
