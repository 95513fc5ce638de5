"""The gtsam belief record: factors, sensor models, queries, and the bad-evidence paths."""

from __future__ import annotations

import itertools
import pickle

import gtsam
import numpy as np
import pytest

from anchoring import AnchoringError, Percept, find_situation, parse_description
from belief import (
    AnchorBelief,
    BeliefError,
    ConfusionModel,
    InconsistentEvidence,
    KeyRegistry,
    UnknownFluentError,
    Viewpoints,
    belief_from_hypotheses,
    color_confusion,
    enose,
    formulate,
    mark_detector,
    object_detector,
    shape_confusion,
    structure_layout,
)
from belief.formula import Fact, conj

from .paper import paper_hset

PLACES = ("r1_2", "r1_3", "r1_4")
VIEW = Viewpoints(PLACES)


def paper_belief(**kw):
    hs = paper_hset(VIEW, **kw)
    return hs, belief_from_hypotheses(hs)


def test_belief_worlds_equal_hypothesis_worlds() -> None:
    hs, b = paper_belief()
    assert structure_layout(hs) == "decomposed"
    d = b.to_dense()
    got = {tuple(sorted(w.facts.items())): w.weight for w in d.worlds()}
    want = {tuple(sorted(w.facts.items())): w.weight for w in hs.worlds()}
    assert got.keys() == want.keys()
    for k in want:
        assert got[k] == pytest.approx(want[k], abs=1e-12)
    joint = belief_from_hypotheses(hs, layout="joint")
    for a in b.registry.atoms():
        np.testing.assert_allclose(joint.marginal(a), b.marginal(a), atol=1e-12)


def test_paper_plan_observations() -> None:
    """The paper's plan: look at pi2 from r1_2, r1_3, r1_4; the mark at the third."""
    _, b = paper_belief()
    a = ("anchor", "g1")
    before = b.anchor_marginal("g1")
    b.observe(mark_detector("pi2", "r1_2", VIEW), "f")
    after1 = b.anchor_marginal("g1")
    assert after1["pi1"] < before["pi1"]
    b.observe(mark_detector("pi2", "r1_3", VIEW), "f")
    b.observe(mark_detector("pi2", "r1_4", VIEW), "t")
    post = b.marginal(a)
    assert post[0] > 0.9
    assert b.marginal_dict(("mark-visible-from", "pi2"))["r1_4"] > 0.9
    assert b.mpe()[a] == "pi1"
    assert len(b.evidence[-1].provenance) == 3  # three looks at pi2, one merged record


def test_repeated_looks_are_not_double_counted() -> None:
    """Looking twice from the same place cannot beat the sensor's own reliability."""
    _, b = paper_belief()
    m = mark_detector("pi2", "r1_2", VIEW, p_det=0.9, p_fa=0.02)
    for _ in range(30):
        b.observe(m, "f")
    # the mark may still be on pi2, visible from r1_3 or r1_4: pi1 keeps most of its mass
    p = b.anchor_marginal("g1")
    assert p["pi1"] > 0.3
    assert b.marginal_dict(("mark-visible-from", "pi2"))["r1_2"] < 1e-20


def test_sensor_model_matches_gtsam_conditional_likelihood() -> None:
    _, b = paper_belief()
    m = mark_detector("pi2", "r1_3", VIEW)
    cond = m.conditional(b.registry, z_key=999)
    var = b.registry[("mark-visible-from", "pi2")]
    for z in range(2):
        f = cond.likelihood(z)
        for i in range(var.cardinality):
            dv = gtsam.DiscreteValues()
            dv[var.key] = i
            assert f(dv) == pytest.approx(m.likelihood(z)[i])


def test_enose_confusion_and_other() -> None:
    nose = enose(("ethanol", "water", "acetone"), accuracy=0.9)
    m = nose.model_for("pi1", ("ethanol", "other"))
    np.testing.assert_allclose(m.table[0], [0.9, 0.05, 0.05])
    np.testing.assert_allclose(m.table[1], [0.05, 0.475, 0.475])
    with pytest.raises(BeliefError):
        ConfusionModel("odor", ("a", "b"), np.eye(3))


def test_odor_find_experiment_a() -> None:
    d = parse_description("(and (shape c1 = cup) (color c1 = green) (odor c1 = ethanol))")
    ps = [Percept(f"pi{i}", properties={"shape": "cup", "color": "green"}) for i in (1, 2, 3)]
    classes = ("ethanol", "water", "acetone")
    hs = formulate(find_situation(d, ps), domains={"odor": classes})
    b = belief_from_hypotheses(hs)
    nose = enose(classes)
    b.observe(nose.model_for("pi1", classes), "water")
    b.observe(nose.model_for("pi2", classes), "ethanol")
    b.observe(nose.model_for("pi2", classes), "ethanol")
    p = b.anchor_marginal("c1")
    assert max(p, key=p.__getitem__) == "pi2"
    assert p["pi2"] > 0.9


def test_exclusion_between_symbols() -> None:
    b = AnchorBelief()
    b.add_symbol("a", ["pi1", "pi2"], prior=[0.9, 0.1])
    b.add_symbol("b", ["pi1", "pi2"], prior=[0.9, 0.1])
    b.exclude_all()
    d = b.to_dense()
    both = conj(Fact(("anchor", "a"), ("pi1",)), Fact(("anchor", "b"), ("pi1",)))
    assert d.probability(both) == 0.0
    assert b.probability(both) == 0.0
    np.testing.assert_allclose(b.marginal(("anchor", "a")), d.marginal(("anchor", "a")), atol=1e-12)


def test_k_best_matches_dense() -> None:
    _, b = paper_belief(cautious=True)
    b.observe(mark_detector("pi2", "r1_2", VIEW), "f")
    kb = b.k_best(6)
    db = b.to_dense().k_best(6)
    np.testing.assert_allclose([p for p, _ in kb], [p for p, _ in db], atol=1e-12)
    assert sum(p for p, _ in b.k_best(100)) == pytest.approx(1.0)


def test_strict_contradiction_raises_and_leaves_belief_unchanged() -> None:
    b = AnchorBelief()
    b.add_symbol("g1", ["pi1"], p_none=0.1)
    b.add_anchor_likelihood("g1", {"pi1": 1.0, "f": 0.0}, "position: only pi1 possible")
    before = b.marginal(("anchor", "g1"))
    n = len(b.evidence)
    with pytest.raises(InconsistentEvidence) as err:
        b.add_factor([("anchor", "g1")], [0.0, 1.0], "pi1 ruled out", kind="observation",
                     strict=True)  # fmt: skip
    assert isinstance(err.value, AnchoringError)
    assert "pi1 ruled out" in err.value.provenance
    assert len(b.evidence) == n
    np.testing.assert_array_equal(b.marginal(("anchor", "g1")), before)
    assert b.consistent


def test_non_strict_contradiction_gives_explicit_state() -> None:
    b = AnchorBelief()
    b.add_symbol("g1", ["pi1", "pi2"])
    b.add_factor([("anchor", "g1")], [1.0, 0.0, 0.0], "only pi1", kind="observation")
    b.add_factor([("anchor", "g1")], [0.0, 1.0, 0.0], "only pi2", kind="observation")
    assert not b.consistent
    assert "no hypothesis is consistent" in b.table()
    for query in (lambda: b.marginal(("anchor", "g1")), b.mpe, lambda: b.k_best(2)):
        with pytest.raises(InconsistentEvidence):
            query()
    with pytest.raises(InconsistentEvidence):
        b.to_dense()


def test_all_zero_likelihood_observation() -> None:
    b = AnchorBelief()
    b.add_symbol("g1", ["pi1"])
    with pytest.raises(InconsistentEvidence):
        b.add_factor([("anchor", "g1")], [0.0, 0.0], "nothing", strict=True)
    assert b.consistent


def test_contradictory_mark_evidence_from_perfect_sensor() -> None:
    _, b = paper_belief()
    perfect = {"p_det": 1.0, "p_fa": 0.0}
    b.observe(mark_detector("pi2", "r1_2", VIEW, **perfect), "t")
    with pytest.raises(InconsistentEvidence):
        b.observe(mark_detector("pi2", "r1_2", VIEW, **perfect), "f")
    assert b.anchor_marginal("g1")["pi1"] == pytest.approx(1.0)


def test_many_observations_do_not_underflow() -> None:
    b = AnchorBelief()
    b.add_symbol("s", ["pi1", "pi2"])
    for _ in range(400):
        b.add_factor([("anchor", "s")], [1e-3, 2e-3, 1e-3], "weak", kind="observation")
    p = b.marginal(("anchor", "s"))
    assert np.all(np.isfinite(p))
    assert p[1] == pytest.approx(1.0)


def test_registry_rejects_second_cardinality() -> None:
    r = KeyRegistry()
    r.declare(("mark", "pi2"), ("t", "f"))
    with pytest.raises(BeliefError, match="already declared"):
        r.declare(("mark", "pi2"), ("t", "f", "x"))
    with pytest.raises(UnknownFluentError):
        r[("odor", "pi1")]


def test_copy_and_pickle_are_independent() -> None:
    _, b = paper_belief()
    c = b.copy()
    c.observe(mark_detector("pi2", "r1_2", VIEW), "t")
    assert b.anchor_marginal("g1")["pi1"] == pytest.approx(0.45)
    p = pickle.loads(pickle.dumps(c))
    np.testing.assert_allclose(p.marginal(("anchor", "g1")), c.marginal(("anchor", "g1")))


def test_observation_domain_mismatch_is_reported() -> None:
    _, b = paper_belief()
    other = Viewpoints(("r9_1", "r9_2"))
    with pytest.raises(BeliefError, match="domain"):
        b.observe(mark_detector("pi2", "r9_1", other), "t")


def test_case_one_search_belief() -> None:
    d = parse_description("(and (shape g1 = garbage-can))")
    hs = formulate(find_situation(d, []), viewpoints=PLACES)
    b = belief_from_hypotheses(hs)
    b.observe(object_detector("g1", "r1_2", PLACES), "f")
    b.observe(object_detector("g1", "r1_3", PLACES), "t")
    assert b.marginal_dict(("visible-from", "g1"))["r1_3"] > 0.9


def test_markdown_and_repr() -> None:
    _, b = paper_belief()
    assert "(anchor g1)" in b._repr_markdown_()
    assert "consistent" in repr(b)


def test_brute_force_marginal(rng: np.random.Generator) -> None:
    b = AnchorBelief()
    b.declare(("x",), ("a", "b", "c"))
    b.declare(("y",), ("t", "f"))
    t1, t2 = rng.random((3, 2)), rng.random(3)
    b.add_factor([("x",), ("y",)], t1, "t1")
    b.add_factor([("x",)], t2, "t2")
    joint = t1 * t2[:, None]
    joint /= joint.sum()
    np.testing.assert_allclose(b.marginal(("x",)), joint.sum(1), atol=1e-12)
    np.testing.assert_allclose(b.marginal(("y",)), joint.sum(0), atol=1e-12)
    best = max(itertools.product(range(3), range(2)), key=lambda ij: joint[ij])
    mpe = b.mpe()
    assert (mpe[("x",)], mpe[("y",)]) == (("a", "b", "c")[best[0]], ("t", "f")[best[1]])


def test_observe_uses_gtsam_likelihood_values() -> None:
    _, b = paper_belief()
    m = mark_detector("pi2", "r1_3", VIEW)
    np.testing.assert_allclose(m.gtsam_likelihood(b.registry, "t"), m.likelihood("t"))
    b.observe(m, "t")
    e = b.evidence[-1]
    np.testing.assert_allclose(e.table, m.likelihood("t") / m.likelihood("t").max())
    assert e.kind == "observation"
    assert b.decided("g1", 0.99) is None
    assert b.decided("g1", 0.5) == "pi1"


def test_color_and_shape_confusion_on_latent_color() -> None:
    d = parse_description("(and (shape c1 = cup) (color c1 = green))")
    ps = [Percept("pi1", properties={"shape": "cup"}), Percept("pi2", properties={"shape": "cup"})]
    colors = ("green", "olive", "red")
    hs = formulate(find_situation(d, ps), domains={"color": colors})
    b = belief_from_hypotheses(hs)
    cam = color_confusion(colors)
    np.testing.assert_allclose(cam.matrix.sum(axis=1), 1.0)
    b.observe(cam.model_for("pi1", colors), "red")
    b.observe(cam.model_for("pi2", colors), "green")
    p = b.anchor_marginal("c1")
    assert p["pi2"] > 0.8
    assert shape_confusion(("cup", "can")).matrix[0, 0] == pytest.approx(0.9)


def test_bad_factor_tables_are_typed_errors() -> None:
    b = AnchorBelief()
    b.add_symbol("g1", ["pi1"])
    with pytest.raises(BeliefError, match="entries"):
        b.add_factor([("anchor", "g1")], [1.0, 2.0, 3.0], "too long")
    with pytest.raises(BeliefError, match="finite"):
        b.add_factor([("anchor", "g1")], [np.nan, 1.0], "nan")
    with pytest.raises(BeliefError, match="finite"):
        b.add_factor([("anchor", "g1")], [-1.0, 1.0], "negative")
    with pytest.raises(BeliefError):
        b.add_symbol("g2", ["pi1"], p_none=0.0)
    with pytest.raises(BeliefError, match="'f'"):
        b.add_anchor_likelihood("g1", {"pi1": 1.0}, "no f")
