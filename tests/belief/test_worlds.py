"""The planner's compiled belief state (belief/worlds.py)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from belief.worlds import (
    OutcomeTable,
    Semantics,
    Transition,
    WorldTable,
    belief_key,
    condition,
    measure,
    necessity,
    normalize,
)

M = ("mark", ("pi2",))
V = ("mark-visible-from", ("pi2",))


def table() -> WorldTable:
    return WorldTable.from_situations(
        [{M: "t", V: "r1_2"}, {M: "t", V: "r1_3"}, {}],
        [1.0, 1.0, 2.0],
        ["a", "b", "none"],
    )


def test_table_interns_values():
    t = table()
    assert t.n_worlds == 3
    assert t.fluents == (M, V)
    assert t.values[0] == "f"
    assert t.mask(M, "t").tolist() == [True, True, False]
    assert t.mask(M, "f").tolist() == [False, False, True]
    assert t.mask(V, "nowhere").tolist() == [False, False, False]
    assert t.value(2, V) == "f"
    assert t.value(0, ("other", ())) == "f"
    assert t.situation(1) == {M: "t", V: "r1_3"}
    assert t.is_hidden(M)
    assert not t.is_hidden(("robot-at", ()))
    assert not t.matrix.flags.writeable


def test_bad_weights():
    with pytest.raises(ValueError, match="> 0"):
        WorldTable.from_situations([{}, {}], [1.0, 0.0])
    with pytest.raises(ValueError, match="one weight per situation"):
        WorldTable.from_situations([{}], [1.0, 2.0])


def test_measures():
    t = table()
    p = normalize(t.prior, Semantics.PROBABILISTIC)
    assert p.tolist() == [0.25, 0.25, 0.5]
    pi = normalize(t.prior, Semantics.POSSIBILISTIC)
    assert pi.tolist() == [0.5, 0.5, 1.0]
    m = t.mask(M, "t")
    assert measure(p, m, Semantics.PROBABILISTIC) == pytest.approx(0.5)
    assert necessity(p, m, Semantics.PROBABILISTIC) == pytest.approx(0.5)
    assert measure(pi, m, Semantics.POSSIBILISTIC) == pytest.approx(0.5)
    assert necessity(pi, m, Semantics.POSSIBILISTIC) == pytest.approx(0.0)
    assert necessity(pi, ~m, Semantics.POSSIBILISTIC) == pytest.approx(0.5)


def test_split_noise_free_and_noisy():
    t = table()
    w = normalize(t.prior, Semantics.PROBABILISTIC)
    seen = (t.mask(M, "t") & t.mask(V, "r1_2")).astype(float)
    look = OutcomeTable(np.array([seen, 1 - seen]), ("t", "f"))
    assert look.deterministic()
    out = look.split(w, Semantics.PROBABILISTIC)
    assert [(o, round(p, 6)) for o, p, _ in out] == [(0, 0.25), (1, 0.75)]
    assert out[1][2].tolist() == pytest.approx([0.0, 1 / 3, 2 / 3])
    noisy = OutcomeTable(np.array([0.9 * seen + 0.05, 0.95 - 0.9 * seen]), ("t", "f"))
    assert not noisy.deterministic()
    ps = [p for _, p, _ in noisy.split(w, Semantics.PROBABILISTIC)]
    assert sum(ps) == pytest.approx(1.0)
    pi = normalize(t.prior, Semantics.POSSIBILISTIC)
    outp = look.split(pi, Semantics.POSSIBILISTIC)
    assert [p for _, p, _ in outp] == pytest.approx([0.5, 1.0])
    assert outp[0][2].max() == pytest.approx(1.0)


@settings(max_examples=50, deadline=None)
@given(st.lists(st.floats(0.01, 10.0), min_size=2, max_size=8), st.integers(0, 2**16))
def test_condition_is_bayes(weights, seed):
    rng = np.random.default_rng(seed)
    w = normalize(np.asarray(weights), Semantics.PROBABILISTIC)
    lik = rng.uniform(0.0, 1.0, size=w.shape)
    p, post = condition(w, lik, Semantics.PROBABILISTIC)
    assert p == pytest.approx(float((w * lik).sum()))
    if p > 0:
        assert post.sum() == pytest.approx(1.0)
        assert post == pytest.approx(w * lik / p)


def test_belief_key_merges_noise():
    w = np.array([0.5, 0.5, 0.0])
    assert belief_key(3, w) == belief_key(3, w + 1e-15)
    assert belief_key(3, w) != belief_key(4, w)


def test_zero_weights_only_when_allowed():
    with pytest.raises(ValueError, match="> 0"):
        WorldTable.from_situations([{M: "t"}, {}], [1.0, 0.0])
    t = WorldTable.from_situations([{M: "t"}, {}], [1.0, 0.0], allow_zero=True)
    assert t.prior.tolist() == [1.0, 0.0]
    with pytest.raises(ValueError, match="some > 0"):
        WorldTable.from_situations([{M: "t"}, {}], [0.0, 0.0], allow_zero=True)
    with pytest.raises(ValueError, match=">= 0"):
        WorldTable.from_situations([{M: "t"}, {}], [1.0, -1.0], allow_zero=True)


def test_transition_moves_weight_by_sum_or_max_min():
    # world 1 goes to world 0 with 0.8 (possibility 1) and stays with 0.2 (0.25); 0 and 2 stay
    tr = Transition(
        np.array([0, 1, 1, 2]),
        np.array([0, 0, 1, 2]),
        np.array([1.0, 0.8, 0.2, 1.0]),
        np.array([1.0, 1.0, 0.25, 1.0]),
        3,
    )
    w = np.array([0.2, 0.5, 0.3])
    np.testing.assert_allclose(tr.apply(w, Semantics.PROBABILISTIC), [0.6, 0.1, 0.3])
    pi = np.array([0.4, 1.0, 0.7])
    np.testing.assert_allclose(tr.apply(pi, Semantics.POSSIBILISTIC), [1.0, 0.25, 0.7])
    dst, p = tr.successors(1)
    assert dst.tolist() == [0, 1] and p.tolist() == [0.8, 0.2]
    with pytest.raises(ValueError, match="worlds must be in"):
        Transition(np.array([0]), np.array([3]), np.ones(1), np.ones(1), 3)
    with pytest.raises(ValueError, match="as many"):
        Transition(np.array([0, 1]), np.array([0]), np.ones(1), np.ones(1), 3)
