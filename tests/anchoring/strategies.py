"""Hypothesis strategies for descriptions (shared by the anchoring tests)."""

from __future__ import annotations

from hypothesis import strategies as st

from anchoring import Definiteness, ObjectDescription, RelatedObject, RelationConstraint
from anchoring.description import PropertyConstraint

SHAPES = ["cup", "ball", "box", "garbage-can", "gas-bottle", "thing_1"]
COLORS = ["red", "green", "blue", "orange", "olive"]
ODORS = ["ethanol", "water", "vinegar"]


def _props() -> st.SearchStrategy[tuple[PropertyConstraint, ...]]:
    options = {
        "shape": SHAPES,
        "color": COLORS,
        "mark": ["t", "f"],
        "odor": ODORS,
        "size": ["small", "medium", "large"],
    }
    one = st.sampled_from(sorted(options)).flatmap(
        lambda name: (
            st.lists(st.sampled_from(options[name]), min_size=1, max_size=2, unique=True)
            .map(lambda vals, name=name: _ordered(name, vals))
            .map(lambda vals, name=name: PropertyConstraint(name, tuple(vals)))
        )
    )
    return st.lists(one, max_size=3, unique_by=lambda p: p.name).map(tuple)


def _ordered(name: str, vals: list[str]) -> list[str]:
    # closed domains print in domain order; the parser normalizes to it
    domain = {"mark": ["t", "f"], "size": ["small", "medium", "large"]}.get(name)
    return sorted(vals, key=domain.index) if domain else vals


def descriptions(max_depth: int = 3) -> st.SearchStrategy[ObjectDescription]:
    @st.composite
    def node(draw: st.DrawFn, depth: int, symbol: str = "s0") -> ObjectDescription:
        definiteness = draw(st.sampled_from(list(Definiteness)))
        props = draw(_props())
        links: list[RelatedObject] = []
        if depth < max_depth:
            for i in range(draw(st.integers(0, 2 if depth == 0 else 1))):
                child = draw(node(depth + 1, f"{symbol}_{i}"))
                rels = draw(
                    st.lists(
                        st.tuples(
                            st.sampled_from(["near", "touching"]),
                            st.sampled_from([("t",), ("f",), ("t", "f")]),
                            st.booleans(),
                        ),
                        min_size=1,
                        max_size=2,
                        unique_by=lambda r: (r[0], r[2]),
                    )
                )
                links.append(
                    RelatedObject(tuple(RelationConstraint(n, v, inv) for n, v, inv in rels), child)
                )
        return ObjectDescription(symbol, definiteness, props, tuple(links))

    return node(0)
