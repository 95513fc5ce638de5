"""Monte Carlo episodes with common random numbers, for offline plans and online planners.

An episode is a true world drawn from the prior and a stream of uniform numbers
that decides every noisy outcome (the ``t``-th sensing action of the episode
uses the ``t``-th number). The same episodes (same seed) are replayed for
every planner, so their costs are paired. A wrong anchor costs
:data:`WRONG_ANCHOR_PENALTY`; an episode that reaches the step cap undecided
counts as a failure with the same penalty.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from planning.grounding import CompiledProblem, GroundAction
from planning.plan import ConditionalPlan
from planning.search import PlanResult

__all__ = [
    "WRONG_ANCHOR_PENALTY",
    "Episode",
    "EpisodeResult",
    "anchor_correct",
    "mean_ci",
    "run_plan",
    "sample_episodes",
    "sample_outcome",
    "sample_step",
]

WRONG_ANCHOR_PENALTY = 100.0
"""Cost of anchoring the wrong object (or of ending undecided), for every planner."""


def penalized_cost(r: PlanResult) -> float:
    """A plan's exact penalized cost: ``E[cost] + penalty * (1 - P(success))``."""
    return r.expected_cost + WRONG_ANCHOR_PENALTY * (1 - r.success_probability)


@dataclass(frozen=True)
class Episode:
    """A true world and the uniform numbers that decide noisy outcomes."""

    world: int
    uniforms: tuple[float, ...]


@dataclass(frozen=True)
class EpisodeResult:
    """Cost (actions plus penalty), whether the anchor was right, decisions taken."""

    cost: float
    success: bool
    steps: int


def sample_episodes(c: CompiledProblem, n: int, seed: int, horizon: int = 64) -> list[Episode]:
    """``n`` episodes: worlds from the prior, ``horizon`` uniforms each (seeded)."""
    rng = np.random.default_rng(np.random.SeedSequence([seed, 7]))
    worlds = rng.choice(c.n_worlds, size=n, p=c.prob_prior)
    return [Episode(int(w), tuple(rng.random(horizon).tolist())) for w in worlds]


def sample_outcome(ga: GroundAction, world: int, u: float) -> int:
    """The outcome of ``ga`` in ``world`` for the uniform number ``u`` (inverse CDF)."""
    return sample_step(ga, world, u)[0]


def sample_step(ga: GroundAction, world: int, u: float) -> tuple[int, int]:
    """The outcome of ``ga`` in ``world`` and the world it leads to, for one uniform ``u``.

    The outcome is the inverse CDF of ``u`` over the outcomes (as
    :func:`sample_outcome`); when that outcome changes hidden fluents, the
    position of ``u`` inside the outcome's interval, rescaled to ``[0, 1)``,
    picks the destination by the inverse CDF of ``P(o, j | world)``. Without
    hidden effects the world stays and the draw is the same as before.
    """
    probs = ga.prob_table[:, world]
    col = np.cumsum(probs)
    o = int(min(np.searchsorted(col, u * col[-1], side="right"), len(col) - 1))
    tr = None if ga.transitions is None else ga.transitions[o]
    if tr is None:
        return o, world
    lo = float(col[o - 1]) if o > 0 else 0.0
    v = (u * float(col[-1]) - lo) / float(probs[o]) if probs[o] > 0 else 0.0
    dst, p = tr.successors(world)
    cp = np.cumsum(p)
    j = int(min(np.searchsorted(cp, min(max(v, 0.0), 1.0) * cp[-1], side="right"), len(cp) - 1))
    return o, int(dst[j])


def anchor_correct(c: CompiledProblem, world: int, decision: tuple[str, ...]) -> bool:
    """Whether ``(anchor s x)`` is right in ``world`` (``x = f``: no object is right)."""
    _, s, x = decision
    return (
        bool(c.table.mask(("anchor", (s,)), x)[world])
        if c.table.is_hidden(("anchor", (s,)))
        else x == "f"
    )


def run_plan(c: CompiledProblem, plan: ConditionalPlan, ep: Episode) -> EpisodeResult:
    """Execute a conditional plan in the episode's world (which effects on hidden fluents move)."""
    k = c.initial_known
    world = ep.world
    cost = 0.0
    t = 0
    steps = 0
    node = plan
    while True:
        for i, name in enumerate(node.actions):
            ga = c.known(k).by_name[name]
            steps += 1
            if ga.decision:
                ok = anchor_correct(c, world, name)
                return EpisodeResult(cost + (0.0 if ok else WRONG_ANCHOR_PENALTY), ok, steps)
            cost += ga.cost
            o, world = sample_step(ga, world, ep.uniforms[t % len(ep.uniforms)])
            if len(ga.observations) > 1:
                t += 1
            k = ga.next_known[o]
            if i == len(node.actions) - 1 and node.branches:
                obs = frozenset(ga.observations[o])
                node = next(b.plan for b in node.branches if frozenset(b.observations) == obs)
                break
        else:
            # a leaf without a decision (give-up): a failure
            return EpisodeResult(cost + WRONG_ANCHOR_PENALTY, False, steps)


def mean_ci(xs: Sequence[float]) -> tuple[float, float]:
    """Mean and half-width of its 95% normal interval."""
    n = len(xs)
    if n == 0:
        return math.nan, math.nan
    m = float(np.mean(xs))
    if n == 1:
        return m, math.inf
    return m, 1.96 * float(np.std(xs, ddof=1)) / math.sqrt(n)
