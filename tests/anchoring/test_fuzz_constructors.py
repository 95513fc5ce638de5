"""Random numbers into the public constructors: only typed errors, with a message, escape."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from anchoring import AnchoringError, Percept, PropertySpec, RelationSpec

floats = st.floats(allow_nan=True, allow_infinity=True, width=64)
vectors = st.one_of(
    st.none(),
    st.lists(floats, min_size=0, max_size=4),
    st.lists(st.lists(floats, min_size=1, max_size=3), min_size=1, max_size=3),
    st.text(max_size=3),
)
distributions = st.one_of(
    st.text(max_size=4),
    st.dictionaries(st.text(max_size=4), st.one_of(floats, st.text(max_size=2)), max_size=3),
)


@settings(max_examples=400, deadline=None)
@given(
    position=vectors,
    covariance=vectors,
    props=st.dictionaries(st.sampled_from(["shape", "color", "mark"]), distributions, max_size=3),
    time=st.one_of(floats, st.text(max_size=2)),
    degree=floats,
)
def test_percept_constructor_raises_only_typed_errors(
    position, covariance, props, time, degree
) -> None:  # type: ignore[no-untyped-def]
    try:
        p = Percept(
            "pi1",
            properties=props,
            position=position,
            covariance=covariance,
            time=time,
            relations={("touching", "pi2"): degree},
        )
    except AnchoringError as e:
        assert str(e).startswith("percept 'pi1'") or "percept id" in str(e)
        return
    # what was accepted is well formed
    assert np.isfinite(p.time)
    if p.position is not None:
        assert p.covariance is not None and np.all(np.linalg.eigvalsh(p.covariance) > 0)
    for dist in p.properties.values():
        assert 0 < sum(dist.values()) <= 1 + 1e-6


@settings(max_examples=200, deadline=None)
@given(full=floats, zero=floats, threshold=floats)
def test_relation_spec_rejects_bad_numbers_with_value_errors(full, zero, threshold) -> None:  # type: ignore[no-untyped-def]
    try:
        spec = RelationSpec("near", full=full, zero=zero, threshold=threshold)
    except ValueError as e:
        assert "relation 'near'" in str(e)
        return
    assert 0 <= spec.full < spec.zero and 0 < spec.threshold <= 1
    for d in (0.0, spec.full, (spec.full + spec.zero) / 2, spec.zero, 10 * spec.zero + 1):
        assert 0.0 <= spec.membership(d) <= 1.0


@settings(max_examples=200, deadline=None)
@given(threshold=floats, sim=floats)
def test_property_spec_rejects_bad_numbers_with_value_errors(threshold, sim) -> None:  # type: ignore[no-untyped-def]
    try:
        PropertySpec("color", threshold=threshold, similarity={("red", "orange"): sim})
    except ValueError as e:
        assert "property 'color'" in str(e)
