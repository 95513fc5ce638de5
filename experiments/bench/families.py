"""The benchmark's instance families (F1-F5 of issue 7, T1 of issue 13), on `bench.instances`.

Every instance is a ``ptl-problem`` for the shipped domain, plus an optional
sensor model (:mod:`belief.sensor_model`) and the ``nec`` confidence.
Noise-free instances use confidence 1 (the paper's certainty goal); noisy
ones use :data:`NOISY_CONFIDENCE`, and their optimum is the optimum within
the planner's depth bound ``2 n + 2``.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass, field
from importlib import resources

import numpy as np

from belief.sensor_model import Accuracy, SensorModel
from belief.worlds import Semantics
from experiments.bench import table1_problems
from experiments.bench.instances import (
    anchoring_domain,
    case1_search_text,
    mark_search_text,
    noisy_camera,
    odor_text,
    problem,
)
from planning.domain import Domain
from planning.grounding import CompiledProblem
from planning.problem import Problem

__all__ = ["NOISY_CONFIDENCE", "Instance", "instances", "paper_example"]

NOISY_CONFIDENCE = 0.9
"""``nec F`` threshold ``P(F) >= 0.9`` on the noisy instances (F3 with confusion, F5)."""


@dataclass(frozen=True)
class Instance:
    """One benchmark instance.

    Attributes
    ----------
    name : str
        Unique, e.g. ``F2-mark-3x4-euclidean-s1``.
    family : str
        ``paper``, ``F1`` ... ``F5``.
    problem : Problem
    noise : SensorModel or None
    confidence : float
    params : dict
        The generator's parameters (K, V, layout, seed, noise rates...).
    paper_scale : bool
        At most 5 candidates with at most 5 places each (issue 13's "paper
        scale": Table 1's largest shape is 4 candidates x 5 places), and the
        problems the recovery loop solves in Table 1 (family T1).
    domain : Domain or None
        The domain the instance is written for, when not the shipped one (T1:
        the recovery domain the loop planned in).
    """

    name: str
    family: str
    problem: Problem
    noise: SensorModel | None
    confidence: float
    params: dict[str, object] = field(default_factory=dict)
    paper_scale: bool = False
    domain: Domain | None = None

    @property
    def n_hypotheses(self) -> int:
        """Number of hypotheses (worlds)."""
        return len(self.problem.hypotheses)

    def compile(self, domain: Domain) -> CompiledProblem:
        """A fresh compiled problem (every planner gets its own, compilation is timed)."""
        return CompiledProblem(
            self.domain or domain,
            self.problem,
            Semantics.PROBABILISTIC,
            self.confidence,
            noise=self.noise,
        )


def _mark_noise(fn: float, fp: float) -> SensorModel | None:
    if fn == 0 and fp == 0:
        return None
    return noisy_camera(fn, fp)


def _odor_noise(acc: float) -> SensorModel | None:
    # the library's e-nose model: 5 substances, errors spread evenly. (A symmetric
    # two-class confusion has no plan: alternating reports cancel, so some branch
    # never reaches the confidence, whatever the depth.)
    return None if acc >= 1.0 else SensorModel.default().perfect().with_(odor=Accuracy(acc, 5))


def paper_example(domain: Domain | None = None) -> Instance:
    """The paper's example (``planning/problems/mark_example.ptl``)."""
    text = (resources.files("planning") / "problems" / "mark_example.ptl").read_text("utf-8")
    return Instance(
        "paper-example", "paper", problem(text, domain), None, 1.0, {"K": 1, "V": 3}, True
    )


def _rng(seed: int, *key: int) -> np.random.Generator:
    return np.random.default_rng(np.random.SeedSequence([seed, *key]))


def instances(quick: bool, seed: int = 0, domain: Domain | None = None) -> Iterator[Instance]:
    """All instances of the run, in a fixed order (the same seed gives the same instances)."""
    d = domain or anchoring_domain()
    yield paper_example(d)
    layouts = ("unit", "euclidean", "corridor")
    seeds = (1,) if quick else (1, 2)
    # F1: the paper's mark search generalized (1 candidate, V places)
    for v in (3, 4) if quick else (3, 4, 6, 8, 12):
        for li, lay in enumerate(layouts[:2] if quick else layouts):
            for s in seeds:
                rng = _rng(seed, 1, v, li, s)
                t = mark_search_text(1, v, rng, prior="random", layout=lay)
                yield Instance(
                    f"F1-mark-1x{v}-{lay}-s{s}",
                    "F1",
                    problem(t, d),
                    None,
                    1.0,
                    {"K": 1, "V": v, "layout": lay, "seed": s},
                    v <= 4,
                )
    # F2: relational ambiguity, incautious and cautious hypothesis sets
    f2 = (
        [(2, 3), (3, 3)]
        if quick
        else [(k, v) for k in (2, 3, 4, 5) for v in (3, 4)]
        + [(4, 5), (5, 5), (6, 4), (7, 4), (8, 4), (8, 6), (8, 8)]
    )
    for k, v in f2:
        big = k * v + 1 > 21
        lays = layouts[:1] if quick else (layouts[:2] if big else layouts)
        for li, lay in enumerate(lays):
            for s in (1,) if (quick or big) else (1, 2, 3):
                rng = _rng(seed, 2, k, v, li, s)
                t = mark_search_text(k, v, rng, prior="random", layout=lay)
                yield Instance(
                    f"F2-mark-{k}x{v}-{lay}-s{s}",
                    "F2",
                    problem(t, d),
                    None,
                    1.0,
                    {"K": k, "V": v, "layout": lay, "seed": s, "hyps": "incautious"},
                    k <= 5 and v <= 5,
                )
    for k, v in [(2, 3)] if quick else [(2, 3), (2, 4), (3, 3)]:
        for li, lay in enumerate(layouts[:1] if quick else layouts[:2]):
            rng = _rng(seed, 3, k, v, li)
            t = mark_search_text(k, v, rng, prior="random", layout=lay, cautious=True)
            yield Instance(
                f"F2-cautious-{k}x{v}-{lay}-s1",
                "F2",
                problem(t, d),
                None,
                1.0,
                {"K": k, "V": v, "layout": lay, "seed": 1, "hyps": "cautious"},
                True,
            )
    # F3: e-nose, odor confusion
    for k in (2, 4) if quick else (2, 3, 4, 5, 6, 8, 10):
        for acc in (1.0, 0.85) if quick else (1.0, 0.95, 0.85, 0.75):
            for li, lay in enumerate(layouts[:1] if quick else layouts[:2]):
                rng = _rng(seed, 4, k, li)
                t = odor_text(k, rng, prior="random", layout=lay)
                yield Instance(
                    f"F3-odor-{k}-acc{acc:g}-{lay}",
                    "F3",
                    problem(t, d),
                    _odor_noise(acc),
                    1.0 if acc >= 1.0 else NOISY_CONFIDENCE,
                    {"K": k, "layout": lay, "odor_accuracy": acc},
                    k <= 5,
                )
    # F4: case 1, searching for an unseen secondary object
    for v in (3,) if quick else (3, 4, 6, 8):
        for li, lay in enumerate(layouts[:1] if quick else layouts):
            rng = _rng(seed, 5, v, li)
            t = case1_search_text(v, rng, prior="random", layout=lay)
            yield Instance(
                f"F4-case1-{v}-{lay}",
                "F4",
                problem(t, d),
                None,
                1.0,
                {"K": 2, "V": v, "layout": lay},
                v <= 4,
            )
    # F5: noise sweeps (camera false negatives / false positives) of F1 and F2
    sweep = (
        [(1, 3, 0.2, 0.05)]
        if quick
        else [
            (1, v, fn, fp) for v in (3, 4, 6) for fn in (0.05, 0.1, 0.2, 0.3) for fp in (0.0, 0.05)
        ]
        + [(2, 3, fn, fp) for fn in (0.1, 0.2) for fp in (0.0, 0.05)]
    )
    for k, v, fn, fp in sweep:
        rng = _rng(seed, 6, k, v)
        t = mark_search_text(k, v, rng, prior="uniform", layout="unit")
        yield Instance(
            f"F5-mark-{k}x{v}-fn{fn:g}-fp{fp:g}",
            "F5",
            problem(t, d),
            _mark_noise(fn, fp),
            NOISY_CONFIDENCE,
            {"K": k, "V": v, "layout": "unit", "fn": fn, "fp": fp},
            v <= 5,
        )
    # T1: the problems the recovery loop plans in Table 1 row b4 (experiments/bench/data)
    t1_domain, t1 = table1_problems.load()
    t1s = list(t1)
    if quick:  # the smallest one
        t1s = [min(t1s, key=lambda np_: len(np_[1].hypotheses))]
    for name, prob in t1s:
        yield Instance(
            f"T1-{name}", "T1", prob, None, 1.0, {"layout": "simulator"}, True, t1_domain
        )
