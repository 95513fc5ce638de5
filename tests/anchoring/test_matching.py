"""The paper's matching Definition (§2) and graded degrees."""

from __future__ import annotations

import pytest

from anchoring import MatchKind, Percept, match, parse_description
from anchoring.matching import match_relation

BOTTLE_WITH_MARK = parse_description("(and (shape g = gas-bottle) (mark g = t))")


def test_full_partial_none_as_in_the_definition() -> None:
    seen = Percept("pi1", properties={"shape": "gas-bottle", "mark": "t"})
    no_mark_visible = Percept("pi2", properties={"shape": "gas-bottle"}, unobserved={"mark"})
    a_box = Percept("pi3", properties={"shape": "box"})
    assert match(BOTTLE_WITH_MARK, seen).kind is MatchKind.FULL
    partial = match(BOTTLE_WITH_MARK, no_mark_visible)
    assert partial.kind is MatchKind.PARTIAL and partial.missing == ("mark",)
    none = match(BOTTLE_WITH_MARK, a_box)
    assert none.kind is MatchKind.NONE and none.mismatched == ("shape",)


def test_properties_the_description_does_not_mention_do_not_matter() -> None:
    p = Percept("pi1", properties={"shape": "gas-bottle", "mark": "t", "color": "blue"})
    assert match(BOTTLE_WITH_MARK, p).kind is MatchKind.FULL


def test_identical_cups_are_partial_until_smelled() -> None:
    cup = parse_description("(and (shape c = cup) (color c = green) (odor c = ethanol))")
    seen = Percept("pi1", properties={"shape": "cup", "color": "green"})
    assert match(cup, seen).kind is MatchKind.PARTIAL
    smelt = seen.merged(Percept("pi1", "olfaction", {"odor": {"ethanol": 0.8, "water": 0.2}}))
    m = match(cup, smelt)
    assert m.kind is MatchKind.FULL and m.degree == pytest.approx(0.8)
    water = seen.merged(Percept("pi1", "olfaction", {"odor": {"water": 0.9, "ethanol": 0.1}}))
    assert match(cup, water).kind is MatchKind.NONE


def test_graded_degree_uses_value_similarity() -> None:
    d = parse_description("(and (color b = red))")
    m = match(d, Percept("pi1", properties={"color": {"red": 0.6, "orange": 0.4}}))
    assert m.degree == pytest.approx(0.6 + 0.4 * 0.4)
    assert m.kind is MatchKind.FULL
    weak = match(d, Percept("pi2", properties={"color": {"red": 0.3, "blue": 0.7}}))
    assert weak.kind is MatchKind.NONE and weak.degree == pytest.approx(0.3)


def test_value_lists_accept_any_of_their_values() -> None:
    d = parse_description("(and (mark b = t f))")
    assert match(d, Percept("p", properties={"mark": "f"})).kind is MatchKind.FULL


def test_near_is_fuzzy_on_positions_and_unknown_without_them() -> None:
    d = parse_description("(and (shape g = garbage-can) (near g b = t) (shape b = ball))")
    rel = d.secondaries[0].relations[0]
    can = Percept("c", properties={"shape": "garbage-can"}, position=[0.0, 0.0])
    close = Percept("b1", properties={"shape": "ball"}, position=[0.8, 0.0])
    far = Percept("b2", properties={"shape": "ball"}, position=[3.0, 0.0])
    nowhere = Percept("b3", properties={"shape": "ball"})
    m = match_relation(rel, can, close)
    assert m.kind is MatchKind.FULL and m.degree == pytest.approx(0.75)
    assert match_relation(rel, can, far).kind is MatchKind.NONE
    assert match_relation(rel, can, nowhere).kind is MatchKind.PARTIAL
    not_near = parse_description("(and (shape g = garbage-can) (near g b = f) (shape b = ball))")
    assert match_relation(not_near.secondaries[0].relations[0], can, far).kind is MatchKind.FULL


def test_observed_relations_come_from_the_sensor() -> None:
    d = parse_description("(and (shape x = box) (touching x c = t) (shape c = cup))")
    rel = d.secondaries[0].relations[0]
    box = Percept("p1", properties={"shape": "box"}, relations={("touching", "p2"): 1.0})
    cup = Percept("p2", properties={"shape": "cup"})
    assert match_relation(rel, box, cup).kind is MatchKind.FULL
    assert match_relation(rel, cup, box).kind is MatchKind.FULL  # symmetric: reported either way
    other = Percept("p3", properties={"shape": "cup"})
    assert match_relation(rel, box, other).kind is MatchKind.PARTIAL  # cannot be established
