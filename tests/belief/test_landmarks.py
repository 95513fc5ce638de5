"""ISAM2 landmarks under robot-pose uncertainty, and the "near" relation from covariances."""

from __future__ import annotations

import numpy as np
import pytest

from anchoring import DEFAULT_VOCABULARY, find_situation, parse_description
from belief import LandmarkMap, near_degree

NEAR = DEFAULT_VOCABULARY.relation("near")
TRUTH = {"can": np.array([3.0, 0.5]), "ball": np.array([3.4, 1.1])}


def bearing_range(pose: np.ndarray, xy: np.ndarray) -> tuple[float, float]:
    d = xy - pose[:2]
    b = np.arctan2(d[1], d[0]) - pose[2]
    return float(np.arctan2(np.sin(b), np.cos(b))), float(np.linalg.norm(d))


def build_map(rng: np.random.Generator, steps: int = 6) -> LandmarkMap:
    m = LandmarkMap(pose=(0.0, 0.0, 0.0), pose_sd=(0.1, 0.1, 0.05))
    pose = np.zeros(3)
    for k in range(steps):
        if k:
            m.move(0.3, 0.0, 0.0)
            pose = pose + np.array([0.3, 0.0, 0.0])
        for name, xy in TRUTH.items():
            b, r = bearing_range(pose, xy)
            m.observe(name, b + rng.normal(0, 0.02), r + rng.normal(0, 0.05))
        m.update()
    return m


def test_landmark_estimates_and_covariances(rng: np.random.Generator) -> None:
    m = build_map(rng)
    for name, xy in TRUTH.items():
        mean, cov = m.landmark(name)
        assert np.linalg.norm(mean - xy) < 0.25
        assert cov.shape == (2, 2)
        assert np.all(np.linalg.eigvalsh(cov) > 0)
    j = m.joint("can", "ball")
    assert j.shape == (4, 4)
    np.testing.assert_allclose(j[:2, :2], m.landmark("can")[1], rtol=0.05)
    pose, pcov = m.pose()
    assert pose.shape == (3,)
    assert pcov.shape == (3, 3)
    assert m.names() == ("can", "ball")
    assert "| can |" in m._repr_markdown_()


def test_near_uses_covariances(rng: np.random.Generator) -> None:
    m = build_map(rng)
    ma, _ = m.landmark("can")
    mb, _ = m.landmark("ball")
    crisp = NEAR.membership(float(np.linalg.norm(mb - ma)))
    deg = m.near("can", "ball")
    assert 0.0 <= deg <= 1.0
    assert deg == pytest.approx(crisp, abs=0.1)
    # the shared pose error correlates the two: the difference is better known than
    # the marginals alone suggest
    j = m.joint("can", "ball")
    with_cross = j[:2, :2] + j[2:, 2:] - j[:2, 2:] - j[2:, :2]
    assert np.trace(with_cross) < np.trace(j[:2, :2] + j[2:, 2:])
    assert deg == pytest.approx(
        near_degree(NEAR, ma, j[:2, :2], mb, j[2:, 2:], cross=j[:2, 2:]), abs=1e-12
    )


def test_near_degree_blurs_with_uncertainty() -> None:
    a, b = np.zeros(2), np.array([0.3, 0.0])
    tight = near_degree(NEAR, a, np.eye(2) * 1e-6, b, np.eye(2) * 1e-6)
    loose = near_degree(NEAR, a, np.eye(2) * 0.25, b, np.eye(2) * 0.25)
    assert tight == pytest.approx(1.0)
    assert loose < 0.8
    far = near_degree(NEAR, a, np.eye(2) * 1e-6, np.array([3.0, 0.0]), np.eye(2) * 1e-6)
    assert far == pytest.approx(0.0)


def test_landmark_percepts_feed_relational_anchoring(rng: np.random.Generator) -> None:
    m = build_map(rng)
    ps = [
        m.percept("can", "pi1", {"shape": "garbage-can"}),
        m.percept("ball", "pi2", {"shape": "ball", "color": "red"}),
    ]
    d = parse_description(
        "(and (shape g1 = garbage-can) (near g1 b1 = t) (shape b1 = ball) (color b1 = red))"
    )
    s = find_situation(d, ps)
    assert s.case == 3
    assert s.to_text() == "((pi1 (pi2)))"
    assert ps[0].covariance is not None
    assert ps[0].covariance[0, 0] > 0
