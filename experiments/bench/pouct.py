"""pomdp_py POUCT on the compiled anchoring problems (imported lazily: pomdp_py is a dev extra).

The POMDP is built from the same :class:`planning.grounding.CompiledProblem`
outcome tables the planner searches, so both solve the same model:

* state: the true world (which hypothesis; actions with effects on hidden
  fluents move it, :func:`experiments.bench.episodes.sample_step`), the known
  state (robot position, observable) and the last observation; a terminal flag;
* actions: the ground non-decision actions of the known state, plus every
  ``(anchor s x)`` decision, which is terminal (absorbing, reward 0 after);
* observation: the observed literals of the outcome, and the known state;
* reward: minus the action's cost; a wrong anchor costs
  :data:`experiments.bench.episodes.WRONG_ANCHOR_PENALTY`.

The belief is updated exactly (Bayes' rule on the outcome table, then the
transition: :func:`planning.progression.progress`), not with
``pomdp_py.update_histogram_belief`` (which keeps the old state space when the
robot moves). Three rollout policies (:data:`ROLLOUTS`): pomdp_py's uniform
random rollout over all actions (the default, ``random``); ``domain``, which
never anchors in rollouts (random sensing and moves only), which the planning
notes found necessary; and ``sense``, which senses and then anchors: it tracks
the belief along the simulated history (exact Bayes from the root's belief),
anchors the most probable conclusion once that reaches the problem's
confidence or after :data:`SENSE_STEPS` rollout steps, and otherwise takes the
action of most mutual information per cost here, or else the move to the place
whose look has the most information per cost (move and look).
"""

from __future__ import annotations

import random
import time
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from belief.observation import Observation
from belief.worlds import Semantics, belief_key
from experiments.bench.episodes import (
    WRONG_ANCHOR_PENALTY,
    Episode,
    EpisodeResult,
    anchor_correct,
    sample_step,
)
from planning.grounding import CompiledProblem, GroundAction
from planning.progression import progress
from planning.search import _info

__all__ = ["ROLLOUTS", "SENSE_STEPS", "PouctRun", "available", "finalists", "run_pouct"]

ROLLOUTS = ("random", "domain", "sense")
SENSE_STEPS = 8
"""The ``sense`` rollout anchors at this many simulated steps from the root at the latest."""


def available() -> bool:
    """True when pomdp_py can be imported."""
    try:
        import pomdp_py  # noqa: F401
    except ImportError:
        return False
    return True


def finalists(tuned: Sequence[tuple[float, str]], k: int) -> list[int]:
    """Indices of the ``k`` configurations to run on the scored episodes, best first.

    ``tuned`` holds each configuration's (tuning mean cost, rollout). The best of each
    rollout comes first (in the order of their tuning means), then the second best of each,
    and so on; ties keep ``tuned``'s order. Taking the k best over all instead would let
    configurations that behave alike crowd out the rest: on the noisy F1 slot the three best
    of 18 on 20 tuning episodes were three that anchor at once (25.0-25.1 +- 19.5, every
    configuration within its neighbours' interval), and no sensing one reached the scored
    episodes.
    """
    if k < 1:
        raise ValueError(f"the number of finalists must be at least 1, got {k}")
    ranks: dict[str, list[int]] = {}
    for i in sorted(range(len(tuned)), key=lambda i: tuned[i][0]):
        ranks.setdefault(tuned[i][1], []).append(i)
    order: list[int] = []
    for r in range(max((len(v) for v in ranks.values()), default=0)):
        order += sorted((v[r] for v in ranks.values() if r < len(v)), key=lambda i: tuned[i][0])
    return order[:k]


@dataclass(frozen=True)
class PouctRun:
    """Episodes of one POUCT configuration."""

    results: list[EpisodeResult]
    decision_times: list[float]
    episode_times: list[float]
    sims_per_decision: float


def _build(c: CompiledProblem, rollout: str) -> Any:
    import pomdp_py

    decisions: dict[int, list[tuple[str, ...]]] = {}

    class S(pomdp_py.State):  # type: ignore[misc]
        def __init__(
            self, world: int, known: int, obs: tuple[Observation, ...], done: bool
        ) -> None:
            self.key = (world, known, obs, done)
            self.world, self.known, self.obs, self.done = world, known, obs, done

        def __hash__(self) -> int:
            return hash(self.key)

        def __eq__(self, other: object) -> bool:
            return isinstance(other, S) and self.key == other.key

    class A(pomdp_py.Action):  # type: ignore[misc]
        def __init__(self, name: tuple[str, ...]) -> None:
            self.name = " ".join(name)
            self.label = name
            self.anchor = name[0] == "anchor"

        def __hash__(self) -> int:
            return hash(self.label)

        def __eq__(self, other: object) -> bool:
            return isinstance(other, A) and self.label == other.label

        def __repr__(self) -> str:
            return "(" + " ".join(self.label) + ")"

    class Obs(pomdp_py.Observation):  # type: ignore[misc]
        def __init__(self, key: tuple[Any, ...]) -> None:
            self.key = key

        def __hash__(self) -> int:
            return hash(self.key)

        def __eq__(self, other: object) -> bool:
            return isinstance(other, Obs) and self.key == other.key

    actions: dict[int, list[A]] = {}
    sensing: dict[int, list[A]] = {}

    def acts(k: int) -> list[A]:
        if k not in actions:
            ks = c.known(k)
            for ga in ks.actions:
                if ga.tests:
                    raise ValueError(f"{ga.text()} has belief preconditions: not a POMDP action")
            names = [d.name for d in ks.decisions]
            decisions[k] = names
            sensing[k] = [A(ga.name) for ga in ks.actions]
            actions[k] = sensing[k] + [A(n) for n in names]
        return actions[k]

    class T(pomdp_py.TransitionModel):  # type: ignore[misc]
        def sample(self, state: S, action: A) -> S:
            if state.done:
                return state
            if action.anchor:
                return S(state.world, state.known, (), True)
            ga = c.known(state.known).by_name[action.label]
            o, world = sample_step(ga, state.world, random.random())
            return S(world, ga.next_known[o], ga.observations[o], False)

    class Z(pomdp_py.ObservationModel):  # type: ignore[misc]
        def sample(self, next_state: S, action: A) -> Obs:
            return Obs((next_state.obs, next_state.known, next_state.done))

        def probability(self, observation: Obs, next_state: S, action: A) -> float:
            return float(observation == self.sample(next_state, action))

    class R(pomdp_py.RewardModel):  # type: ignore[misc]
        def sample(self, state: S, action: A, next_state: S) -> float:
            if state.done:
                return 0.0
            if action.anchor:
                return (
                    0.0 if anchor_correct(c, state.world, action.label) else -WRONG_ANCHOR_PENALTY
                )
            return -c.known(state.known).by_name[action.label].cost

    class P(pomdp_py.RolloutPolicy):  # type: ignore[misc]
        def __init__(self, no_anchor: bool, sense: bool) -> None:
            self.no_anchor, self.sense = no_anchor, sense
            self.known = c.initial_known
            self.weights = c.prob_prior
            self.root_len = 0  # the length of the real history at the root
            self.beliefs: dict[tuple[Any, ...], tuple[int, np.ndarray]] = {}
            self.choice: dict[tuple[int, bytes, bool], A] = {}  # by belief: shared by roots

        def at_root(self, known: int, weights: np.ndarray, root_len: int) -> None:
            self.known, self.weights, self.root_len = known, weights, root_len
            self.beliefs = {(): (known, weights)}

        def get_all_actions(self, state: S | None = None, history: Any = None) -> list[A]:
            return acts(state.known if state is not None else self.known)

        def sample(self, state: S) -> A:
            return random.choice(self.get_all_actions(state))

        def belief(self, suffix: tuple[Any, ...]) -> tuple[int, np.ndarray]:
            hit = self.beliefs.get(suffix)
            if hit is None:
                k, w = self.belief(suffix[:-1])
                a, z = suffix[-1]
                ga = c.known(k).by_name[a.label]
                o = outcome_of(ga, z.key[0], z.key[1])
                w = progress(w, ga, o, Semantics.PROBABILISTIC)[1]
                hit = (ga.next_known[o], w)
                self.beliefs[suffix] = hit
            return hit

        def sensed(self, state: S, history: Any) -> A:
            suffix = tuple(history)[self.root_len :]
            k, w = self.belief(suffix)
            ckey = (*belief_key(k, w), len(suffix) >= SENSE_STEPS)
            a = self.choice.get(ckey)
            if a is not None:
                return a
            acts(k)
            best = max(decisions[k], key=lambda d: float(w[decision_mask(d)].sum()))
            if (
                float(w[decision_mask(best)].sum()) >= c.confidence - 1e-12
                or len(suffix) >= SENSE_STEPS
            ):
                a = A(best)
            else:
                ks = c.known(k)
                scored = [(_info(ga, w) / max(ga.cost, 1e-9), ga) for ga in ks.actions]
                top = max(scored, key=lambda x: x[0], default=(0.0, None))
                if top[1] is not None and top[0] > 1e-9:
                    a = A(top[1].name)
                else:  # the move to the place with the most informative look per cost
                    moves = [
                        (_info(g2, w) / max(ga.cost + g2.cost, 1e-9), ga)
                        for ga in ks.actions
                        if len(ga.next_known) == 1 and ga.next_known[0] != k
                        for g2 in c.known(ga.next_known[0]).actions
                    ]
                    top = max(moves, key=lambda x: x[0], default=(0.0, None))
                    a = A(top[1].name) if top[1] is not None and top[0] > 1e-9 else A(best)
            self.choice[ckey] = a
            return a

        def rollout(self, state: S, history: Any = None) -> A:
            acts(state.known)
            if self.sense and not state.done:
                return self.sensed(state, history)
            pool = sensing[state.known] if self.no_anchor and not state.done else acts(state.known)
            return random.choice(pool or acts(state.known))

    masks: dict[tuple[str, ...], np.ndarray] = {}

    def decision_mask(d: tuple[str, ...]) -> np.ndarray:
        m = masks.get(d)
        if m is None:
            m = np.array([anchor_correct(c, i, d) for i in range(c.n_worlds)])
            masks[d] = m
        return m

    index: dict[int, dict[tuple[Any, int], int]] = {}

    def outcome_of(ga: GroundAction, obs: tuple[Observation, ...], known: int) -> int:
        table = index.get(id(ga))
        if table is None:
            table = {(z, ga.next_known[o]): o for o, z in enumerate(ga.observations)}
            index[id(ga)] = table
        return table[(obs, known)]

    if rollout not in ROLLOUTS:
        raise ValueError(f"rollout must be one of {', '.join(ROLLOUTS)}, got {rollout!r}")
    policy = P(rollout == "domain", rollout == "sense")
    return pomdp_py, S, Obs, T(), Z(), R(), policy


def run_pouct(
    c: CompiledProblem,
    episodes: list[Episode],
    *,
    budget_s: float,
    rollout: str,
    seed: int,
    exploration: float = 10.0,
    max_depth: int | None = None,
    step_cap: int | None = None,
) -> PouctRun:
    """Run POUCT (``rollout``: one of :data:`ROLLOUTS`) on each episode.

    Every decision gets ``budget_s`` seconds of simulation; the tree is kept
    along the executed branch (``POUCT.update``). The episode's world and
    outcome uniforms are the common random numbers; pomdp_py's own sampling
    uses Python's ``random``, seeded per episode.
    """
    pomdp_py, S, Obs, tm, zm, rm, policy = _build(c, rollout)
    n = c.n_hypotheses
    depth = max_depth if max_depth is not None else min(2 * n + 2, 15)
    cap = step_cap if step_cap is not None else 2 * n + 5
    results: list[EpisodeResult] = []
    dtimes: list[float] = []
    etimes: list[float] = []
    sims: list[int] = []
    for e, ep in enumerate(episodes):
        random.seed(seed * 1_000_003 + e)
        k = c.initial_known
        w = c.prob_prior.copy()
        belief = pomdp_py.Histogram({S(i, k, (), False): float(w[i]) for i in np.flatnonzero(w)})
        agent = pomdp_py.Agent(belief, policy, tm, zm, rm)
        planner = pomdp_py.POUCT(
            max_depth=depth,
            planning_time=budget_s,
            discount_factor=1.0,
            exploration_const=exploration,
            rollout_policy=policy,
        )
        cost, ok, t, steps, etime = 0.0, False, 0, 0, 0.0
        world = ep.world
        while True:
            if steps >= cap:
                cost += WRONG_ANCHOR_PENALTY
                break
            policy.at_root(k, w, len(agent.history))
            t0 = time.perf_counter()
            a = planner.plan(agent)
            dt = time.perf_counter() - t0
            dtimes.append(dt)
            etime += dt
            sims.append(int(planner.last_num_sims))
            steps += 1
            if a.anchor:
                ok = anchor_correct(c, world, a.label)
                cost += 0.0 if ok else WRONG_ANCHOR_PENALTY
                break
            ga = c.known(k).by_name[a.label]
            cost += ga.cost
            o, world = sample_step(ga, world, ep.uniforms[t % len(ep.uniforms)])
            if len(ga.observations) > 1:
                t += 1
            k = ga.next_known[o]
            w = progress(w, ga, o, Semantics.PROBABILISTIC)[1]
            obs = ga.observations[o]
            belief = pomdp_py.Histogram(
                {S(i, k, obs, False): float(w[i]) for i in np.flatnonzero(w > 1e-15)}
            )
            real_o = Obs((obs, k, False))
            agent.update_history(a, real_o)
            try:
                planner.update(agent, a, real_o)
            except Exception:  # the observation was never simulated: start a fresh tree
                agent.tree = None
            agent.set_belief(belief, prior=False)
        results.append(EpisodeResult(cost, ok, steps))
        etimes.append(etime)
    return PouctRun(results, dtimes, etimes, float(np.mean(sims)) if sims else 0.0)
