"""The k most probable joint assignments of a gtsam discrete factor graph.

gtsam 4.3's ``DiscreteSearch.FromFactorGraph(graph, ordering).run(K)`` crashed
the interpreter (segmentation fault) here on small graphs with a pairwise and
a unary factor, with natural and COLAMD orderings, so this module does the
Lawler-Murty partitioning over ``optimize()`` (max-product) instead: after
each best assignment x, the remaining space splits into "the first i-1
variables as in x, variable i different", each solved by one MPE with unary
indicator factors. It costs about ``k * n_variables`` MPE solves, which is
fine for the k-best hypotheses a recovery planner lists.
"""

from __future__ import annotations

import heapq
import itertools
from collections.abc import Sequence
from typing import Any

import numpy as np

from belief.keys import Variable

__all__ = ["k_best_assignments"]


def _log_normalizer(g: Any) -> float:
    """Log of the total mass of ``g``: ``g(x) / P(x)`` at the MPE (``sumProduct``)."""
    x = g.optimize()
    bn = g.sumProduct()
    return float(np.log(g(x)) - np.log(bn.evaluate(x)))


def k_best_assignments(
    graph: Any, variables: Sequence[Variable], k: int
) -> list[tuple[float, Any]]:
    """The ``k`` best ``(probability, DiscreteValues)`` pairs, best first.

    Returns an empty list when ``k < 1`` or when nothing has positive mass.
    """
    import gtsam

    if k < 1:
        return []

    def solve(allowed: tuple[frozenset[int], ...]) -> tuple[float, Any] | None:
        g = gtsam.DiscreteFactorGraph()
        g.push_back(graph)
        for var, ok in zip(variables, allowed, strict=True):
            if len(ok) < var.cardinality:
                g.add(var.dkey, [1.0 if i in ok else 0.0 for i in range(var.cardinality)])
        try:
            x = g.optimize()
        except RuntimeError:  # "Product factor is 0.0": this part of the space is empty
            return None
        v = float(g(x))
        return (v, x) if v > 0 else None

    full = tuple(frozenset(range(v.cardinality)) for v in variables)
    first = solve(full)
    if first is None:
        return []
    z = _log_normalizer(graph)
    heap = [(-first[0], 0, first[1], full)]
    count = itertools.count(1)
    out: list[tuple[float, Any]] = []
    while heap and len(out) < k:
        negv, _, x, allowed = heapq.heappop(heap)
        out.append((float(np.exp(np.log(-negv) - z)), x))
        xs = [int(x[v.key]) for v in variables]
        for i in range(len(variables)):
            rest = allowed[i] - {xs[i]}
            if not rest:
                continue
            sub = (*(frozenset({xs[j]}) for j in range(i)), rest, *allowed[i + 1 :])
            r = solve(sub)
            if r is not None:
                heapq.heappush(heap, (-r[0], next(count), r[1], sub))
    return out
