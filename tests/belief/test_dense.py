"""The dense numpy form agrees with the gtsam record on random problems (to 1e-9)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from belief import (
    AnchorBelief,
    BeliefTooLarge,
    DenseBelief,
    InconsistentEvidence,
    ObservationModel,
    Viewpoints,
    belief_from_hypotheses,
    mark_detector,
)
from belief.formula import Fact, disj

from .paper import paper_hset

TOL = 1e-9


def random_problem(rng: np.random.Generator) -> tuple[AnchorBelief, list[ObservationModel]]:
    """1-3 symbols over overlapping candidates, latent marks with visible-from, exclusion."""
    n_pct = int(rng.integers(2, 5))
    places = tuple(f"r{k}" for k in range(int(rng.integers(2, 4))))
    view = Viewpoints(places)
    b = AnchorBelief()
    pids = [f"pi{i}" for i in range(n_pct)]
    n_sym = int(rng.integers(1, 4))
    for s in range(n_sym):
        cands = sorted(rng.choice(pids, size=int(rng.integers(1, n_pct + 1)), replace=False))
        b.add_symbol(f"s{s}", cands, prior=rng.uniform(0.1, 1, len(cands)), p_none=0.1)
    models: list[ObservationModel] = []
    for p in pids:
        if rng.random() < 0.6:
            m = b.declare(("mark", p), ("t", "f"))
            v = b.declare(("mark-visible-from", p), view.hidden_values)
            cpt = np.zeros((2, len(view.hidden_values)))
            cpt[0, :-1] = 1 / len(places)
            cpt[1, -1] = 1
            b.add_factor([m.atom, v.atom], cpt, f"P(vf | mark) of {p}", kind="coupling")
            b.add_factor([m.atom], rng.uniform(0.2, 1, 2), f"prior mark {p}", kind="prior")
            models += [mark_detector(p, place, view) for place in places]
            # tie the mark to one symbol: if s anchors p, p has the mark
            for sym in b.symbols:
                vals = b.registry[("anchor", sym)].values
                if p in vals:
                    t = np.ones((len(vals), 2))
                    t[vals.index(p), 1] = 0.0
                    b.add_factor([("anchor", sym), m.atom], t, f"{sym} = {p} => mark")
                    break
    b.exclude_all()
    for sym in b.symbols:
        vals = b.registry[("anchor", sym)].values
        lik = rng.uniform(0.05, 1.0, len(vals))
        b.add_factor([("anchor", sym)], lik, f"position of {sym}", kind="observation")
        models.append(
            ObservationModel(
                f"unary on {sym}",
                (("anchor", sym),),
                (vals,),
                ("a", "b"),
                np.stack([lik / 2, 1 - lik / 2], axis=1),
            )
        )
    return b, models


def assert_agree(b: AnchorBelief, d: DenseBelief) -> None:
    for a in b.registry.atoms():
        np.testing.assert_allclose(b.marginal(a), d.marginal(a), atol=TOL, rtol=0)


def test_random_problems_agree(rng: np.random.Generator) -> None:
    for _ in range(25):
        b, models = random_problem(rng)
        d = b.to_dense()
        assert_agree(b, d)
        for _ in range(4):
            m = models[int(rng.integers(len(models)))]
            z = int(rng.integers(len(m.outcomes)))
            try:
                b.observe(m, z)
            except InconsistentEvidence:
                with pytest.raises(InconsistentEvidence):
                    d.observe(m, z)
                continue
            d.observe(m, z)
            assert_agree(b, d)
        # MPE / k-best probabilities agree too
        kb, kd = b.k_best(3), d.k_best(3)
        np.testing.assert_allclose([p for p, _ in kb], [p for p, _ in kd], atol=TOL)


@settings(max_examples=15, deadline=None)
@given(seed=st.integers(0, 2**31 - 1))
def test_random_problems_agree_property(seed: int) -> None:
    b, models = random_problem(np.random.default_rng(seed))
    d = b.to_dense()
    m = models[0]
    try:
        b.observe(m, 0)
    except InconsistentEvidence:
        return
    d.observe(m, 0)
    assert_agree(b, d)


def test_compiled_observation_outcomes_and_posterior(rng: np.random.Generator) -> None:
    for _ in range(10):
        b, models = random_problem(rng)
        d = b.to_dense()
        m = models[int(rng.integers(len(models)))]
        c = d.compile(m)
        pz = d.outcome_probabilities(c)
        assert pz.sum() == pytest.approx(1.0)
        for z in range(len(m.outcomes)):
            if pz[z] <= 0:
                continue
            post = d.posterior(c, z)
            b2 = b.copy()
            b2.observe(m, z)
            assert_agree(b2, post)
        # the dense belief itself is unchanged by posterior()
        np.testing.assert_allclose(d.p, b.to_dense().p, atol=TOL)


def test_paper_worlds_and_formula_probability() -> None:
    hs = paper_hset(("r1_2", "r1_3", "r1_4"))
    d = belief_from_hypotheses(hs).to_dense()
    h1 = hs.hypotheses[0].formula
    assert d.probability(h1) == pytest.approx(0.45)
    assert d.probability(disj(h1, hs.hypotheses[1].formula)) == pytest.approx(0.9)
    assert d.probability(Fact(("mark-visible-from", "pi2"), ("r1_2",))) == pytest.approx(0.15)
    ws = d.worlds(order=[f.atom for f in hs.fluents])
    assert [w.to_ptl() for w in ws if w.facts[("anchor", "g1")] == "f"] == [
        "(0.1 (mark pi2 = f) (mark-visible-from pi2 = f) (mark pi4 = f) "
        "(mark-visible-from pi4 = f) (anchor g1 = f))"
    ]
    assert "DenseBelief" in d._repr_markdown_()


def test_dense_too_large() -> None:
    b = AnchorBelief()
    for s in range(4):
        b.add_symbol(f"s{s}", [f"pi{i}" for i in range(60)])
    with pytest.raises(BeliefTooLarge):
        b.to_dense(max_entries=10_000)


def test_dense_update_contradiction_leaves_state() -> None:
    b = AnchorBelief()
    b.add_symbol("g1", ["pi1", "pi2"])
    d = b.to_dense()
    before = d.p.copy()
    with pytest.raises(InconsistentEvidence):
        d.update([("anchor", "g1")], np.zeros(3))
    np.testing.assert_array_equal(d.p, before)


def test_world_arrays_reproduce_dense_updates(rng: np.random.Generator) -> None:
    for _ in range(5):
        b, models = random_problem(rng)
        d = b.to_dense()
        index, p = d.world_arrays()
        assert p.sum() == pytest.approx(1.0)
        m = models[int(rng.integers(len(models)))]
        lik = d.world_likelihoods(m, index)
        assert lik.shape == (len(m.outcomes), len(p))
        pz = lik @ p
        np.testing.assert_allclose(pz, d.outcome_probabilities(m), atol=TOL)
        z = int(np.argmax(pz))
        q = p * lik[z]
        q /= q.sum()
        post = d.posterior(d.compile(m), z)
        np.testing.assert_allclose(np.sort(q[q > 0]), np.sort(post.p[post.p > 0]), atol=TOL)


def test_contradictions_agree_between_gtsam_and_dense(rng: np.random.Generator) -> None:
    """Perfect sensors provoke contradictions: both forms refuse the same observations."""
    n_contradictions = 0
    for _ in range(20):
        b, models = random_problem(rng)
        d = b.to_dense()
        looks = [m for m in models if m.name.startswith("look-at")]
        if not looks:
            continue
        for _ in range(6):
            m = looks[int(rng.integers(len(looks)))]
            sure = ObservationModel(m.name, m.parents, m.parent_values, m.outcomes,
                                    np.round(m.table))  # fmt: skip
            z = int(rng.integers(2))
            try:
                b.observe(sure, z)
            except InconsistentEvidence:
                n_contradictions += 1
                with pytest.raises(InconsistentEvidence):
                    d.observe(sure, z)
                continue
            d.observe(sure, z)
            assert_agree(b, d)
    assert n_contradictions > 0
