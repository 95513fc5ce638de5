"""Object positions under robot-pose uncertainty: gtsam ISAM2 landmarks.

Paper §5: "near" is "a fuzzy relation on the estimated positions of
percepts", and some failures in experiment d came from bad
self-localization. When the robot's own pose is uncertain, object positions
seen from several poses are correlated through the poses; a
:class:`LandmarkMap` estimates robot poses and object positions together
with ISAM2 (odometry ``BetweenFactorPose2``, ``BearingRangeFactor2D`` per
percept), and gives each object's marginal covariance and the joint
covariance of two objects. :func:`near_degree` uses them: the degree of
``near`` is the *expected* membership of the distance between the two
objects under their joint Gaussian (Gauss-Hermite quadrature), so a relation
between two badly localized objects is less certain than the distance
between their means suggests.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from anchoring._typing import FloatArray
from anchoring.percept import Percept
from anchoring.vocabulary import DEFAULT_VOCABULARY, RelationSpec
from belief.errors import BeliefError, UnknownFluentError

__all__ = ["LandmarkMap", "near_degree"]


def _gtsam() -> Any:
    import gtsam

    return gtsam


def near_degree(
    spec: RelationSpec,
    mean_a: FloatArray,
    cov_a: FloatArray,
    mean_b: FloatArray,
    cov_b: FloatArray,
    cross: FloatArray | None = None,
    order: int = 12,
) -> float:
    """Expected membership ``E[mu(|L_b - L_a|)]`` of a distance relation.

    Parameters
    ----------
    spec : RelationSpec
        A distance relation (``near``).
    mean_a, mean_b : ndarray, shape (2,)
        The two positions.
    cov_a, cov_b : ndarray, shape (2, 2)
        Their marginal covariances.
    cross : ndarray, shape (2, 2), optional
        ``Cov(L_a, L_b)`` (from a joint marginal); zero when omitted.
    order : int
        Gauss-Hermite points per axis.
    """
    ma, mb = np.asarray(mean_a, float)[:2], np.asarray(mean_b, float)[:2]
    c = np.asarray(cov_a, float)[:2, :2] + np.asarray(cov_b, float)[:2, :2]
    if cross is not None:
        x = np.asarray(cross, float)[:2, :2]
        c = c - x - x.T
    c = 0.5 * (c + c.T) + np.eye(2) * 1e-12
    lchol = np.linalg.cholesky(c)
    t, w = np.polynomial.hermite.hermgauss(order)
    u = np.sqrt(2.0) * np.stack(np.meshgrid(t, t, indexing="ij"), axis=-1).reshape(-1, 2)
    ww = np.outer(w, w).ravel() / np.pi
    d = (mb - ma)[None, :] + u @ lchol.T
    dist = np.linalg.norm(d, axis=1)
    mu = np.array([spec.membership(float(x)) for x in dist])
    return float(np.clip(ww @ mu, 0.0, 1.0))


class LandmarkMap:
    """Robot poses and object landmarks estimated incrementally with ISAM2.

    Parameters
    ----------
    pose : tuple of float
        Initial robot pose ``(x, y, theta)``.
    pose_sd : tuple of float
        Its standard deviations (m, m, rad).
    bearing_sd, range_sd : float
        Percept noise (rad, m).
    odometry_sd : tuple of float
        Odometry noise per step (m, m, rad).
    """

    def __init__(
        self,
        pose: tuple[float, float, float] = (0.0, 0.0, 0.0),
        pose_sd: tuple[float, float, float] = (0.05, 0.05, 0.02),
        *,
        bearing_sd: float = 0.02,
        range_sd: float = 0.05,
        odometry_sd: tuple[float, float, float] = (0.05, 0.05, 0.03),
    ) -> None:
        gtsam = _gtsam()
        params = gtsam.ISAM2Params()
        params.setRelinearizeThreshold(0.01)
        params.relinearizeSkip = 1
        self._isam = gtsam.ISAM2(params)
        self._br = gtsam.noiseModel.Diagonal.Sigmas(np.array([bearing_sd, range_sd]))
        self._odo = gtsam.noiseModel.Diagonal.Sigmas(np.array(odometry_sd, dtype=float))
        self._graph = gtsam.NonlinearFactorGraph()
        self._values = gtsam.Values()
        self._landmarks: dict[str, int] = {}
        self._k = 0
        self._pose_guess = gtsam.Pose2(*pose)
        self._graph.push_back(
            gtsam.PriorFactorPose2(
                self._x(0), self._pose_guess, gtsam.noiseModel.Diagonal.Sigmas(np.array(pose_sd))
            )
        )
        self._values.insert(self._x(0), self._pose_guess)
        self._estimate: Any = None

    @staticmethod
    def _x(k: int) -> int:
        return int(_gtsam().symbol("x", k))

    @staticmethod
    def _l(j: int) -> int:
        return int(_gtsam().symbol("l", j))

    @property
    def pose_index(self) -> int:
        """The index of the current pose."""
        return self._k

    def move(self, dx: float, dy: float, dtheta: float) -> int:
        """Odometry from the current pose (robot frame); returns the new pose index."""
        gtsam = _gtsam()
        step = gtsam.Pose2(dx, dy, dtheta)
        self._graph.push_back(
            gtsam.BetweenFactorPose2(self._x(self._k), self._x(self._k + 1), step, self._odo)
        )
        self._pose_guess = self._pose_guess.compose(step)
        self._k += 1
        self._values.insert(self._x(self._k), self._pose_guess)
        return self._k

    def observe(self, name: str, bearing: float, range_: float) -> None:
        """A percept of object ``name`` at ``(bearing, range)`` from the current pose."""
        gtsam = _gtsam()
        if not (np.isfinite(bearing) and np.isfinite(range_) and range_ > 0):
            raise BeliefError(f"bad bearing/range ({bearing}, {range_}) for {name!r}")
        if name not in self._landmarks:
            j = len(self._landmarks)
            self._landmarks[name] = j
            guess = self._pose_guess.transformFrom(
                gtsam.Point2(range_ * np.cos(bearing), range_ * np.sin(bearing))
            )
            self._values.insert(self._l(j), guess)
        lk = self._l(self._landmarks[name])
        self._graph.push_back(
            gtsam.BearingRangeFactor2D(self._x(self._k), lk, gtsam.Rot2(bearing), range_, self._br)
        )

    def update(self) -> None:
        """Run one ISAM2 update with the factors added since the last one."""
        gtsam = _gtsam()
        self._isam.update(self._graph, self._values)
        self._graph = gtsam.NonlinearFactorGraph()
        self._values = gtsam.Values()
        self._estimate = self._isam.calculateEstimate()
        self._pose_guess = self._estimate.atPose2(self._x(self._k))

    def _ready(self) -> Any:
        if self._graph.size() or self._values.size():
            self.update()
        return self._estimate

    def _key(self, name: str) -> int:
        if name not in self._landmarks:
            raise UnknownFluentError(f"no landmark {name!r}; have {sorted(self._landmarks)}")
        return self._l(self._landmarks[name])

    def landmark(self, name: str) -> tuple[FloatArray, FloatArray]:
        """Mean and marginal covariance (ISAM2's, at its linearization point)."""
        est = self._ready()
        k = self._key(name)
        return np.asarray(est.atPoint2(k), float), np.asarray(
            self._isam.marginalCovariance(k), float
        )

    def pose(self) -> tuple[FloatArray, FloatArray]:
        """Mean ``(x, y, theta)`` and covariance of the current robot pose."""
        est = self._ready()
        p = est.atPose2(self._x(self._k))
        return np.array([p.x(), p.y(), p.theta()]), np.asarray(
            self._isam.marginalCovariance(self._x(self._k)), float
        )

    def joint(self, a: str, b: str) -> FloatArray:
        """The 4x4 joint covariance of two objects' positions (relinearized at the estimate).

        Its diagonal blocks can differ from :meth:`landmark`'s by about 1 %
        (ISAM2 keeps an older linearization point).
        """
        gtsam = _gtsam()
        est = self._ready()
        kv = gtsam.KeyVector()
        kv.append(self._key(a))
        kv.append(self._key(b))
        m = gtsam.Marginals(self._isam.getFactorsUnsafe(), est)
        return np.asarray(m.jointMarginalCovariance(kv).fullMatrix(), float)

    def near(self, a: str, b: str, spec: RelationSpec | None = None) -> float:
        """Degree of ``(near a b)`` from the joint estimate (correlations included)."""
        s = spec or DEFAULT_VOCABULARY.relation("near")
        ma, _ = self.landmark(a)
        mb, _ = self.landmark(b)
        j = self.joint(a, b)  # one linearization for all blocks (keeps the difference PSD)
        return near_degree(s, ma, j[:2, :2], mb, j[2:, 2:], cross=j[:2, 2:])

    def percept(
        self, name: str, pid: str, properties: Mapping[str, str] | None = None, time: float = 0.0
    ) -> Percept:
        """A percept at the landmark's estimate, with its marginal covariance."""
        mean, cov = self.landmark(name)
        props: dict[str, Mapping[str, float]] = {k: {v: 1.0} for k, v in (properties or {}).items()}
        return Percept(pid, properties=props, position=mean, covariance=cov,
                       time=time)  # fmt: skip

    def names(self) -> tuple[str, ...]:
        """The landmarks, in order of first observation."""
        return tuple(self._landmarks)

    def _repr_markdown_(self) -> str:
        rows = ["| object | position | sd (m) |", "|---|---|---|"]
        for n in self._landmarks:
            m, c = self.landmark(n)
            rows.append(f"| {n} | {np.round(m, 3).tolist()} | "
                        f"{np.round(np.sqrt(np.diag(c)), 3).tolist()} |")  # fmt: skip
        return "\n".join(rows)
