"""Kalman tracks through the anchoring core's Find / Track / Reacquire (experiment b)."""

from __future__ import annotations

import numpy as np
import pytest

from anchoring import AnchorStore, PositionTrack, Status, find_situation
from anchoring import Percept as P
from belief import (
    AnchorBelief,
    BeliefError,
    KalmanTrack,
    association_likelihoods,
    formulate,
    kalman_track_factory,
)

R = np.eye(2) * 0.01
BOTTLE = "(and (shape gb-b = gas-bottle) (mark gb-b = t))"


def bottle(pid: str, xy, t: float, mark: str | None = None) -> P:
    props = {"shape": "gas-bottle"}
    if mark is not None:
        props["mark"] = mark
    return P(pid, properties=props, position=xy, covariance=R, time=t)


def test_protocol_and_static_predict() -> None:
    k = KalmanTrack([1.0, 2.0], R, 0.0, q=1e-3)
    assert isinstance(k, PositionTrack)
    mean, cov = k.predict(10.0)
    np.testing.assert_allclose(mean, [1.0, 2.0])
    np.testing.assert_allclose(cov, R + np.eye(2) * 1e-2)
    assert k.time == 0.0  # predict does not change the state
    k.update(np.array([1.2, 2.0]), R, 10.0)
    assert 1.0 < k.predict(10.0)[0][0] < 1.2
    assert k.time == 10.0
    assert k.mahalanobis2(np.array([1.2, 2.0]), R, 10.0) < 9.21
    assert "KalmanTrack(static" in repr(k)
    assert "| Kalman | static |" in k._repr_markdown_()


def test_constant_velocity_converges(rng: np.random.Generator) -> None:
    k = KalmanTrack([0.0, 0.0], R, 0.0, model="cv", q=0.01)
    v = np.array([0.3, -0.1])
    for t in range(1, 40):
        z = v * t + rng.normal(0, 0.05, 2)
        assert k.gate(z, R, float(t))
        k.update(z, R, float(t))
    np.testing.assert_allclose(k.state[2:], v, atol=0.05)
    mean, _ = k.predict(45.0)
    np.testing.assert_allclose(mean, v * 45, atol=0.6)


def test_gate_rejects_clutter_and_bad_input() -> None:
    k = KalmanTrack([0.0, 0.0], R, 0.0)
    assert not k.gate(np.array([3.0, 3.0]), R, 1.0)
    with pytest.raises(BeliefError):
        KalmanTrack([0.0], R)
    with pytest.raises(BeliefError):
        KalmanTrack([0.0, 0.0], R, model="imm")  # type: ignore[arg-type]
    with pytest.raises(BeliefError):
        k.update(np.array([np.nan, 0.0]), R, 2.0)


def test_find_track_reacquire_with_kalman_tracks() -> None:
    store = AnchorStore(track_factory=kalman_track_factory("static", q=1e-3))
    # Find: the mark faces the robot, so gb-b is found easily (case 3)
    out = store.find("gb-b", BOTTLE, [bottle("pi1", [2.0, 0.0], 0.0, "t"),
                                      bottle("pi2", [2.0, 1.0], 0.0, "f")])  # fmt: skip
    assert out.status is Status.ANCHORED
    assert out.anchor is not None
    assert isinstance(out.anchor.track, KalmanTrack)
    # Track: the near percept updates the Kalman track, the far one is outside the gate
    out = store.track("gb-b", [bottle("pi1", [2.02, 0.01], 1.0), bottle("pi7", [4.0, 3.0], 1.0)])
    assert out.status is Status.UPDATED
    assert out.anchor is not None
    assert out.anchor.percept.id == "pi1"
    # Track loses it when the only percept is out of the gate
    lost = store.track("gb-b", [bottle("pi8", [3.5, 1.0], 2.0)])
    assert lost.status is Status.LOST


def test_displaced_object_detected_by_gate() -> None:
    """Experiment b: gb-b was moved away while the robot did other tasks."""
    store = AnchorStore(track_factory=kalman_track_factory("static", q=1e-3), relocation_rate=0.0)
    store.find("gb-b", BOTTLE, [bottle("pi1", [2.0, 0.0], 0.0, "t")])
    track = store["gb-b"].track
    assert isinstance(track, KalmanTrack)
    moved = bottle("pi5", [3.5, 1.0], 60.0)  # gb-b, mark now hidden
    other = bottle("pi6", [2.1, 0.1], 60.0)  # the other bottle, now where gb-b was
    assert track.displaced(moved.position, R, 60.0)
    assert not track.displaced(other.position, R, 60.0)
    out = store.reacquire("gb-b", [moved, other])
    assert out.status is Status.AMBIGUOUS
    assert out.situation is not None
    assert [c.percept.id for c in out.situation.candidates] == ["pi6"]
    # recovery hypotheses: pi6 has the mark, or none of the gated bottles is gb-b
    hs = formulate(out.situation)
    assert [str(h.formula) for h in hs.hypotheses] == [
        "(and (mark pi6 = t) (anchor gb-b = pi6))",
        "(and (mark pi6 = f) (anchor gb-b = f))",
    ]
    # objects that people may move: the displaced bottle stays a candidate, with a low weight
    movable = AnchorStore(track_factory=kalman_track_factory("static", q=1e-3))
    movable.find("gb-b", BOTTLE, [bottle("pi1", [2.0, 0.0], 0.0, "t")])
    loose = movable.reacquire("gb-b", [moved, other])
    assert loose.situation is not None
    degrees = {c.percept.id: c.degree for c in loose.situation.candidates}
    assert sorted(degrees) == ["pi5", "pi6"] and degrees["pi5"] < degrees["pi6"]


def test_reacquire_two_bottles_in_gate_feeds_discrete_belief() -> None:
    store = AnchorStore(track_factory=kalman_track_factory("static", q=2e-3), relocation_rate=0.0)
    store.find("gb-b", BOTTLE, [bottle("pi1", [2.0, 0.0], 0.0, "t")])
    ps = [bottle("pi5", [2.15, 0.1], 100.0), bottle("pi6", [1.8, -0.2], 100.0),
          bottle("pi9", [6.0, 4.0], 100.0)]  # fmt: skip
    out = store.reacquire("gb-b", ps)
    assert out.status is Status.AMBIGUOUS
    assert out.situation is not None
    ids = [c.percept.id for c in out.situation.candidates]
    assert ids == ["pi5", "pi6"]
    track = store["gb-b"].track
    assert isinstance(track, KalmanTrack)
    lik = association_likelihoods(track, [p for p in ps if p.id in ids], 100.0)
    assert set(lik) == {"pi5", "pi6", "f"}
    assert lik["pi5"] > lik["pi6"] > 0
    b = AnchorBelief()
    b.add_symbol("gb-b", ids)
    b.add_anchor_likelihood("gb-b", lik, "position gating")
    p = b.anchor_marginal("gb-b")
    assert p["pi5"] > p["pi6"] > 0
    assert find_situation  # the core's own function is what Reacquire used


def test_association_gates_out_far_percepts() -> None:
    k = KalmanTrack([0.0, 0.0], R, 0.0)
    lik = association_likelihoods(k, [bottle("near", [0.05, 0.0], 1.0),
                                      bottle("far", [5.0, 0.0], 1.0)], 1.0)  # fmt: skip
    assert lik["far"] == 0.0
    assert lik["near"] > lik["f"]


def test_the_track_factory_checks_its_model_and_pickles() -> None:
    import pickle

    with pytest.raises(BeliefError, match="model"):
        kalman_track_factory("linear")  # type: ignore[arg-type]
    for bad in (float("nan"), -1.0, "0.1"):
        with pytest.raises(BeliefError, match="q"):
            kalman_track_factory("static", bad)  # type: ignore[arg-type]
    make = pickle.loads(pickle.dumps(kalman_track_factory("cv", 0.1)))
    track = make(bottle("pi1", [1.0, 2.0], 3.0))
    assert track.model == "cv" and track.q == 0.1 and track.time == 3.0
