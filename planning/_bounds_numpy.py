"""The admissible bound of :class:`planning.heuristics.Bounds`, evaluated with numpy arrays.

This is the per-belief evaluation as it was before the bitset port in
:mod:`planning.heuristics` (about 20 numpy calls on arrays of 5-21 numbers per
belief), kept only as the reference that ``tests/planning/test_fast_bound.py``
and ``experiments/bench_bound.py`` compare the planner's bound against. The
planner never imports this module. The tables it reads (the known-state graph,
the sensing actions' classes, the detector structure) are the ones
:class:`~planning.heuristics.Bounds` builds, so the two evaluations differ only
in how they compute one belief's value.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from belief.worlds import FloatArray, Semantics

if TYPE_CHECKING:
    from planning.heuristics import Bounds

__all__ = ["chains", "lower", "smith"]

_INF = float("inf")


def lower(b: Bounds, k: int, w: FloatArray) -> float:
    """The same value as ``b._lower(k, w)``, computed with numpy array operations."""
    if not b.enabled:
        return 0.0
    supp = np.flatnonzero(w > 1e-12)
    if b.sense_class.shape[0] == 0:
        return _INF
    cls = b.sense_class[:, supp]
    # an action with hidden effects may change even a single world's belief
    informative = (cls.max(axis=1) != cls.min(axis=1)) | b.sense_effect
    if not informative.any():
        return _INF
    h1 = float(b._costs(k)[informative].min())
    if b.noisy is not None:  # numpy already, and one place: planning.noisy_bound
        h1 = max(h1, b.noisy.value(k, w))
    if not b.strict:
        return h1
    h3 = 0.0
    if b.detector:
        h3 = smith(b, k, w, supp)
        if h3 == _INF:
            return _INF
    per = b._conflict_costs(k)[np.ix_(supp, supp)].max(axis=1)
    if per.max() == _INF:
        return _INF
    if b.c.semantics is Semantics.POSSIBILISTIC:  # worst case: the worst world
        h2 = float(per.max())
    else:
        h2 = float(np.dot(w[supp] / w[supp].sum(), per))
    return max(h1, h2, h3)


def smith(b: Bounds, k: int, w: FloatArray, supp: np.ndarray) -> float:
    """Smith's rule with shared travel, then :func:`chains` (see ``Bounds._smith``)."""
    det = b.det[:, supp]
    m = det.sum(axis=1)
    single = (supp.size - m) == 1
    if single.any():  # the other class is a single world too: it is detected as well
        det = det | (~det & single[:, None])
        m = det.sum(axis=1)
    detected = det.any(axis=0)
    if detected.all():
        return 0.0
    undetectable = supp[~detected]
    conflict = b.conflict()
    if undetectable.size > 1 and conflict[np.ix_(undetectable, undetectable)].any():
        return _INF
    must = np.asarray(conflict[:, undetectable].any(axis=1))[supp]
    if not must.any():
        return 0.0
    used = m > 0
    mf = m.astype(np.float64)
    n_places = b.places.shape[0]
    per_place = np.bincount(b.place_of, weights=mf, minlength=n_places)
    active = per_place > 0
    into = np.where(active[:, None], b.place_dist, _INF).min(axis=0)
    here = b.places == k
    from_here = b.dist[k, b.places] if k < b.dist.shape[0] else np.zeros(n_places)
    into = np.minimum(into, from_here)
    into[here] = 0.0
    into[~np.isfinite(into)] = 0.0
    tau = into / np.maximum(per_place, 1.0)
    share = np.where(used, b.sense_cost / np.maximum(mf, 1.0) + tau[b.place_of], _INF)
    unit = np.where(det, share[:, None], _INF).min(axis=0)
    idx = np.flatnonzero(must)
    cost = unit[idx]
    if cost.max() == _INF:
        return _INF
    p = w[supp] / w[supp].sum()
    pj = p[idx]
    order = np.argsort(-pj / np.maximum(cost, 1e-12), kind="stable")  # ties: world order
    done = np.cumsum(cost[order])
    p_rest = float(p[~detected].sum())
    if b.c.semantics is Semantics.POSSIBILISTIC:
        return float(done[-1])
    shared = float(np.dot(pj[order], done)) + p_rest * float(done[-1])
    look = np.where(used, b.sense_cost / np.maximum(mf, 1.0), _INF)
    return max(shared, chains(b, det[:, idx], look, into, pj, p_rest))


def chains(
    b: Bounds, det: np.ndarray, look: FloatArray, into: FloatArray, pj: FloatArray, p_rest: float
) -> float:
    """Sidney's rule for chains with the way in at the head (see ``Bounds._chains``)."""
    t = np.where(det, look[:, None], _INF).min(axis=0)  # per must job
    pl = b.place_of[:, None]
    lo = np.where(det, pl, len(b.places)).min(axis=0)
    hi = np.where(det, pl, -1).max(axis=0)
    fam = np.where(lo == hi, lo, -1)
    order = np.lexsort((-pj / np.maximum(t, 1e-12), fam))  # by place, then Smith order
    blocks: list[tuple[float, list[tuple[float, float]]]] = []  # (ratio, jobs)
    jobs = list(zip(fam[order].tolist(), pj[order].tolist(), t[order].tolist(), strict=True))
    at = 0
    while at < len(jobs):
        f = jobs[at][0]
        stop = at + 1
        while stop < len(jobs) and jobs[stop][0] == f:
            stop += 1
        if f < 0:  # detectable from several places: no setup, each job on its own
            blocks += [(wj / tj if tj > 0 else _INF, [(wj, tj)]) for _, wj, tj in jobs[at:stop]]
        else:
            chain = [(wj, tj) for _, wj, tj in jobs[at:stop]]
            chain[0] = (chain[0][0], chain[0][1] + float(into[f]))
            i = 0
            while i < len(chain):  # the prefix of largest ratio is the next block
                cw = ct = 0.0
                best, end = -1.0, i
                for e in range(i, len(chain)):
                    cw += chain[e][0]
                    ct += chain[e][1]
                    r = cw / ct if ct > 0 else _INF
                    if r > best:
                        best, end = r, e
                blocks.append((best, chain[i : end + 1]))
                i = end + 1
        at = stop
    blocks.sort(key=lambda b: -b[0])
    now = value = 0.0
    for _, chunk in blocks:
        for wj, tj in chunk:
            now += tj
            value += wj * now
    return value + p_rest * now
