"""Association of fresh percept ids to perceived objects (issue 12.2): belief.association."""

from __future__ import annotations

import numpy as np
import pytest

from anchoring.percept import Percept
from belief.association import TrackedMemory
from belief.errors import BeliefError

COV = np.eye(2) * 0.05**2


def _p(pid: str, x: float, y: float, color: str = "green", t: float = 0.0, **kw: object) -> Percept:
    props = {"shape": "cup", "color": color}
    return Percept(pid, "vision", props, [x, y], COV, time=t, **kw)  # type: ignore[arg-type]


def test_fresh_ids_of_the_same_objects_are_one_object_each() -> None:
    mem = TrackedMemory()
    assert mem.see([_p("a1", 0.0, 0.0), _p("a2", 1.0, 0.0)]) == {"pi1", "pi2"}
    assert mem.see([_p("b1", 1.03, -0.02, t=1.0), _p("b2", 0.02, 0.01, t=1.0)]) == set()
    assert mem.last.objects == {"b1": "pi2", "b2": "pi1"}
    assert mem.sensor_id("pi1") == "b2" and mem.object_of("a1") == "pi1"
    assert [p.id for p in mem.view([_p("b1", 1.0, 0.0), _p("b2", 0.0, 0.0)])] == ["pi2", "pi1"]
    # the fused position is the Kalman track's: between the two reports, less uncertain
    fused = mem["pi1"]
    assert fused.position is not None and fused.covariance is not None
    assert 0.0 < fused.position[0] < 0.02
    assert np.trace(fused.covariance) < np.trace(COV)
    assert mem.observations("pi1", "color") == 2


def test_a_percept_outside_every_gate_is_a_new_object() -> None:
    mem = TrackedMemory()
    mem.see([_p("a1", 0.0, 0.0)])
    assert mem.see([_p("b1", 0.6, 0.0, t=1.0)]) == {"pi2"}  # 12 sd away
    assert len(mem) == 2


def test_properties_decide_between_two_objects_in_one_gate() -> None:
    """Two cups 8 cm apart, a green and a red: each report goes to the cup of its colour,
    even when its position is nearer the other."""
    mem = TrackedMemory()
    mem.see([_p("a1", 0.0, 0.0, "green"), _p("a2", 0.08, 0.0, "red")])
    mem.see([_p("b1", 0.07, 0.0, "green", t=1.0), _p("b2", 0.01, 0.0, "red", t=1.0)])
    assert mem.last.objects == {"b1": "pi1", "b2": "pi2"}
    # both fitted both gates: the doubt is reported, not hidden
    assert set(mem.last.ambiguous) == {"b1", "b2"}
    assert mem.last.ambiguous["b1"] == ("pi1", "pi2")
    assert mem.ambiguous and mem.ambiguous[-1][2] in (("pi1", "pi2"), ("pi2", "pi1"))


def test_one_look_never_gives_one_object_two_percepts() -> None:
    mem = TrackedMemory()
    mem.see([_p("a1", 0.0, 0.0)])
    mem.see([_p("b1", 0.01, 0.0, t=1.0), _p("b2", -0.01, 0.0, t=1.0)])
    assert sorted(mem.last.objects.values()) == ["pi1", "pi2"]
    assert mem.last.new == ("pi2",)


def test_a_report_without_a_position_goes_to_the_object_asked_about() -> None:
    mem = TrackedMemory()
    mem.see([_p("a1", 0.0, 0.0), _p("a2", 1.0, 0.0)])
    sniff = Percept("a2", "olfaction", {"odor": "ethanol"}, time=2.0)
    assert mem.see([sniff]) == set()
    assert mem["pi2"].most_likely("odor") == "ethanol"
    contact = Percept("a1", "vision", {}, relations={("touching", "a2"): 1.0}, time=3.0)
    (seen,) = (mem.see([contact]), mem.view([contact]))[1]
    assert seen.id == "pi1" and dict(seen.relations) == {("touching", "pi2"): 1.0}
    with pytest.raises(BeliefError, match="no position and is about no object seen before"):
        mem.see([Percept("zz", "olfaction", {"odor": "water"})])


def test_the_stable_id_oracle_trusts_ids_whatever_the_position() -> None:
    oracle, tracked = TrackedMemory(trust_ids=True), TrackedMemory()
    for mem in (oracle, tracked):
        mem.see([_p("s1", 0.0, 0.0)])
        mem.see([_p("s1", 2.0, 0.0, t=1.0)])  # the same id, far away: someone moved it
    assert len(oracle) == 1 and len(tracked) == 2


def test_clear_forgets_everything_but_ids_stay_unique() -> None:
    mem = TrackedMemory()
    mem.see([_p("a1", 0.0, 0.0)])
    mem.clear()
    assert len(mem) == 0 and mem.object_of("a1") is None
    assert mem.see([_p("b1", 0.0, 0.0)]) == {"pi2"}  # never reuses an id a plan printed
    with pytest.raises(BeliefError, match="no perceived object 'pi1'"):
        mem.sensor_id("pi1")


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"process_noise": float("nan")}, "process_noise must be finite"),
        ({"process_noise": -1.0}, "process_noise must be finite"),
        ({"property_floor": 0.0}, r"property_floor must be in \(0, 1\]"),
        ({"property_floor": 2.0}, r"property_floor must be in \(0, 1\]"),
        ({"gate": 0.0}, "gate must be finite and > 0"),
        ({"gate": float("inf")}, "gate must be finite and > 0"),
    ],
)
def test_bad_parameters_are_typed_errors(kwargs: dict[str, float], match: str) -> None:
    with pytest.raises(BeliefError, match=match):
        TrackedMemory(**kwargs)  # type: ignore[arg-type]


def test_a_look_off_by_a_localization_error_is_associated_as_a_whole() -> None:
    """A gross self-localization error shifts every percept of a look alike (0.3 m here, 6
    gates' widths): the look's offset is estimated from the objects and its percepts go to
    their objects, with their positions corrected."""
    mem = TrackedMemory()
    mem.see([_p("a1", 0.0, 0.0), _p("a2", 1.0, 0.0, "red"), _p("a3", 0.0, 1.0, "blue")])
    shift = np.array([0.3, -0.1])
    look = [
        _p("b1", 0.0 + shift[0], 0.0 + shift[1], t=1.0),
        _p("b2", 1.0 + shift[0], 0.0 + shift[1], "red", t=1.0),
        _p("b3", 0.0 + shift[0], 1.0 + shift[1], "blue", t=1.0),
    ]
    assert mem.see(look) == set()
    assert mem.last.objects == {"b1": "pi1", "b2": "pi2", "b3": "pi3"}
    np.testing.assert_allclose(mem.last.offset, -shift, atol=0.051)
    # one percept alone is never moved onto an object by an offset
    assert mem.see([_p("c1", 0.6, 0.0, t=2.0)]) == {"pi4"}


def test_inside_the_gate_a_misread_shape_and_colour_is_still_the_object() -> None:
    mem = TrackedMemory()
    mem.see([_p("a1", 0.0, 0.0)])
    odd = Percept(
        "b1", "vision", {"shape": "gas-bottle", "color": "cyan"}, [0.01, 0.0], COV, time=1.0
    )
    assert mem.see([odd]) == set() and mem.last.objects == {"b1": "pi1"}
    assert dict(mem["pi1"].properties["color"]) == {"green": 0.5, "cyan": 0.5}
