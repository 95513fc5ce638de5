"""Random numbers into the public constructors of sensor models, noise models, tracks and faults.

Only the library's own typed errors escape (all :class:`anchoring.errors.AnchoringError`),
each with a message that names the parameter that is wrong.
"""

from __future__ import annotations

import math
from dataclasses import fields

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from anchoring import StaticTrack
from anchoring.errors import AnchoringError
from belief import KalmanTrack
from belief.sensor_model import Accuracy, Confusion, Detection
from sensors.faults import FAULT_KINDS, Fault
from sensors.noise import SensorNoise

numbers = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True, width=64),
    st.integers(-(2**70), 2**70),
    st.booleans(),
    st.none(),
    st.text(max_size=3),
    st.just(np.float32(0.5)),
)
arrays = st.one_of(
    st.none(),
    numbers,
    st.lists(numbers, max_size=4),
    st.lists(st.lists(st.floats(allow_nan=True, allow_infinity=True), max_size=3), max_size=3),
)
NOISE_FIELDS = [f.name for f in fields(SensorNoise)]


@settings(max_examples=300, deadline=None)
@given(st.dictionaries(st.sampled_from(NOISE_FIELDS), numbers, max_size=4))
def test_sensor_noise(kwargs: dict[str, object]) -> None:
    try:
        noise = SensorNoise(**kwargs)  # type: ignore[arg-type]
    except AnchoringError as e:
        assert "SensorNoise" in str(e) and any(k in str(e) for k in NOISE_FIELDS), str(e)
        return
    assert all(math.isfinite(getattr(noise, n)) and getattr(noise, n) >= 0 for n in NOISE_FIELDS)


@settings(max_examples=300, deadline=None)
@given(numbers, numbers, numbers)
def test_sensor_model_likelihoods(a: object, b: object, k: object) -> None:
    """Random numbers into the sensor model's likelihoods: a typed error or a valid model."""
    for build in (
        lambda: Detection(a, b),  # type: ignore[arg-type]
        lambda: Accuracy(a, k),  # type: ignore[arg-type]
        lambda: Confusion(("x", "y"), ((a, b), (b, a))),  # type: ignore[arg-type]
    ):
        try:
            lik = build()
        except AnchoringError as e:
            assert isinstance(e, ValueError), e
            continue
        for true in ("t", "f") if isinstance(lik, Detection) else ("x", "y"):
            dist = lik.distribution(true, ("x", "y"))
            assert all(0.0 <= p <= 1.0 for p in dist.values())
            assert abs(sum(dist.values()) - 1.0) < 1e-9


@settings(max_examples=300, deadline=None)
@given(position=arrays, covariance=arrays, time=numbers, q=numbers)
def test_static_track(position: object, covariance: object, time: object, q: object) -> None:
    try:
        track = StaticTrack(position, covariance, time, q)  # type: ignore[arg-type]
    except AnchoringError as e:
        assert isinstance(e, ValueError) and "track" in str(e), str(e)
        return
    x, p = track.predict(track.time + 1.0)
    assert np.all(np.isfinite(x)) and np.all(np.linalg.eigvalsh(p) > 0)


@settings(max_examples=200, deadline=None)
@given(
    position=arrays,
    covariance=arrays,
    time=numbers,
    model=st.sampled_from(["static", "cv", "bogus", 3]),
    q=numbers,
    velocity_sd=numbers,
)
def test_kalman_track(
    position: object,
    covariance: object,
    time: object,
    model: object,
    q: object,
    velocity_sd: object,
) -> None:
    try:
        track = KalmanTrack(
            position,  # type: ignore[arg-type]
            covariance,  # type: ignore[arg-type]
            time,  # type: ignore[arg-type]
            model=model,  # type: ignore[arg-type]
            q=q,  # type: ignore[arg-type]
            velocity_sd=velocity_sd,  # type: ignore[arg-type]
        )
    except AnchoringError as e:
        assert str(e).strip()
        return
    x, p = track.predict(track.time + 1.0)
    assert np.all(np.isfinite(x)) and np.all(np.linalg.eigvalsh(p) > 0)


@settings(max_examples=300, deadline=None)
@given(
    kind=st.one_of(st.sampled_from(FAULT_KINDS), st.text(max_size=5)),
    rate=numbers,
    burst=numbers,
    move_distance=numbers,
    position_error=numbers,
    block_time=numbers,
)
def test_fault(
    kind: str,
    rate: object,
    burst: object,
    move_distance: object,
    position_error: object,
    block_time: object,
) -> None:
    try:
        f = Fault(kind, rate, burst, move_distance, position_error, block_time)  # type: ignore[arg-type]
    except AnchoringError as e:
        assert isinstance(e, ValueError) and str(e).startswith(("fault ", "unknown fault")), str(e)
        return
    assert 0.0 <= f.rate <= 1.0 and f.burst >= 1
    assert f.block_time == float("inf") or 0.0 < f.block_time < 1e3


@pytest.mark.parametrize(
    ("build", "name"),
    [(lambda: Detection(2.0, 0.0), "detection"), (lambda: Accuracy(2.0), "accuracy")],
)
def test_sensor_model_names_the_parameter(build: object, name: str) -> None:
    with pytest.raises(ValueError, match=f"{name} = 2"):
        build()  # type: ignore[operator]
