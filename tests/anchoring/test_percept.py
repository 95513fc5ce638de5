from __future__ import annotations

import numpy as np
import pytest

from anchoring import DEFAULT_VOCABULARY, InvalidPerceptError, Percept


def test_values_become_distributions_and_arrays_are_read_only() -> None:
    p = Percept(
        "pi1",
        properties={"shape": "cup", "color": {"green": 0.7, "olive": 0.2}},
        position=[1.0, 2.0],
        covariance=np.eye(2) * 0.04,
        viewpoint="r1_2",
        time=3,
    )
    assert dict(p.properties["shape"]) == {"cup": 1.0}
    assert p.most_likely("color") == "green"
    assert p.position is not None and p.position.shape == (2,)
    with pytest.raises(ValueError, match="read-only"):
        p.position[0] = 5.0
    assert p.time == 3.0
    assert p == Percept(
        "pi1",
        properties={"shape": "cup", "color": {"green": 0.7, "olive": 0.2}},
        position=[1.0, 2.0],
        covariance=np.eye(2) * 0.04,
        viewpoint="r1_2",
        time=3,
    )
    assert hash(p) == hash(Percept("pi1", properties={}, viewpoint="r1_2", time=3))


@pytest.mark.parametrize(
    ("kwargs", "pattern"),
    [
        ({"position": [np.nan, 1.0]}, r"'pi9': position .* not finite"),
        ({"position": [1.0]}, r"2 or 3 coordinates"),
        ({"position": [[1.0, 2.0]]}, r"1-D"),
        ({"position": ["a", "b"]}, r"not numeric"),
        ({"position": [0, 0], "covariance": [[1, 0], [0, -1]]}, r"not positive definite"),
        ({"position": [0, 0], "covariance": [[1, 0.5], [0, 1]]}, r"not symmetric"),
        ({"position": [0, 0], "covariance": np.eye(3)}, r"shape \(2, 2\)"),
        ({"position": [0, 0], "covariance": [[np.inf, 0], [0, 1]]}, r"covariance is not finite"),
        ({"covariance": np.eye(2)}, r"needs a position"),
        ({"properties": {"color": {"red": -0.1}}}, r"'color'.*mass -0.1"),
        ({"properties": {"color": {"red": 0.8, "blue": 0.5}}}, r"sum to 1.3"),
        ({"properties": {"color": {}}}, r"non-empty mapping"),
        ({"properties": {"color": {"red": 0.0}}}, r"no mass"),
        ({"properties": {"color": {"red": "x"}}}, r"non-numeric"),
        ({"properties": {"mark": "t"}, "unobserved": {"mark"}}, r"both as observed and unobserved"),
        ({"time": float("nan")}, r"time"),
        ({"relations": {("touching", "pi2"): 1.5}}, r"degree 1.5"),
        ({"relations": {"touching": 1.0}}, r"relation keys"),
    ],
)
def test_bad_percepts_are_rejected_with_the_field_named(kwargs: dict, pattern: str) -> None:
    with pytest.raises(InvalidPerceptError, match=pattern):
        Percept("pi9", **kwargs)


@pytest.mark.parametrize("bad_id", ["", "two words", "a(b", 7])
def test_bad_ids(bad_id: object) -> None:
    with pytest.raises(InvalidPerceptError, match="not a valid atom"):
        Percept(bad_id)  # type: ignore[arg-type]


def test_merging_modalities() -> None:
    seen = Percept("pi1", "vision", {"shape": "cup"}, position=[1, 1], time=1.0)
    smelt = Percept("pi1", "olfaction", {"odor": {"ethanol": 0.9}}, time=2.0)
    both = seen.merged(smelt)
    assert both.modality == "vision+olfaction"
    assert set(both.properties) == {"shape", "odor"}
    assert both.position is not None and both.time == 2.0
    with pytest.raises(InvalidPerceptError, match="different objects"):
        seen.merged(Percept("pi2"))


def test_literals_print_unknowns_like_the_paper() -> None:
    p = Percept("pi2", properties={"shape": "ball"}, unobserved={"mark"})
    assert p.literals(vocabulary=DEFAULT_VOCABULARY) == ["(shape pi2 = ball)", "(mark pi2 = t f)"]
    assert p.with_properties(mark="t").literals() == ["(shape pi2 = ball)", "(mark pi2 = t)"]


def test_distance_on_the_floor_between_2d_and_3d() -> None:
    a = Percept("a", position=[0.0, 0.0])
    b = Percept("b", position=[3.0, 4.0, 1.0])
    assert a.distance_to(b) == pytest.approx(5.0)
    assert a.distance_to(Percept("c")) is None


def test_one_merge_rule_for_sensors_and_looks() -> None:
    """PerceptMemory fuses looks with Percept.merged: averages, the newest mark, the newest position."""
    from anchoring.memory import PerceptMemory

    mem = PerceptMemory()
    assert mem.see(
        [Percept("pi1", properties={"color": "green", "mark": "t"}, position=[1.0, 1.0], time=1)]
    ) == {"pi1"}
    assert (
        mem.see([Percept("pi1", properties={"color": "olive"}, position=[1.2, 1.0], time=2)])
        == set()
    )
    mem.see([Percept("pi1", properties={"color": "green", "mark": "f"}, time=3)])
    p = mem["pi1"]
    assert dict(p.properties["color"]) == pytest.approx({"green": 2 / 3, "olive": 1 / 3})
    assert p.most_likely("mark") == "f"  # viewpoint-dependent: the newest report
    assert p.position is not None and p.position.tolist() == [1.2, 1.0]  # the newest position
    assert mem.observations("pi1", "color") == 3
    # two sensors at one moment merge by the same rule
    a = Percept("pi1", "vision", {"color": "green"}, position=[1.0, 1.0], time=5)
    b = Percept("pi1", "olfaction", {"odor": "ethanol"}, time=5)
    m = a.merged(b)
    assert m.modality == "vision+olfaction" and m.most_likely("odor") == "ethanol"
    assert m.position is not None and m.position.tolist() == [1.0, 1.0]
    mem.clear()
    assert len(mem) == 0
