"""Find, Track and Reacquire (§2) through the anchor store, with their outcomes."""

from __future__ import annotations

import numpy as np
import pytest

from anchoring import (
    AnchorStore,
    DescriptionError,
    DescriptionInsufficient,
    Functionality,
    InvalidPerceptError,
    Percept,
    PositionTrack,
    StaticTrack,
    Status,
    UnknownPropertyError,
    UnknownSymbolError,
    parse_description,
)
from anchoring.errors import InvalidParameterError
from anchoring.tracks import GATE_PROBABILITY, chi2_gate, gate_threshold

CUP = "(and (shape c1 = cup) (color c1 = green) (odor c1 = ethanol))"


def cup(pid: str, x: float, y: float, **props: str) -> Percept:
    return Percept(pid, properties={"shape": "cup", "color": "green", **props}, position=[x, y])


def test_find_statuses_follow_the_case_table() -> None:
    store = AnchorStore()
    out = store.find("c1", CUP, [cup("pi1", 0, 0), cup("pi2", 2, 0)])
    assert out.status is Status.AMBIGUOUS and out.needs_recovery and "c1" not in store
    assert out.situation is not None and out.situation.case == 2
    none = store.find("c1", CUP, [Percept("pi9", properties={"shape": "box"})])
    assert (
        none.status is Status.NOT_FOUND and none.situation is not None and none.situation.case == 1
    )
    ok = store.find("c1", CUP, [cup("pi1", 0, 0, odor="ethanol"), cup("pi2", 2, 0, odor="water")])
    assert ok.ok and ok.anchor is not None and ok.anchor.percept.id == "pi1"
    assert store["c1"].properties["odor"] == ("ethanol",)
    assert str(ok) == "find c1: anchored -> pi1 (case 3: ok, -)"


def test_find_conflict_can_raise_description_insufficient() -> None:
    store = AnchorStore()
    out = store.find("c1", "(and (shape c1 = cup))", [cup("pi1", 0, 0), cup("pi2", 1, 1)])
    assert out.status is Status.CONFLICT
    with pytest.raises(DescriptionInsufficient, match="more precise") as err:
        out.raise_if_conflict()
    assert err.value.situation is out.situation


def test_find_rejects_bad_descriptions() -> None:
    store = AnchorStore()
    with pytest.raises(UnknownPropertyError):
        store.find("c1", "(and (colour c1 = green))", [])
    with pytest.raises(DescriptionError, match="not 'c2'"):
        store.find("c2", parse_description(CUP), [])
    with pytest.raises(InvalidPerceptError, match="expected a Percept"):
        store.find("c1", CUP, [("pi1", "cup")])  # type: ignore[list-item]
    with pytest.raises(UnknownSymbolError, match="'zz' has no anchor"):
        store.track("zz", [])


def test_track_follows_the_object_and_loses_it_outside_the_gate() -> None:
    store = AnchorStore()
    store.find("c1", "(and (shape c1 = cup) (color c1 = green))", [cup("pi1", 1.0, 1.0)], time=0)
    out = store.track(
        "c1",
        [cup("pi1", 1.05, 1.0), Percept("x", properties={"shape": "box"}, position=[1.0, 1.0])],
        time=1,
    )
    assert out.status is Status.UPDATED and out.anchor is not None
    pos = store["c1"].position()
    assert pos is not None and 1.0 < pos[0][0] < 1.05
    lost = store.track("c1", [cup("pi7", 4.0, 4.0)], time=2)
    assert lost.status is Status.LOST and lost.functionality is Functionality.TRACK
    assert [pid for _, pid in store["c1"].history] == ["pi1", "pi1"]


def test_reacquire_uses_remembered_mark_and_predicted_position() -> None:
    """Experiment (b): the marked gas bottle gb-b is found, the bottles rearranged, reacquired."""
    store = AnchorStore(track_factory=lambda p: StaticTrack.from_percept(p, process_noise=0.05))
    marked = Percept(
        "pi1",
        properties={"shape": "gas-bottle", "color": "green", "mark": "t"},
        position=[2.0, 1.0],
        covariance=np.eye(2) * 0.01,
        time=0,
    )
    plain = Percept(
        "pi2",
        properties={"shape": "gas-bottle", "color": "green"},
        position=[2.0, 3.0],
        covariance=np.eye(2) * 0.01,
        time=0,
    )
    found = store.find("gb-b", "(and (shape gb-b = gas-bottle) (mark gb-b = t))", [marked, plain])
    # one complete (mark seen) and one partial: case 4, not cautious: anchored
    assert found.ok and found.situation is not None and found.situation.case == 4
    assert store["gb-b"].properties["mark"] == ("t",)

    # much later both bottles stand near the old position and the mark faces away
    t = 60.0
    a = Percept(
        "q1", properties={"shape": "gas-bottle", "color": "green"}, position=[2.3, 1.2], time=t
    )
    b = Percept(
        "q2", properties={"shape": "gas-bottle", "color": "green"}, position=[1.7, 0.8], time=t
    )
    far = Percept(
        "q3", properties={"shape": "gas-bottle", "color": "green"}, position=[9.0, 9.0], time=t
    )
    out = store.reacquire("gb-b", [a, b, far])
    assert out.status is Status.AMBIGUOUS and out.situation is not None
    assert out.situation.case == 2
    degrees = {c.percept.id: c.degree for c in out.situation.candidates}
    # the far bottle is outside the gate: kept (it may have been moved), with a small weight
    assert sorted(degrees) == ["q1", "q2", "q3"]
    moved = 1 - np.exp(-60.0 / 3600.0)
    assert degrees["q3"] == pytest.approx(moved) and degrees["q3"] < min(
        degrees["q1"], degrees["q2"]
    )
    strict = AnchorStore(
        track_factory=lambda p: StaticTrack.from_percept(p, process_noise=0.05), relocation_rate=0.0
    )
    strict.find("gb-b", "(and (shape gb-b = gas-bottle) (mark gb-b = t))", [marked, plain])
    gated = strict.reacquire("gb-b", [a, b, far])
    assert gated.situation is not None
    assert sorted(c.percept.id for c in gated.situation.candidates) == ["q1", "q2"]
    # a look from the other side shows the mark on q2
    seen = b.with_properties(mark="t")
    again = store.reacquire("gb-b", [a, seen])
    assert again.ok and again.anchor is not None and again.anchor.percept.id == "q2"


def test_anchor_action_links_the_percept_the_plan_decided() -> None:
    store = AnchorStore()
    out = store.anchor("g1", cup("pi3", 0, 0), description="(and (shape g1 = cup))")
    assert out.ok and store["g1"].percept.id == "pi3"
    assert store.anchor("g1", None).status is Status.NOT_FOUND
    with pytest.raises(UnknownSymbolError, match="give its description"):
        store.anchor("g9", cup("pi4", 0, 0))
    assert len(store) == 1 and [a.symbol for a in store] == ["g1"]
    assert store.remove("g1").symbol == "g1" and "g1" not in store


def test_static_track_satisfies_the_protocol_and_grows_uncertain() -> None:
    track = StaticTrack(np.array([0.0, 0.0]), np.eye(2) * 0.01, time=0.0, process_noise=0.1)
    assert isinstance(track, PositionTrack)
    _, p10 = track.predict(10.0)
    assert p10[0, 0] == pytest.approx(0.01 + 1.0)
    assert track.mahalanobis2(np.array([1.0, 0.0]), np.eye(2) * 0.01, 10.0) < track.mahalanobis2(
        np.array([1.0, 0.0]), np.eye(2) * 0.01, 0.0
    )
    track.update(np.array([1.0, 0.0]), np.eye(2) * 0.01, 10.0)
    x, p = track.predict(10.0)
    assert 0.9 < x[0] < 1.0 and np.all(np.linalg.eigvalsh(p) > 0)
    with pytest.raises(ValueError, match="disagree"):
        StaticTrack(np.zeros(2), np.eye(3))


def test_default_gate_is_the_chi_square_99_percent_quantile() -> None:
    # closed forms: 1 degree of freedom is a squared normal, 2 an exponential of mean 2
    z = 2.5758293035489004  # the standard normal's 99.5% quantile
    assert gate_threshold(1) == pytest.approx(z * z, rel=1e-12)
    assert gate_threshold(2) == pytest.approx(-2.0 * np.log(1.0 - GATE_PROBABILITY), rel=1e-12)
    assert gate_threshold(3) == pytest.approx(11.344866730144373, rel=1e-12)
    assert gate_threshold(2, {2: 4.0}) == 4.0
    with pytest.raises(InvalidParameterError, match="no gate for 3-dimensional"):
        gate_threshold(3, {2: 4.0})
    with pytest.raises(InvalidParameterError, match="dimension >= 1"):
        gate_threshold(0)
    assert chi2_gate(2, 0.999) == pytest.approx(-2.0 * np.log(0.001), rel=1e-12)
    with pytest.raises(InvalidParameterError, match=r"probability in \(0, 1\)"):
        chi2_gate(2, 1.0)


def test_reacquire_of_a_displaced_object_falls_back_to_its_properties() -> None:
    store = AnchorStore(relocation_rate=0.0)
    marked = Percept("pi1", properties={"shape": "gas-bottle", "mark": "t"}, position=[1.0, 1.0])
    store.find("gb-b", "(and (shape gb-b = gas-bottle) (mark gb-b = t))", [marked])
    moved = [
        Percept("pi1", properties={"shape": "gas-bottle"}, position=[4.0, 3.0], time=5.0),
        Percept("pi2", properties={"shape": "gas-bottle"}, position=[4.5, 1.0], time=5.0),
    ]
    out = store.reacquire("gb-b", moved)
    assert out.status is Status.AMBIGUOUS
    assert out.reason.startswith("displaced")
    assert out.situation is not None and out.situation.case == 2
    boxes = [Percept("pi3", properties={"shape": "box"}, position=[1.0, 1.0], time=5.0)]
    gone = store.reacquire("gb-b", boxes)
    assert gone.status is Status.NOT_FOUND and not gone.reason.startswith("displaced")
