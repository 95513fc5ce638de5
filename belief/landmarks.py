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

Self-localization fixes enter as priors on poses (:meth:`LandmarkMap.prior`),
observations can be taken from any earlier pose, and a landmark can be
renamed, merged into another or dropped when association changes its mind
about which object it is. :class:`belief.localization.PoseGraph` feeds this
map with a robot's stamped reports (:mod:`anchoring.measurement`).
"""

from __future__ import annotations

import functools
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from anchoring._checks import checked_covariance
from anchoring._markdown import markdown_table
from anchoring._typing import FloatArray
from anchoring.percept import Percept
from anchoring.vocabulary import DEFAULT_VOCABULARY, RelationSpec
from belief.errors import BeliefError, UnknownFluentError

__all__ = ["LandmarkMap", "near_degree"]


def _gtsam() -> Any:
    import gtsam

    return gtsam


_RELINEARIZE = 0.01
"""ISAM2's relinearization threshold (m, rad), also where :meth:`LandmarkMap.update` stops."""
_MAX_STEPS = 10
"""Most extra Gauss-Newton steps per update."""


def _covariance(raw: npt.ArrayLike, dim: int, what: str) -> FloatArray:
    """A symmetric positive definite ``(dim, dim)`` matrix, or :class:`BeliefError`."""
    return checked_covariance(raw, dim, what, BeliefError)


def _noise(raw: npt.ArrayLike, dim: int, what: str) -> Any:
    """The Gaussian noise model (gtsam) of a full covariance."""
    return _gtsam().noiseModel.Gaussian.Covariance(_covariance(raw, dim, what))


@functools.lru_cache(maxsize=8)
def _quadrature(order: int) -> tuple[FloatArray, FloatArray]:
    """Gauss-Hermite points (scaled for a standard normal) and weights on a 2-D grid, cached."""
    t, w = np.polynomial.hermite.hermgauss(order)
    u = np.sqrt(2.0) * np.stack(np.meshgrid(t, t, indexing="ij"), axis=-1).reshape(-1, 2)
    ww = np.outer(w, w).ravel() / np.pi
    u.flags.writeable = False
    ww.flags.writeable = False
    return u, ww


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
    u, ww = _quadrature(order)
    d = (mb - ma)[None, :] + u @ lchol.T
    dist = np.linalg.norm(d, axis=1)
    mu = np.array([spec.membership(float(x)) for x in dist])
    return float(np.clip(ww @ mu, 0.0, 1.0))


@dataclass(slots=True, eq=False)
class _Observation:
    """One bearing-range factor, kept so that it can be moved to another landmark."""

    pose: int
    bearing: float
    range: float
    noise: Any
    index: int = -1  # ISAM2's factor index once the factor is in


class LandmarkMap:
    """Robot poses and object landmarks estimated incrementally with ISAM2.

    The one place of the library's ISAM2 graph: poses ``x0, x1, ...``
    (a prior on the first, ``BetweenFactorPose2`` odometry, optional priors
    from self-localization fixes) and landmarks ``l0, l1, ...`` named by
    strings the caller chooses (``BearingRangeFactor2D`` per observation).
    Factors are buffered and go into ISAM2 at the next :meth:`update` or
    query. Landmarks can be renamed, merged (two names turn out to be one
    object: the factors of one move to the other) and dropped; every
    observation's factor is kept for that.

    Parameters
    ----------
    pose : tuple of float
        Initial robot pose ``(x, y, theta)``.
    pose_sd : tuple of float
        Its standard deviations (m, m, rad).
    pose_covariance : array_like, shape (3, 3), optional
        Its full covariance (instead of ``pose_sd``).
    bearing_sd, range_sd : float
        Default percept noise (rad, m) for :meth:`observe` without a covariance.
    odometry_sd : tuple of float
        Default odometry noise per step (m, m, rad) for :meth:`move` without one.
    """

    def __init__(
        self,
        pose: tuple[float, float, float] = (0.0, 0.0, 0.0),
        pose_sd: tuple[float, float, float] = (0.05, 0.05, 0.02),
        *,
        pose_covariance: npt.ArrayLike | None = None,
        bearing_sd: float = 0.02,
        range_sd: float = 0.05,
        odometry_sd: tuple[float, float, float] = (0.05, 0.05, 0.03),
    ) -> None:
        gtsam = _gtsam()
        params = gtsam.ISAM2Params()
        params.setRelinearizeThreshold(_RELINEARIZE)
        params.relinearizeSkip = 1
        self._isam = gtsam.ISAM2(params)
        self._br = gtsam.noiseModel.Diagonal.Sigmas(np.array([bearing_sd, range_sd]))
        self._odo = gtsam.noiseModel.Diagonal.Sigmas(np.array(odometry_sd, dtype=float))
        self._graph = gtsam.NonlinearFactorGraph()
        self._values = gtsam.Values()
        self._pending: list[_Observation | None] = []  # one per factor in self._graph
        self._landmarks: dict[str, int] = {}
        self._observations: dict[str, list[_Observation]] = {}
        self._next = 0  # landmark symbols are never reused (a dropped one stays gone)
        self._k = 0
        self._guesses: dict[int, Any] = {}  # pose index -> Pose2 not yet in ISAM2
        self._pose_guess = gtsam.Pose2(*pose)
        prior = (
            np.diag(np.asarray(pose_sd, float) ** 2)
            if pose_covariance is None
            else _covariance(pose_covariance, 3, "the first pose")
        )
        self._estimate: Any = None
        self._marginals: Any = None  # gtsam.Marginals of the estimate, made on demand
        self._add(
            gtsam.PriorFactorPose2(
                self._x(0), self._pose_guess, _noise(prior, 3, "the prior on pose 0")
            )
        )
        self._values.insert(self._x(0), self._pose_guess)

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

    def _add(self, factor: Any, observation: _Observation | None = None) -> None:
        self._graph.push_back(factor)
        self._pending.append(observation)

    def _pose_at(self, index: int) -> Any:
        """The current guess of pose ``index`` (Pose2)."""
        if not 0 <= index <= self._k:
            raise BeliefError(f"no pose {index}: the poses are 0..{self._k}")
        if index == self._k:
            return self._pose_guess
        if index in self._guesses:
            return self._guesses[index]
        return self._ready().atPose2(self._x(index))

    def move(
        self,
        dx: float,
        dy: float,
        dtheta: float,
        covariance: npt.ArrayLike | None = None,
    ) -> int:
        """Odometry from the current pose (its frame); returns the new pose index.

        ``covariance`` (3 x 3, over ``dx, dy, dtheta``) defaults to the
        constructor's ``odometry_sd``.
        """
        gtsam = _gtsam()
        step = gtsam.Pose2(float(dx), float(dy), float(dtheta))
        noise = self._odo if covariance is None else _noise(covariance, 3, "odometry")
        self._add(gtsam.BetweenFactorPose2(self._x(self._k), self._x(self._k + 1), step, noise))
        self._guesses[self._k] = self._pose_guess
        self._pose_guess = self._pose_guess.compose(step)
        self._k += 1
        self._values.insert(self._x(self._k), self._pose_guess)
        return self._k

    def prior(
        self,
        pose: npt.ArrayLike,
        covariance: npt.ArrayLike,
        index: int | None = None,
    ) -> None:
        """A prior on pose ``index`` (default: the current one): a self-localization fix."""
        gtsam = _gtsam()
        k = self._k if index is None else int(index)
        p = np.asarray(pose, float)
        if p.shape != (3,) or not np.all(np.isfinite(p)):
            raise BeliefError(f"a pose prior needs a finite (x, y, theta), got {p.tolist()}")
        self._pose_at(k)  # checks the index
        noise = _noise(covariance, 3, f"the prior on pose {k}")
        fixed = gtsam.Pose2(*p)
        self._add(gtsam.PriorFactorPose2(self._x(k), fixed, noise))
        if k == self._k and self._values.exists(self._x(k)):
            # a better first guess than the odometry's, for this pose and what follows
            self._values.update(self._x(k), fixed)
            self._pose_guess = fixed

    def observe(
        self,
        name: str,
        bearing: float,
        range_: float,
        *,
        covariance: npt.ArrayLike | None = None,
        pose: int | None = None,
    ) -> None:
        """A percept of object ``name`` at ``(bearing, range)`` from pose ``pose`` (default: now).

        ``covariance`` (2 x 2, over ``(bearing, range)`` as gtsam orders
        them) defaults to the constructor's ``bearing_sd`` and ``range_sd``.
        """
        gtsam = _gtsam()
        if not isinstance(name, str) or not name:
            raise BeliefError(f"a landmark's name must be a non-empty string, got {name!r}")
        if not (np.isfinite(bearing) and np.isfinite(range_) and range_ > 0):
            raise BeliefError(f"bad bearing/range ({bearing}, {range_}) for {name!r}")
        k = self._k if pose is None else int(pose)
        at = self._pose_at(k)
        noise = (
            self._br if covariance is None else _noise(covariance, 2, f"observation of {name!r}")
        )
        if name not in self._landmarks:
            self._landmarks[name] = self._next
            self._observations[name] = []
            guess = at.transformFrom(
                gtsam.Point2(range_ * np.cos(bearing), range_ * np.sin(bearing))
            )
            self._values.insert(self._l(self._next), guess)
            self._next += 1
        obs = _Observation(k, float(bearing), float(range_), noise)
        self._observations[name].append(obs)
        self._add(self._bearing_range(self._landmarks[name], obs), obs)

    def _bearing_range(self, j: int, obs: _Observation) -> Any:
        gtsam = _gtsam()
        return gtsam.BearingRangeFactor2D(
            self._x(obs.pose), self._l(j), gtsam.Rot2(obs.bearing), obs.range, obs.noise
        )

    def update(self, remove: Sequence[int] = ()) -> None:
        """Run one ISAM2 update with the factors added since the last one.

        ``remove`` lists ISAM2 factor indices to take out in the same update.
        """
        gtsam = _gtsam()
        result = self._isam.update(self._graph, self._values, list(remove))
        for obs, index in zip(self._pending, result.getNewFactorsIndices(), strict=True):
            if obs is not None:
                obs.index = int(index)
        # ISAM2 takes one Gauss-Newton step per update: step again while some variable
        # still moves by more than the relinearization threshold (a fix after a long
        # drive, or a merge, moves many poses far from their odometry guesses)
        for _ in range(_MAX_STEPS):
            if float(np.max(np.abs(self._isam.getDelta().vector()), initial=0.0)) <= _RELINEARIZE:
                break
            self._isam.update()
        self._graph = gtsam.NonlinearFactorGraph()
        self._values = gtsam.Values()
        self._pending = []
        self._guesses = {}
        self._estimate = self._isam.calculateEstimate()
        self._marginals = None
        self._pose_guess = self._estimate.atPose2(self._x(self._k))

    def _ready(self) -> Any:
        if self._graph.size() or self._values.size() or self._estimate is None:
            self.update()
        return self._estimate

    def _key(self, name: str) -> int:
        if name not in self._landmarks:
            raise UnknownFluentError(f"no landmark {name!r}; have {sorted(self._landmarks)}")
        return self._l(self._landmarks[name])

    # ------------------------------------------------------- re-keying landmarks
    def rename(self, old: str, new: str) -> None:
        """Call landmark ``old`` ``new`` from now on (the estimate is unchanged)."""
        self._key(old)
        if not isinstance(new, str) or not new:
            raise BeliefError(f"a landmark's name must be a non-empty string, got {new!r}")
        if new in self._landmarks:
            raise BeliefError(f"cannot rename {old!r} to {new!r}: {new!r} is another landmark")
        self._landmarks = {new if n == old else n: j for n, j in self._landmarks.items()}
        self._observations = {new if n == old else n: o for n, o in self._observations.items()}

    def merge(self, keep: str, other: str) -> None:
        """``keep`` and ``other`` are one object: move ``other``'s observations to ``keep``.

        Association may decide after the fact that two keys were one object;
        every bearing-range factor of ``other`` is removed from ISAM2 and
        added again on ``keep``, and ``other`` is gone (ISAM2 drops a
        variable without factors).
        """
        self._key(keep)
        self._key(other)
        if keep == other:
            raise BeliefError(f"cannot merge landmark {keep!r} with itself")
        self._ready()
        moved = self._observations.pop(other)
        del self._landmarks[other]
        self._observations[keep].extend(moved)
        removed = [obs.index for obs in moved]
        jk = self._landmarks[keep]
        for obs in moved:
            self._add(self._bearing_range(jk, obs), obs)
        self.update(remove=removed)

    def drop(self, name: str) -> None:
        """Forget landmark ``name`` and its observations (a false detection, say)."""
        self._key(name)
        self._ready()
        gone = self._observations.pop(name)
        del self._landmarks[name]
        self.update(remove=[obs.index for obs in gone])

    # ------------------------------------------------------------------ queries
    def landmark(self, name: str) -> tuple[FloatArray, FloatArray]:
        """Mean and marginal covariance (ISAM2's, at its linearization point)."""
        est = self._ready()
        k = self._key(name)
        return np.asarray(est.atPoint2(k), float), np.asarray(
            self._isam.marginalCovariance(k), float
        )

    def pose(self, index: int | None = None) -> tuple[FloatArray, FloatArray]:
        """Mean ``(x, y, theta)`` and covariance of pose ``index`` (default: the current one)."""
        k = self._k if index is None else int(index)
        self._pose_at(k)
        est = self._ready()
        p = est.atPose2(self._x(k))
        return np.array([p.x(), p.y(), p.theta()]), np.asarray(
            self._isam.marginalCovariance(self._x(k)), float
        )

    def joint(self, a: str, b: str) -> FloatArray:
        """The 4x4 joint covariance of two objects' positions (relinearized at the estimate).

        Its diagonal blocks can differ from :meth:`landmark`'s by about 1 %
        (ISAM2 keeps an older linearization point). The linearization and
        elimination (``gtsam.Marginals``) is made once per estimate and shared
        by every pair asked until the next update.
        """
        gtsam = _gtsam()
        est = self._ready()
        kv = gtsam.KeyVector()
        kv.append(self._key(a))
        kv.append(self._key(b))
        if self._marginals is None:
            self._marginals = gtsam.Marginals(self._isam.getFactorsUnsafe(), est)
        return np.asarray(self._marginals.jointMarginalCovariance(kv).fullMatrix(), float)

    def near(self, a: str, b: str, spec: RelationSpec | None = None) -> float:
        """Degree of ``(near a b)`` from the joint estimate (correlations included)."""
        s = spec or DEFAULT_VOCABULARY.relation("near")
        est = self._ready()
        ma = np.asarray(est.atPoint2(self._key(a)), float)
        mb = np.asarray(est.atPoint2(self._key(b)), float)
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
        rows = []
        for n in self._landmarks:
            m, c = self.landmark(n)
            rows.append([n, np.round(m, 3).tolist(), np.round(np.sqrt(np.diag(c)), 3).tolist()])
        return markdown_table(["object", "position", "sd (m)"], rows)
