"""Printing plans in the paper's form and parsing them back."""

from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from belief.observation import Observation
from planning.errors import PlanningParseError
from planning.plan import Branch, ConditionalPlan
from planning.plan_text import format_plan, parse_plan

from .conftest import PAPER_PLAN

names = st.sampled_from(["r1_2", "pi2", "g1", "f", "x-y"])
actions = st.tuples(st.sampled_from(["move", "look-at", "anchor"]), names).map(tuple)
observations = st.builds(
    Observation,
    st.sampled_from(["mark!", "seen!", "near!", "touching!"]),
    st.lists(names, max_size=2).map(tuple),
    st.sampled_from(["t", "f", "pi1", "other"]),
)


def plans(depth: int) -> st.SearchStrategy[ConditionalPlan]:
    leaf = st.builds(
        lambda a, o: ConditionalPlan(tuple(a), (), o),
        st.lists(actions, max_size=3),
        st.sampled_from(["success", "fail"]),
    )
    if depth == 0:
        return leaf
    branch = st.builds(
        lambda a, bs: ConditionalPlan(tuple(a), tuple(bs), None),
        st.lists(actions, min_size=1, max_size=3),
        st.lists(
            st.builds(
                lambda o, p: Branch(tuple(o), p),
                st.lists(observations, min_size=1, max_size=2),
                plans(depth - 1),
            ),
            min_size=1,
            max_size=3,
        ),
    )
    return st.one_of(leaf, branch)


@settings(max_examples=60, deadline=None)
@given(plans(3))
def test_round_trip(p):
    assert parse_plan(format_plan(p)) == p
    assert parse_plan(format_plan(p, pretty=False)) == p
    assert p.count_nodes() == sum(1 for _ in p) + p.count_leaves()


def test_paper_plan_structure():
    p = parse_plan(PAPER_PLAN)
    assert p.actions == (("move", "r1_2"), ("look-at", "pi2"))
    mark = [Observation("mark!", ("pi2",), v) for v in "ft"]
    assert [b.observations for b in p.branches] == [(mark[0],), (mark[1],)]
    assert len(list(p)) == 10
    assert [leaf.outcome for _, leaf in p.leaves()] == ["success", "fail", "success", "success"]
    assert str(p).startswith("((move r1_2) (look-at pi2) (cond ((mark! pi2 = f) (move r1_3)")
    # equality ignores the metrics the planner attaches
    assert p.with_metrics(4.5, 1.0) == p


def test_leaf_only_plan():
    p = ConditionalPlan((("anchor", "g1", "pi1"),), (), "success")
    assert format_plan(p) == "((anchor g1 pi1) :success)"
    assert format_plan(ConditionalPlan()) == "(:success)"
    assert parse_plan("(:fail)") == ConditionalPlan((), (), "fail")


@pytest.mark.parametrize(
    ("clause", "column", "message"),
    [
        ("((mark! pi2 = t u) :success)", 13, r"expected an observation \(name args = value\)$"),
        ("((mark! pi2 =) :success)", 13, r"expected an observation \(name args = value\)$"),
        ("((= t) :success)", 13, r"expected an observation \(name args = value\)$"),
        ("((seen! = b1 = t) :success)", 13, r"expected an observation \(name args = value\)$"),
        ("((mark! (pi2) = t) :success)", 20, "of atoms"),
        ('((mark! "p i" = t) :success)', 13, "'p i' is not an atom"),
    ],
)
def test_malformed_observations_are_positioned_errors(clause, column, message):
    with pytest.raises(PlanningParseError, match=message) as ei:
        parse_plan(f"((a) (cond {clause}))", "plan.txt")
    assert (ei.value.source, ei.value.line, ei.value.column) == ("plan.txt", 1, column)


def test_a_zero_ary_observation_reads_back():
    p = parse_plan("((a) (cond ((door! = open) :success) ((door! = shut) :fail)))")
    assert p.branches[0].observations == (Observation("door!", (), "open"),)
    assert str(p) == "((a) (cond ((door! = open) :success) ((door! = shut) :fail)))"
