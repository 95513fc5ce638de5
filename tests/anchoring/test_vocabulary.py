from __future__ import annotations

import pytest

from anchoring import (
    DEFAULT_VOCABULARY,
    MatchKind,
    Percept,
    PropertySpec,
    RelationMeasure,
    RelationSpec,
    UnknownPropertyError,
    Vocabulary,
    match,
    parse_description,
)


def test_a_user_property_needs_no_code_change() -> None:
    vocab = DEFAULT_VOCABULARY.extended(
        PropertySpec(
            "material",
            ("metal", "plastic", "wood"),
            modality="touch",
            similarity={("metal", "plastic"): 0.2},
        )
    )
    d = parse_description("(and (shape c1 = cup) (material c1 = metal))", vocab)
    steel = Percept("pi1", "touch", {"shape": "cup", "material": "metal"})
    plastic = Percept("pi2", "touch", {"shape": "cup", "material": "plastic"})
    unknown = Percept("pi3", "vision", {"shape": "cup"})
    assert match(d, steel, vocab).kind is MatchKind.FULL
    assert match(d, plastic, vocab).kind is MatchKind.NONE
    assert match(d, plastic, vocab).degree == pytest.approx(0.2)
    assert match(d, unknown, vocab).kind is MatchKind.PARTIAL
    with pytest.raises(UnknownPropertyError, match="material"):
        parse_description("(and (material c1 = metal))")


def test_spec_validation() -> None:
    with pytest.raises(ValueError, match="threshold"):
        PropertySpec("x", threshold=0.0)
    with pytest.raises(ValueError, match="repeated"):
        PropertySpec("x", ("a", "a"))
    with pytest.raises(ValueError, match="not a valid atom"):
        PropertySpec("two words")
    with pytest.raises(ValueError, match="full < zero"):
        RelationSpec("near", full=2.0, zero=1.0)
    with pytest.raises(ValueError, match="both as property and relation"):
        Vocabulary({"near": PropertySpec("near")}, {"near": RelationSpec("near")})


def test_near_membership_is_fuzzy() -> None:
    near = DEFAULT_VOCABULARY.relation("near")
    assert near.measure is RelationMeasure.DISTANCE
    assert near.membership(0.2) == 1.0
    assert near.membership(1.0) == pytest.approx(0.5)
    assert near.membership(3.0) == 0.0


def test_extended_replaces_and_reports_unknown_names() -> None:
    vocab = DEFAULT_VOCABULARY.extended(RelationSpec("near", full=0.1, zero=0.2))
    assert vocab.relation("near").zero == 0.2
    assert DEFAULT_VOCABULARY.relation("near").zero == 1.4
    with pytest.raises(UnknownPropertyError, match="relations near, touching"):
        DEFAULT_VOCABULARY.relation("left-of")
    assert "| mark | property | t f |" in DEFAULT_VOCABULARY._repr_markdown_()
