"""The belief of one look (belief.first_look): a gtsam posterior from the look's reports."""

from __future__ import annotations

import pytest

from anchoring import Percept, parse_description
from anchoring.description import Definiteness
from belief.errors import BeliefError
from belief.first_look import look_belief
from belief.sensor_model import Detection, From, Observable, SensorModel

BOTTLE = parse_description("(and (shape g1 = gas-bottle) (color g1 = red) (mark g1 = t))")


def _bottles(n: int, marked: int = 0) -> list[Percept]:
    out = []
    for i in range(n):
        props = {"shape": "gas-bottle", "color": "red"}
        if i == marked:
            props["mark"] = "t"
        unseen = () if i == marked else ("mark",)
        out.append(Percept(f"d{i}", properties=props, position=[i, 0.0], unobserved=unseen))
    return out


def test_bayes_by_hand_on_a_mark_alone() -> None:
    """Two percepts, one showing the mark: the posterior is Bayes' rule, written out here."""
    d, a, phi, p_none = 0.9, 0.05, 0.4, 0.1
    model = SensorModel.default().with_(
        Observable("mark", "camera", From.FACING, 1.0, Detection(d, a), "observe-mark")
    )
    desc = parse_description("(mark g1 = t)")
    seen = Percept("A", properties={"mark": "t"}, position=[0.0, 0.0])
    unseen = Percept("B", properties={}, position=[1.0, 0.0], unobserved=["mark"])
    look = look_belief(desc, [seen, unseen], {"g1": "A"}, model, facing=phi, p_none=p_none)
    match_t, match_f = phi * d + (1 - phi) * a, phi * (1 - d) + (1 - phi) * (1 - a)
    non_t, non_f = a, 1 - a  # "not g1" is "no mark": one object has it (a definite description)
    w_a = (1 - p_none) / 2 * match_t * non_f
    w_b = (1 - p_none) / 2 * non_t * match_f
    w_none = p_none * non_t * non_f
    assert look.probability() == pytest.approx(w_a / (w_a + w_b + w_none), rel=1e-9)
    marg = look.belief.anchor_marginal("g1")
    assert marg["B"] == pytest.approx(w_b / (w_a + w_b + w_none), rel=1e-9)
    assert look.necessity() == pytest.approx(1 - max(w_b, w_none) / w_a, rel=1e-9)


def test_more_unseen_alternatives_and_a_less_facing_mark_lower_the_probability() -> None:
    model = SensorModel.calibrated()
    ps = {
        (n, phi): look_belief(BOTTLE, _bottles(n), {"g1": "d0"}, model, facing=phi).probability()
        for n in (1, 2, 4, 10)
        for phi in (1 / 3, 1.0)
    }
    for phi in (1 / 3, 1.0):
        row = [ps[n, phi] for n in (1, 2, 4, 10)]
        assert row == sorted(row, reverse=True) and row[0] > 0.999
    for n in (2, 4, 10):
        assert ps[n, 1 / 3] < ps[n, 1.0]
    assert ps[4, 1 / 3] < 0.95 < ps[2, 1 / 3]  # the b4 shape: four bottles, three places


def test_a_sensor_prone_to_false_marks_believes_a_seen_mark_less() -> None:
    cal = SensorModel.calibrated()
    reflective = SensorModel.load("belief/models/calibrated-reflection-0.2.sensors")
    args = (BOTTLE, _bottles(3), {"g1": "d0"})
    assert look_belief(*args, reflective, facing=0.5).probability() < 0.8
    assert look_belief(*args, cal, facing=0.5).probability() > 0.95


def test_a_wrong_colour_report_is_strong_evidence_against() -> None:
    ps = _bottles(2, marked=0)
    wrong = Percept("d1", properties={"shape": "gas-bottle", "color": "blue"}, position=[1, 0])
    model = SensorModel.calibrated()
    with_wrong = look_belief(BOTTLE, [ps[0], wrong], {"g1": "d0"}, model, facing=1 / 3)
    with_red = look_belief(BOTTLE, ps, {"g1": "d0"}, model, facing=1 / 3)
    assert with_wrong.probability() > with_red.probability()
    assert with_wrong.belief.anchor_marginal("g1")["d1"] < 1e-3


def test_a_secondary_enters_as_the_chance_that_its_percept_is_one() -> None:
    desc = parse_description(
        "(and (shape g1 = garbage-can) (near g1 b1 = t) (shape b1 = ball) (mark b1 = t))"
    )
    can = Percept("c", properties={"shape": "garbage-can"}, position=[0, 0])
    ball = Percept("b", properties={"shape": "ball", "mark": "t"}, position=[0.3, 0])
    model = SensorModel.calibrated()
    look = look_belief(desc, [can, ball], {"g1": "c", "b1": "b"}, model, facing=1 / 3)
    g, b = look.belief.anchor_marginal("g1")["c"], look.belief.anchor_marginal("b1")["b"]
    assert look.probability() == pytest.approx(g * b)
    assert 0.9 < b < 1.0
    unseen = Percept("b", properties={"shape": "ball"}, position=[0.3, 0], unobserved=["mark"])
    worse = look_belief(desc, [can, unseen], {"g1": "c", "b1": "b"}, model, facing=1 / 3)
    assert worse.probability() < 0.5 < look.probability()


@pytest.mark.parametrize(
    ("chosen", "kwargs", "match"),
    [
        ({"g1": "d9"}, {"facing": 0.5}, "not among the look's percepts"),
        ({"g1": "d0"}, {"facing": 0.0}, "facing must be in"),
        ({"g1": "d0"}, {"facing": 0.5, "p_none": 1.0}, "p_none"),
        ({"b1": "d0"}, {"facing": 0.5}, "no percept for the primary"),
        ({"g1": "d0", "x9": "d1"}, {"facing": 0.5}, "no symbols"),
    ],
)
def test_bad_input_is_a_typed_error(
    chosen: dict[str, str], kwargs: dict[str, float], match: str
) -> None:
    with pytest.raises(BeliefError, match=match):
        look_belief(BOTTLE, _bottles(2), chosen, SensorModel.calibrated(), **kwargs)


def test_an_indefinite_description_asks_whether_the_chosen_one_fits() -> None:
    """'A red gas bottle': two that fit do not halve each other's probability."""
    desc = parse_description("(and (shape g1 = gas-bottle) (color g1 = red))")
    desc = desc.with_definiteness(Definiteness.INDEFINITE)
    ps = [
        Percept(f"d{i}", properties={"shape": "gas-bottle", "color": "red"}, position=[i, 0])
        for i in range(2)
    ]
    model = SensorModel.calibrated()
    one = look_belief(desc, ps[:1], {"g1": "d0"}, model, facing=0.5).probability()
    two = look_belief(desc, ps, {"g1": "d0"}, model, facing=0.5).probability()
    assert one == pytest.approx(two) and one > 0.95
    definite = parse_description("(and (shape g1 = gas-bottle) (color g1 = red))")
    assert look_belief(definite, ps, {"g1": "d0"}, model, facing=0.5).probability() < 0.5
