"""Macro moves (planning.search.Planner's ``macros``): the cheapest route of pure moves, then
one action, as one way on; the same optimum as the search over single actions."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

from experiments.bench import instances as inst
from experiments.bench.episodes import WRONG_ANCHOR_PENALTY
from planning.grounding import CompiledProblem
from planning.parser import load_domain, parse_problem
from planning.reference import reference_plan
from planning.search import Planner

ROOT = Path(__file__).resolve().parents[2]
MARK = (ROOT / "planning" / "problems" / "mark_example.ptl").read_text()


@pytest.fixture(scope="module")
def domain():
    return inst.anchoring_domain()


def _skewed(text: str, rng: np.random.Generator) -> str:
    """``text`` with every distance scaled by a random factor in [0.3, 3] (both ways alike):
    most triangles break, so two moves in a row are often cheaper than one."""
    scale: dict[frozenset[str], float] = {}

    def one(m: re.Match[str]) -> str:
        a, b, v = m.group(1), m.group(2), float(m.group(3))
        f = scale.setdefault(frozenset((a, b)), float(rng.uniform(0.3, 3.0)))
        return f"(distance {a} {b} = {v * f!r})"

    return re.sub(r"\(distance (\S+) (\S+) = ([0-9.e+-]+)\)", one, text)


def _both(c_of, **opts):
    on = Planner(c_of(), **opts).run()
    off = Planner(c_of(), macros=False, **opts).run()
    return on, off


@pytest.mark.parametrize("seed", range(6))
@pytest.mark.parametrize("shape", [(2, 3), (3, 2), (2, 4)])
@pytest.mark.parametrize("metric", [True, False])
def test_macro_moves_find_the_optimum_of_single_moves(domain, seed, shape, metric):
    rng = np.random.default_rng(seed)
    layout = "corridor" if seed % 2 else None
    text = inst.mark_search_text(*shape, rng, prior="random", unit=False, layout=layout)
    if not metric:
        text = _skewed(text, rng)
    p = inst.problem(text, domain)
    on, off = _both(lambda: CompiledProblem(domain, p))
    assert on.unbounded_optimal and off.unbounded_optimal
    assert on.expected_cost == pytest.approx(off.expected_cost, rel=1e-9)
    # the exhaustive reference agrees (its depth: the longest of the two plans)
    ref = reference_plan(CompiledProblem(domain, p), max_depth=max(on.plan.depth, off.plan.depth))
    assert on.expected_cost == pytest.approx(ref.expected_cost, rel=1e-9)


@pytest.mark.parametrize("seed", range(4))
def test_macro_moves_under_noise_keep_the_optimum(domain, seed):
    rng = np.random.default_rng(10 + seed)
    p = inst.problem(inst.mark_search_text(1, 3, rng, prior="random", unit=False), domain)
    noise = inst.noisy_camera(0.2, 0.05 * (seed % 2))

    def c():
        return CompiledProblem(domain, p, noise=noise)

    on, off = _both(c, failure_cost=WRONG_ANCHOR_PENALTY)
    if on.unbounded_optimal and off.unbounded_optimal:
        assert on.objective == pytest.approx(off.objective, rel=1e-9)
    # each is a real plan, no better than what the other proves
    assert on.objective >= off.unbounded_lower_bound - 1e-9
    assert off.objective >= on.unbounded_lower_bound - 1e-9


def test_a_route_of_several_moves_is_printed_move_by_move(domain):
    # r1_1 -> r1_4 costs 5, through r1_2 it costs 2, and the mark is most likely seen from
    # r1_4: the optimum walks r1_1 -> r1_2 -> r1_4 in one stage (tests/planning/test_controls.py)
    text = MARK.replace("(distance r1_1 r1_4 = 1)", "(distance r1_1 r1_4 = 5)")
    text = text.replace("(distance r1_4 r1_1 = 1)", "(distance r1_4 r1_1 = 5)")
    text = text.replace("(h1-r1_4 1 ", "(h1-r1_4 6 ")
    d = load_domain(ROOT / "planning" / "domains" / "anchoring.ptl")
    p = parse_problem(text, domain=d)
    on, off = _both(lambda: CompiledProblem(d, p))
    assert on.expected_cost == pytest.approx(off.expected_cost, rel=1e-12)
    assert on.plan == off.plan
    assert on.plan.actions[:3] == (("move", "r1_2"), ("move", "r1_4"), ("look-at", "pi2"))
    assert on.stats.nodes < off.stats.nodes


def test_macro_moves_only_where_moving_cannot_matter_by_itself(domain):
    rng = np.random.default_rng(0)
    text = inst.mark_search_text(2, 3, rng)
    p = inst.problem(text, domain)
    assert Planner(CompiledProblem(domain, p)).macros
    assert not Planner(CompiledProblem(domain, p), max_depth=8).macros  # a depth counts actions
    goal = ":goal (exists (?x) (nec (anchor g1 = ?x))))"
    assert goal in text
    home = text.replace(goal, ":goal (and (robot-at = r1) (exists (?x) (nec (anchor g1 = ?x)))))")
    c = CompiledProblem(domain, inst.problem(home, domain))  # moving can reach this goal
    assert c.goal_uses_known and not c.decisions_use_known and not Planner(c).macros
    assert Planner(c).run().plan.depth >= 1
