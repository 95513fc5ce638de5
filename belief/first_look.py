"""The belief of one look: which percept is the described object, the look's reports as evidence.

The recovery's hypotheses (:func:`belief.formulate`) take what a look reported
as given and are about what it did not report (a mark facing away, an odour);
when a look leaves nothing unobserved that matters (the anchoring module's
cases 3 and 4, "ok"), no recovery is formulated, and the decision would carry
no probability at all. This module gives such a decision its belief, from the
same sensor model, in a gtsam factor graph (:class:`~belief.discrete.AnchorBelief`):

* for a definite description ("the"), one variable ``(anchor s)`` over every
  percept of the look and ``f`` (no percept is ``s``), prior uniform over the
  percepts with ``p_none`` on ``f``, as the recovery's own prior gives ``f``; for
  an indefinite one ("a": any object that fits will do) and for each
  secondary, ``(anchor s)`` over the chosen percept and ``f``, that is, whether
  the chosen percept is an object of the description;
* per percept ``k``, one likelihood factor on ``(anchor s)``: ``P(k's reports |
  k is s)`` at ``s = k``, ``P(k's reports | k is not s)`` elsewhere. Being ``s``
  means having the described values; for a definite description ("the"), not
  being ``s`` means not having all of them (the description holds of one
  object). A property's true value is a priori uniform over its domain (the
  sensor model's classes for an open domain: what :func:`belief.formulate`
  assumes of unobserved properties too), and ``P(report | value)`` is the
  sensor model's likelihood: the same numbers the planner and the recovery's
  record use.

A feature seen only from the side it faces (the mark: ``From.FACING``) faces
the look's place with probability ``facing``: not seeing it is weak evidence
that it is absent, seeing it is strong evidence that it is there. A property a
percept neither reports nor lists as unobserved (an odour, for the camera) is
no evidence. A report given as a distribution (``{"red": 0.7, "brown": 0.3}``)
weighs the likelihoods by it. Relations are taken as the look established them
(the anchoring module's match); each secondary object's own properties enter
as the evidence that the matched percept is an object of its description
(``P(y is a b1 | y's reports)``, the indefinite form), and the decision's
probability is that of the conjunction. In the possibilistic semantics the
degree is the necessity of the same conjunction, with the likelihood-based
possibility of each variable (the posterior over its maximum: Dubois, Moral and
Prade, 1997), the minimum over the symbols.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

from anchoring import DEFAULT_VOCABULARY, ObjectDescription, Percept
from anchoring.vocabulary import Vocabulary
from belief.discrete import NONE, AnchorBelief
from belief.errors import BeliefError
from belief.sensor_model import Accuracy, Detection, From, Observable, SensorModel

__all__ = ["LookBelief", "look_belief"]


@dataclass(frozen=True, slots=True)
class _Evidence:
    """A percept's reports against one object description: the numbers of its factor."""

    match: float
    """``P(reports | the percept has every described value)``."""
    prior: float
    """``P(reports)`` with every property's value a priori uniform."""
    share: float
    """The prior probability that a percept has every described value."""

    @property
    def non_match(self) -> float:
        """``P(reports | the percept lacks some described value)``."""
        if self.share >= 1.0:
            return 0.0
        return max(0.0, self.prior - self.share * self.match) / (1.0 - self.share)


def _property_evidence(
    obs: Observable | None,
    wanted: Sequence[str],
    reported: Mapping[str, float] | None,
    facing: float,
    domain: Sequence[str] | None,
) -> tuple[float, float, float]:
    """``(P(report | wanted), P(report), P(wanted))`` of one property of one percept.

    ``reported`` is ``None`` when the percept says nothing of the property: the
    likelihoods are 1, and only the share of percepts with a wanted value counts.

    The true value is uniform over the sensor's classes: a closed domain's
    values, or an open domain's ``classes`` (the values named here, and
    ``other`` for each of the rest, as :class:`~belief.sensor_model.Accuracy`
    lumps them).
    """
    want = tuple(dict.fromkeys(wanted))
    reports = () if reported is None else tuple(reported)
    like = None if obs is None else obs.likelihood
    if like is None:  # a property the sensor model does not cover: the report is exact
        named = tuple(dict.fromkeys([*(domain or ()), *want, *reports]))
        classes = len(named)
    elif isinstance(like, Accuracy):
        named = tuple(dict.fromkeys([*want, *reports]))
        classes = max(like.classes, len(named))
    else:
        named = ("t", "f") if isinstance(like, Detection) else like.values
        classes = len(named)
    facing_feature = obs is not None and obs.where is From.FACING

    def p_report(true: str) -> float:
        if reported is None:  # no report: every value explains it alike
            return 1.0
        if like is None:
            return reported.get(true, 0.0)
        dist = like.distribution(true, reports)
        if facing_feature and true == "t":  # a present feature faces this place or not
            unseen = like.distribution("f", reports)
            dist = {r: facing * dist[r] + (1.0 - facing) * unseen[r] for r in dist}
        return sum(q * dist.get(r, 0.0) for r, q in reported.items())

    if not want:
        return 0.0, 1.0, 0.0
    match = sum(p_report(w) for w in want) / len(want)
    rest = classes - len(named)
    prior = (sum(p_report(v) for v in named) + rest * p_report("other")) / classes
    return match, prior, len(want) / classes


def _evidence(
    percept: Percept,
    desc: ObjectDescription,
    model: SensorModel,
    vocabulary: Vocabulary,
    facing: float,
) -> _Evidence:
    match = prior = share = 1.0
    for c in desc.properties:
        obs = model.observables.get(c.name)
        reported: Mapping[str, float] | None = percept.properties.get(c.name)
        facing_feature = obs is not None and obs.where is From.FACING
        if reported is None and c.name in percept.unobserved and facing_feature:
            reported = {"f": 1.0}  # looked at, and not seen (a mark facing away, or none)
        spec = vocabulary.property(c.name)
        m, p, s = _property_evidence(obs, c.values, reported, facing, spec.values)
        match, prior, share = match * m, prior * p, share * s
    return _Evidence(match, prior, share)


@dataclass(frozen=True)
class LookBelief:
    """The belief of one look (see the module text).

    Attributes
    ----------
    belief : AnchorBelief
        The gtsam factor graph: ``(anchor s)`` of the primary over the look's
        percepts and ``f``; for each secondary, ``(anchor b)`` over its matched
        percept and ``f``.
    chosen : dict of str to str
        Each symbol's percept in the decision (primary and secondaries).
    """

    belief: AnchorBelief
    chosen: dict[str, str]

    def probability(self) -> float:
        """``P`` that every symbol is its chosen percept (the decision's probability)."""
        p = 1.0  # the symbols' variables are independent: the graph has no factor joining them
        for sym, x in self.chosen.items():
            p *= self.belief.anchor_marginal(sym)[x]
        return p

    def necessity(self) -> float:
        """``N`` of the same conjunction: the minimum over the symbols of ``1 - max_other pi``."""
        out = 1.0
        for sym, x in self.chosen.items():
            marg = self.belief.anchor_marginal(sym)
            top = max(marg.values())
            other = max((v for k, v in marg.items() if k != x), default=0.0)
            out = min(out, 1.0 - other / top if top > 0 else 0.0)
        return out


def look_belief(
    desc: ObjectDescription,
    percepts: Sequence[Percept],
    chosen: Mapping[str, str],
    model: SensorModel,
    vocabulary: Vocabulary = DEFAULT_VOCABULARY,
    *,
    facing: float,
    p_none: float = 0.1,
    candidates: Sequence[str] | None = None,
) -> LookBelief:
    """The belief that ``chosen`` (symbol -> percept id) is right, from one look's reports.

    Parameters
    ----------
    desc : ObjectDescription
        The primary's description (its secondaries' too).
    percepts : sequence of Percept
        The look's percepts: the primary is one of them or none.
    chosen : mapping of str to str
        The decision: the primary's percept and each secondary's matched percept.
    model : SensorModel
        The sensors' likelihoods (the probabilistic mode's).
    vocabulary : Vocabulary
        The properties' domains.
    facing : float
        The probability that a present facing feature (a mark) faces the look's place.
    p_none : float
        Prior mass of "no percept is the primary".
    candidates : sequence of str, optional
        The percepts that may be a definite primary (default: all of them). A
        description with relations passes the anchoring module's candidates:
        the percepts its relations did not rule out (relations are taken as the
        look established them).

    Raises
    ------
    BeliefError
        ``facing`` or ``p_none`` outside (0, 1] / (0, 1); a chosen percept that is
        not among ``percepts``; a symbol of ``chosen`` that the description lacks.
    """
    if not 0.0 < facing <= 1.0 or not 0.0 < p_none < 1.0:
        raise BeliefError(f"facing must be in (0, 1] and p_none in (0, 1): {facing}, {p_none}")
    by_id = {p.id: p for p in percepts}
    unknown = [x for x in chosen.values() if x not in by_id]
    if unknown:
        raise BeliefError(f"chosen percepts {unknown} are not among the look's percepts")
    s = desc.symbol
    if s not in chosen:
        raise BeliefError(f"the decision names no percept for the primary {s!r}")
    belief = AnchorBelief()
    if desc.definite:  # "the": which one of the look's percepts it is, if any
        ids = list(by_id) if candidates is None else [x for x in by_id if x in set(candidates)]
        if chosen[s] not in ids:
            raise BeliefError(f"the chosen percept {chosen[s]!r} is not among the candidates")
        belief.add_symbol(s, ids, p_none=p_none)
        for pid in ids:
            ev = _evidence(by_id[pid], desc, model, vocabulary, facing)
            like = {k: ev.non_match for k in ids} | {pid: ev.match, NONE: ev.non_match}
            belief.add_anchor_likelihood(s, like, f"{pid}'s reports against {s}")
    for obj in desc.iter_objects():
        if obj.symbol == s and desc.definite:
            continue
        if obj.symbol not in chosen:
            raise BeliefError(f"the decision names no percept for the secondary {obj.symbol!r}")
        y = chosen[obj.symbol]
        ev = _evidence(by_id[y], obj.own(), model, vocabulary, facing)
        # "y is an object of this description" ("a ...": any one that fits will do, as for
        # a secondary): prior share, likelihoods match / non-match
        share = min(max(ev.share, 1e-12), 1.0 - 1e-12)
        belief.add_symbol(obj.symbol, [y], p_none=1.0 - share)
        belief.add_anchor_likelihood(
            obj.symbol, {y: ev.match, NONE: ev.non_match}, f"{y}'s reports against {obj.symbol}"
        )
    extra = set(chosen) - set(desc.symbols())
    if extra:
        raise BeliefError(f"the description has no symbols {sorted(extra)}")
    return LookBelief(belief, dict(chosen))
