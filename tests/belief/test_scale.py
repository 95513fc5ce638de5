"""Scale (issue 12.5): many accumulated percepts never make a dense joint over all of them.

With fresh percept ids per look (a real detector) every look adds candidates; a
missing related object (setup c1's hidden ball) is related to every one of
them, and its ``visible-from`` conditional was a dense table over ``2**n``
parent values (numpy's 64-dimension limit at 65 candidates).
"""

from __future__ import annotations

import time

import numpy as np
import pytest

import belief.construct as construct
from anchoring import Percept, find_situation, parse_description
from belief import Viewpoints, belief_from_hypotheses, formulate, object_detector
from belief.observation import Observation
from belief.record import BeliefRecord
from belief.sensor_model import SensorModel

PLACES = ("r1_2", "r1_3", "r1_4")
NEAR_HIDDEN = (
    "(and (shape g1 = garbage-can) (color g1 = green) (near g1 b1 = t) (shape b1 = ball) "
    "(color b1 = red))"
)


def looks(n_candidates: int, n_looks: int, rng: np.random.Generator) -> list[Percept]:
    """``n_candidates`` green cans seen over ``n_looks`` looks, fresh ids in every look."""
    out = []
    for k in range(n_candidates):
        look = k % n_looks
        xy = rng.uniform(0.0, 5.0, 2)
        out.append(
            Percept(
                f"pi{k % 3 + 1}-{look}",
                properties={"shape": "garbage-can", "color": "green"},
                position=xy,
                viewpoint=PLACES[look % len(PLACES)],
                time=float(look),
            )
        )
    ids = [p.id for p in out]
    for k, p in enumerate(out):  # disambiguate the ids reused within one look
        if ids.count(p.id) > 1:
            out[k] = Percept(f"{p.id}.{k}", p.modality, p.properties, p.position,
                             p.covariance, p.unobserved, p.viewpoint, p.time)  # fmt: skip
    return out


def test_fifty_candidates_over_twenty_looks_no_dense_joint() -> None:
    rng = np.random.default_rng(0)
    ps = looks(50, 20, rng)
    assert len({p.id for p in ps}) == 50
    t0 = time.perf_counter()
    situation = find_situation(parse_description(NEAR_HIDDEN), ps)
    assert len(situation.candidates) == 50
    hs = formulate(situation, viewpoints=PLACES)
    (vis,) = [c for c in hs.couplings if c.child == ("visible-from", "b1")]
    assert len(vis.parents) == 50 and vis.any_of == 0
    assert vis.table.shape == (2, len(PLACES) + 1)  # two rows, not 2**50
    b = belief_from_hypotheses(hs)
    assert all(e.table.size <= 1 << 12 for e in b._evidence)
    record = BeliefRecord(hs, PLACES, SensorModel.default())
    for place in PLACES[:2]:
        record.observe([Observation("seen!", ("b1",), "f")], place)
    p_anchor = record.belief.anchor_marginal("g1")
    assert sum(p_anchor.values()) == pytest.approx(1.0)
    assert record.anchor_probability("g1", "f") is not None
    assert time.perf_counter() - t0 < 5.0


@pytest.mark.parametrize("n", [2, 3, 5])
def test_any_of_chain_is_the_dense_conditional(n: int, monkeypatch: pytest.MonkeyPatch) -> None:
    """The chain of "some parent so far" fluents gives the marginals the dense table gives."""
    d = parse_description(NEAR_HIDDEN)
    ps = [
        Percept(
            f"pi{k}", properties={"shape": "garbage-can", "color": "green"}, position=[2.0 * k, 0.0]
        )
        for k in range(n)
    ]
    hs = formulate(find_situation(d, ps), viewpoints=Viewpoints(PLACES))
    dense = belief_from_hypotheses(hs)
    monkeypatch.setattr(construct, "_MAX_DENSE_PARENTS", 1)
    chain = belief_from_hypotheses(hs)
    assert len(chain.registry.atoms()) == len(dense.registry.atoms()) + n - 1
    for b in (dense, chain):
        b.observe(object_detector("b1", "r1_2", PLACES), "f")
        b.observe(object_detector("b1", "r1_3", PLACES), "t")
    for atom in dense.registry.atoms():
        np.testing.assert_allclose(chain.marginal(atom), dense.marginal(atom), atol=1e-9)
