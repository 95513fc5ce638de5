"""Belief progression: one function for every planner, evaluator and executor.

A belief ``b`` (weights over the compiled worlds, see :mod:`belief.worlds`)
progresses through outcome ``o`` of a ground action in two steps, as
:mod:`planning.grounding` compiles them (conditions before the action, its
effects and observations together):

1. *likelihood*: the outcome's weight ``P(o) = sum_i b(i) P(o | i)``
   (possibilistic: ``max_i min(b(i), Pi(o | i))``);
2. *transition*: the causal effects on hidden fluents move the weight of
   world ``i`` to the worlds ``j`` it becomes,
   ``b'(j) = sum_i b(i) P(o, j | i) / P(o)`` (possibilistic:
   ``max_i min(b(i), Pi(o, j | i)) / Pi(o)``, the same normalization to
   maximum 1 as :func:`belief.worlds.condition`).

For an action without hidden effects the transition is the identity and
:func:`progress` is :func:`belief.worlds.condition` on the outcome's row.
:func:`successors` gives every possible outcome at once (vectorized; the
search's inner loop) and is equal to :func:`progress` outcome by outcome.
"""

from __future__ import annotations

from belief.worlds import FloatArray, Semantics, Transition, condition
from planning.grounding import GroundAction

__all__ = ["progress", "successors"]


def progress(
    weights: FloatArray, action: GroundAction, outcome: int, semantics: Semantics
) -> tuple[float, FloatArray]:
    """The belief after ``action`` when ``outcome`` happens.

    Parameters
    ----------
    weights : ndarray, shape (n_worlds,)
        The belief before the action (normalized in ``semantics``).
    action : GroundAction
        The ground action.
    outcome : int
        The index of the outcome (a row of the action's tables).
    semantics : Semantics
        ``PROBABILISTIC`` reads the action's probabilities (``prob_table``,
        also for plan evaluation and execution under the possibilistic
        semantics); ``POSSIBILISTIC`` its possibility degrees (``outcomes``).

    Returns
    -------
    weight : float
        The outcome's probability (possibility) under ``weights``; 0 when it
        cannot happen.
    posterior : ndarray, shape (n_worlds,)
        The normalized belief after the action (zeros when ``weight`` is 0).
    """
    if semantics is Semantics.PROBABILISTIC:
        lik = action.prob_table[outcome]
    else:
        lik = action.outcomes.table[outcome]
    p, post = condition(weights, lik, semantics)
    tr = None if action.transitions is None else action.transitions[outcome]
    if tr is None or p == 0.0:
        return p, post
    return p, _moved(weights, tr, p, semantics)


def successors(
    weights: FloatArray, action: GroundAction, semantics: Semantics
) -> list[tuple[int, float, FloatArray]]:
    """Every outcome possible under ``weights``: ``(index, weight, posterior)``, in table order.

    Equal to ``(o, *progress(weights, action, o, semantics))`` for the outcomes
    of non-zero weight; ``semantics`` must be the one the action was compiled
    in (its outcome table's).
    """
    outs = action.outcomes.split(weights, semantics)
    trs = action.transitions
    if trs is None:
        return outs
    out = []
    for o, p, post in outs:
        tr = trs[o]
        out.append((o, p, post if tr is None else _moved(weights, tr, p, semantics)))
    return out


def _moved(weights: FloatArray, tr: Transition, p: float, semantics: Semantics) -> FloatArray:
    out: FloatArray = tr.apply(weights, semantics) / p
    return out
