"""Association of fresh percept ids to perceived objects (issue 12.2): belief.association."""

from __future__ import annotations

import numpy as np
import pytest

from anchoring.errors import InvalidMeasurementError
from anchoring.measurement import FieldOfView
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


# ------------------------------------------------- existence: what a look should have shown
# the robot at the origin facing +x, a 60-degree camera out to 8 m, in a 10 x 10 m room
FOV = FieldOfView((0.0, 0.0, 0.0), np.radians(60.0), 8.0, (-1.0, -5.0, 9.0, 5.0))


def test_an_object_seen_once_and_then_missed_twice_where_it_should_be_is_dropped() -> None:
    """A false detection (a reflection, a wild position): never seen again where it was."""
    mem = TrackedMemory()
    mem.see([_p("a1", 3.0, 0.0), _p("a2", 4.0, 1.0)], fov=FOV)
    assert mem.existence("pi1") == pytest.approx(0.5)
    mem.see([_p("b1", 3.0, 0.0, t=1.0)], fov=FOV)
    assert mem.last.missed == ("pi2",) and mem.last.lost == ()
    assert mem.existence("pi1") > 0.9 > 0.1 > mem.existence("pi2")
    mem.see([_p("c1", 3.0, 0.0, t=2.0)], fov=FOV)
    assert mem.last.lost == ("pi2",) and "pi2" not in mem and "pi2" in mem.dropped
    assert list(mem) == ["pi1"]
    with pytest.raises(BeliefError, match="no perceived object 'pi2'"):
        mem.sensor_id("pi2")
    # a view of a look keeps only what is still an object
    assert [p.id for p in mem.view([_p("c1", 3.0, 0.0)])] == ["pi1"]


def test_a_confirmed_object_survives_misses_a_detector_makes() -> None:
    mem = TrackedMemory()
    for t in range(3):
        mem.see([_p(f"a{t}", 3.0, 0.0, t=float(t)), _p(f"b{t}", 5.0, -1.0, "red")], fov=FOV)
    for t in range(3, 5):  # two misses in a row: a detector with a 10 % miss rate does that
        mem.see([_p(f"b{t}", 5.0, -1.0, "red", t=float(t))], fov=FOV)
        assert mem.last.missed == ("pi1",)
    assert "pi1" in mem and mem.existence("pi1") > 0.05


def test_an_image_with_nothing_in_it_is_a_lost_image_not_evidence() -> None:
    mem = TrackedMemory()
    mem.see([_p("a1", 3.0, 0.0)], fov=FOV)
    for _ in range(5):
        mem.see([], fov=FOV)
        assert mem.last.missed == ()
    assert mem.existence("pi1") == pytest.approx(0.5)


def test_only_what_the_image_shows_counts_as_missed() -> None:
    """Behind the camera, beyond its range, at the edge of the image, behind a nearer object
    or a piece of furniture, or with no field of view at all (a sample): not a miss."""
    mem = TrackedMemory()
    far = [(-0.5, 0.0), (8.5, 0.0), (3.0, 1.7), (4.0, 0.05)]  # behind, too far, edge, hidden
    mem.see(
        [_p("n", 2.0, 0.0, "red")] + [_p(f"o{i}", x, y) for i, (x, y) in enumerate(far)],
    )
    sofa = FieldOfView((0.0, 0.0, 0.0), np.radians(60.0), 8.0, None, ((1.0, 1.0, 0.3),))
    mem.see([_p("n2", 2.0, 0.0, "red", t=1.0)], fov=sofa)
    assert mem.last.missed == ()
    mem.see([_p("x", 2.0, 0.0, "red", t=2.0), _p("y", 2.0, 1.0, t=2.0)])
    assert mem.last.missed == () and mem.last.lost == ()
    # behind the sofa (a map occluder) is not in view; in front of it is
    behind = FieldOfView((0.0, 0.0, 0.0), np.radians(90.0), 8.0, None, ((1.0, 1.0, 0.3),))
    assert not behind.shows((2.0, 2.0)) and behind.shows((0.5, 0.5))


def test_a_percept_placed_where_the_image_could_not_show_it_is_refused() -> None:
    mem = TrackedMemory()
    new = mem.see(
        [_p("a1", 3.0, 0.0), _p("a2", -2.0, 0.0), _p("a3", 3.0, 7.0), _p("a4", 3.0, 2.0)],
        fov=FOV,
    )
    # behind the camera, beyond the wall; 34 degrees off the axis is within the 15 to spare
    assert mem.last.refused == ("a2", "a3") and len(new) == 2
    assert [p.id for p in mem.view([_p("a1", 3.0, 0.0), _p("a2", -2.0, 0.0)])] == ["pi1"]


def test_the_stable_id_oracle_neither_refuses_nor_drops() -> None:
    mem = TrackedMemory(trust_ids=True)
    mem.see([_p("s1", 3.0, 0.0), _p("s2", -2.0, 0.0)], fov=FOV)
    for t in range(1, 5):
        mem.see([_p("s1", 3.0, 0.0, t=float(t))], fov=FOV)
    assert mem.last.refused == () and len(mem) == 2


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"detection": 1.0}, "detection"),
        ({"clutter": 0.0}, "clutter"),
        ({"new_existence": 0.04}, "drop_existence"),
        ({"wall_margin": float("nan")}, "wall_margin"),
    ],
)
def test_bad_existence_parameters_are_typed_errors(kwargs: dict[str, float], match: str) -> None:
    with pytest.raises(BeliefError, match=match):
        TrackedMemory(**kwargs)  # type: ignore[arg-type]


@pytest.mark.parametrize(
    ("args", "match"),
    [
        (((0, 0, 0), 0.0, 8.0), "hfov"),
        (((0, 0, 0), 1.0, -1.0), "max_range"),
        (((0, 0), 1.0, 8.0), "pose"),
        (((0, 0, 0), 1.0, 8.0, (1.0, 0.0, 0.0, 1.0)), "xmax > xmin"),
        (((0, 0, 0), 1.0, 8.0, None, ((1.0, 1.0, 0.0),)), "radius"),
        (((0, 0, 0), float("nan"), 8.0), "hfov"),
    ],
)
def test_bad_fields_of_view_are_typed_errors(args: tuple[object, ...], match: str) -> None:
    with pytest.raises(InvalidMeasurementError, match=match):
        FieldOfView(*args)  # type: ignore[arg-type]
