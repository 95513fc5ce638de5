"""The gtsam record's posterior over a compiled problem's worlds (issue 12.4): gtsam's
evaluation of the graph's product at each world, against hand computations."""

from __future__ import annotations

import numpy as np
import pytest

import belief.construct as construct
from anchoring import Percept, find_situation, parse_description
from belief import BeliefError, InconsistentEvidence, Viewpoints, formulate
from belief.observation import Observation
from belief.record import BeliefRecord, same_names
from belief.sensor_model import Detection, SensorModel
from belief.worlds import WorldTable

from .paper import paper_hset

PLACES = ("r1_2", "r1_3", "r1_4")
MODEL = SensorModel.default().with_(mark=Detection(0.9, 0.05))


def table_of(record: BeliefRecord) -> WorldTable:
    """The record's worlds as a compiled problem's table (same fluent names)."""
    worlds = record.worlds
    return WorldTable.from_situations(
        [same_names(w.facts) for w in worlds], [w.weight for w in worlds]
    )


def look(record: BeliefRecord, ball: str, place: str, seen: bool) -> None:
    record.observe([Observation("mark!", (ball,), "t" if seen else "f")], place)


def test_world_weights_are_the_hand_computed_posterior() -> None:
    """The paper's example: worlds (pi2's mark visible from r1_2, r1_3, r1_4), (pi4's from
    r1_2, r1_3, r1_4), no match; priors 0.15 x 6 and 0.1; detection 0.9, false mark 0.05."""
    record = BeliefRecord(paper_hset(), PLACES, MODEL)
    table = table_of(record)
    assert [w.facts[("mark-visible-from", "pi2")] for w in record.worlds[:3]] == list(PLACES)
    assert [w.facts[("mark-visible-from", "pi4")] for w in record.worlds[3:6]] == list(PLACES)
    prior = np.array([0.15] * 6 + [0.1])
    np.testing.assert_allclose(record.world_weights(table), prior, atol=1e-12)

    look(record, "pi2", "r1_2", seen=False)  # a miss where pi2's mark faces r1_2, else no mark
    look(record, "pi4", "r1_3", seen=True)  # a mark where pi4's faces r1_3, else a false one
    miss = np.array([0.1, 0.95, 0.95, 0.95, 0.95, 0.95, 0.95])
    mark = np.array([0.05, 0.05, 0.05, 0.05, 0.9, 0.05, 0.05])
    hand = prior * miss * mark / (prior * miss * mark).sum()
    w = record.world_weights(table)
    np.testing.assert_allclose(w, hand, atol=1e-12)
    assert record.entered == 2
    p_pi3 = hand[3:6].sum()
    assert record.anchor_probability("g1", "pi3") == pytest.approx(p_pi3, abs=1e-12)
    assert record.belief.anchor_marginal("g1")["pi3"] == pytest.approx(p_pi3, abs=1e-12)
    assert record.anchor_probability("g1", "f") == pytest.approx(hand[6], abs=1e-12)


def test_a_fluent_the_record_does_not_hold_is_shared_as_the_prior_shares_it() -> None:
    """Worlds that differ only in a fluent the record has no variable for share the record's
    mass of their common world by the table's prior; a world of prior 0 (reached by an
    effect only) gets none."""
    record = BeliefRecord(paper_hset(), PLACES, MODEL)
    worlds = [same_names(w.facts) for w in record.worlds]
    turned = ("turned", ("pi2",))
    situations = [*worlds, {**worlds[0], turned: "t"}, {**worlds[1], turned: "t"}]
    weights = [0.1, *([0.15] * 5), 0.1, 0.05, 0.0]
    table = WorldTable.from_situations(situations, weights, allow_zero=True)
    look(record, "pi2", "r1_3", seen=True)
    alone = record.world_weights(table_of(record))
    w = record.world_weights(table)
    assert w.sum() == pytest.approx(1.0)
    np.testing.assert_allclose(w[[0, 7]], alone[0] * np.array([2, 1]) / 3, atol=1e-12)
    np.testing.assert_allclose(w[1:7], alone[1:], atol=1e-12)
    assert w[8] == 0.0


def test_the_perfect_model_zeros_worlds_and_a_contradiction_leaves_the_record_unchanged() -> None:
    """Zero likelihoods (the paper's trusted observations) are evaluated, never eliminated."""
    record = BeliefRecord(paper_hset(), PLACES, MODEL.perfect())
    table = table_of(record)
    look(record, "pi2", "r1_3", seen=True)
    np.testing.assert_array_equal(record.world_weights(table), [0, 1, 0, 0, 0, 0, 0])
    assert record.anchor_probability("g1", "pi1") == 1.0
    with pytest.raises(InconsistentEvidence, match="rules out every hypothesis"):
        look(record, "pi2", "r1_3", seen=False)
    assert record.entered == 1
    np.testing.assert_array_equal(record.world_weights(table), [0, 1, 0, 0, 0, 0, 0])


def test_a_table_of_other_hypotheses_and_a_stale_record_are_errors() -> None:
    record = BeliefRecord(paper_hset(), PLACES, MODEL)
    worlds = record.worlds
    fewer = WorldTable.from_situations(
        [same_names(w.facts) for w in worlds[1:]], [w.weight for w in worlds[1:]]
    )
    with pytest.raises(BeliefError, match="is not a world of the table"):
        record.world_weights(fewer)
    other = WorldTable.from_situations([{("mark", ("pi9",)): "t"}], [1.0])
    with pytest.raises(BeliefError, match="the table has no fluent"):
        record.world_weights(other)
    record.moved("(rotate pi2)")
    assert record.anchor_probability("g1", "pi1") is None
    with pytest.raises(BeliefError, match=r"no longer decides: \(rotate pi2\) changed"):
        record.world_weights(table_of(record))
    look(record, "pi2", "r1_3", seen=True)  # not entered once stale
    assert record.entered == 0


def test_chain_fluents_of_many_candidates_are_completed_in_each_world(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """A missing object related to many candidates is a chain of "some parent so far"
    fluents in the record; each world gets their values, and the posterior is the dense
    conditional's."""
    d = parse_description(
        "(and (shape g1 = garbage-can) (color g1 = green) (near g1 b1 = t) (shape b1 = ball))"
    )
    green = {"shape": "garbage-can", "color": "green"}
    ps = [Percept(f"pi{k}", properties=green, position=[2.0 * k, 0.0]) for k in range(4)]
    hs = formulate(find_situation(d, ps), viewpoints=Viewpoints(PLACES))
    records = [BeliefRecord(hs, PLACES, MODEL)]
    monkeypatch.setattr(construct, "_MAX_DENSE_PARENTS", 1)
    records.append(BeliefRecord(hs, PLACES, MODEL))
    dense, chain = records
    assert len(chain.belief.registry) == len(dense.belief.registry) + 3
    for r in records:
        r.observe([Observation("seen!", ("b1",), "f")], "r1_2")
        r.observe([Observation("seen!", ("b1",), "t")], "r1_3")
    np.testing.assert_allclose(chain.world_masses(), dense.world_masses(), atol=1e-12)
    table = table_of(dense)
    np.testing.assert_allclose(chain.world_weights(table), dense.world_weights(table), atol=1e-12)
    p = chain.belief.anchor_marginal("g1")  # gtsam's sum-product over the chain
    for x, q in p.items():
        assert chain.anchor_probability("g1", x) == pytest.approx(q, abs=1e-9)
