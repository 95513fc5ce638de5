"""The position-track interface that Track and Reacquire use.

Paper §2: an anchor keeps the properties that re-identify its object, its
position among them; Track updates that position from new percepts, and
Reacquire finds the object again after it was out of view, using the
predicted position. This module fixes the interface, :class:`PositionTrack`,
and gives the simplest implementation, :class:`StaticTrack`: an object that
stays where it is, with position uncertainty that grows with the time since
it was last seen (a random walk). ``belief/`` implements the same protocol
with filterpy Kalman filters (static and constant-velocity models).
"""

from __future__ import annotations

import functools
from collections.abc import Callable, Mapping
from typing import Protocol, runtime_checkable

import numpy as np

from anchoring._typing import FloatArray
from anchoring.errors import InvalidParameterError, InvalidPerceptError, InvalidTrackError
from anchoring.percept import Percept

__all__ = [
    "GATE_PROBABILITY",
    "PositionTrack",
    "StaticTrack",
    "TrackFactory",
    "chi2_gate",
    "gate_threshold",
]

GATE_PROBABILITY = 0.99
"""The default Mahalanobis gate keeps this share of a track's true measurements."""


def gate_threshold(dim: int, table: Mapping[int, float] | None = None) -> float:
    """The squared-Mahalanobis gate for a ``dim``-dimensional position.

    By default :func:`chi2_gate` of :data:`GATE_PROBABILITY`; ``table`` gives the
    gates by dimension instead.

    Raises
    ------
    InvalidParameterError
        ``dim`` is not a positive integer, or ``table`` has no gate for it.
    """
    if table is None:
        return chi2_gate(dim)
    if dim not in table:
        raise InvalidParameterError(
            f"no gate for {dim}-dimensional positions (have {sorted(table)})"
        )
    return table[dim]


def chi2_gate(dim: int, probability: float = GATE_PROBABILITY) -> float:
    """The squared-Mahalanobis distance that ``probability`` of true measurements stay within.

    The chi-square quantile with ``dim`` degrees of freedom (``scipy.stats.chi2.ppf``):
    a ``dim``-dimensional Gaussian measurement's squared Mahalanobis distance from its
    mean is chi-square distributed.

    Raises
    ------
    InvalidParameterError
        ``dim`` is not a positive integer or ``probability`` is not in (0, 1).
    """
    if isinstance(dim, bool) or not isinstance(dim, int | np.integer) or dim < 1:
        raise InvalidParameterError(f"a gate needs a dimension >= 1, got {dim!r}")
    if isinstance(probability, bool) or not 0.0 < probability < 1.0:
        raise InvalidParameterError(f"a gate needs a probability in (0, 1), got {probability!r}")
    return _chi2_ppf(int(dim), float(probability))


@functools.lru_cache(maxsize=32)
def _chi2_ppf(dim: int, probability: float) -> float:
    # scipy is imported here, not at the top: ``import anchoring`` stays numpy-only and fast;
    # the cache keeps the gates a dictionary look-up on the association's hot path
    from scipy.stats import chi2

    return float(chi2.ppf(probability, dim))


@runtime_checkable
class PositionTrack(Protocol):
    """What an anchor needs from a position estimator."""

    @property
    def time(self) -> float:
        """Time of the last update."""
        ...

    def predict(self, time: float) -> tuple[FloatArray, FloatArray]:
        """Predicted position mean and covariance at ``time`` (state is unchanged)."""
        ...

    def update(self, position: FloatArray, covariance: FloatArray, time: float) -> None:
        """Fuse a measured position (with its covariance) taken at ``time``."""
        ...

    def mahalanobis2(self, position: FloatArray, covariance: FloatArray, time: float) -> float:
        """Squared Mahalanobis distance of a measurement from the prediction at ``time``."""
        ...


TrackFactory = Callable[[Percept], PositionTrack]
"""Makes a track from the percept an anchor is first linked to."""


def _finite(v: object, what: str) -> float:
    if isinstance(v, bool) or not isinstance(v, int | float | np.integer | np.floating):
        raise InvalidTrackError(f"{what} must be a number, got {v!r}")
    f = float(v)
    if not np.isfinite(f):
        raise InvalidTrackError(f"{what} must be finite, got {v!r}")
    return f


def check_state(position: object, covariance: object, what: str) -> tuple[FloatArray, FloatArray]:
    """A finite 1-D position and its finite, symmetric, positive definite covariance.

    Raises
    ------
    InvalidTrackError
        Naming ``what`` and the problem (shapes, non-numbers, NaN, not PD).
    """
    try:
        x = np.array(position, dtype=np.float64)
        p = np.array(covariance, dtype=np.float64)
    except (TypeError, ValueError, OverflowError):
        raise InvalidTrackError(
            f"{what}: position and covariance must be arrays of numbers, got "
            f"{position!r} and {covariance!r}"
        ) from None
    if x.ndim != 1 or x.size == 0 or p.shape != (x.size, x.size):
        raise InvalidTrackError(
            f"{what}: position shape {x.shape} and covariance shape {p.shape} disagree"
        )
    if not (np.all(np.isfinite(x)) and np.all(np.isfinite(p))):
        raise InvalidTrackError(f"{what}: position and covariance must be finite")
    if not np.allclose(p, p.T, rtol=1e-9, atol=1e-12):
        raise InvalidTrackError(f"{what}: covariance must be symmetric")
    try:
        np.linalg.cholesky(p)
    except np.linalg.LinAlgError:
        raise InvalidTrackError(f"{what}: covariance must be positive definite") from None
    return x, p


class StaticTrack:
    """A position that does not move, known less well as time passes.

    Parameters
    ----------
    position : array_like, shape (d,)
        Initial estimate.
    covariance : array_like, shape (d, d)
        Its covariance.
    time : float
        When it was estimated.
    process_noise : float
        Growth of the variance per second on each axis (m^2/s): how fast
        the robot should stop trusting where it last saw a movable object.
    """

    def __init__(
        self,
        position: FloatArray,
        covariance: FloatArray,
        time: float = 0.0,
        process_noise: float = 1e-3,
    ) -> None:
        x, p = check_state(position, covariance, "track")
        t = _finite(time, "track: time")
        q = _finite(process_noise, "track: process_noise")
        if q < 0:
            raise InvalidTrackError(f"track: process_noise must be finite and >= 0, got {q}")
        self._x = x
        self._p = p
        self._t = t
        self.q = q

    @classmethod
    def from_percept(cls, percept: Percept, process_noise: float = 1e-3) -> StaticTrack:
        """A track started at a percept's estimated position."""
        if percept.position is None or percept.covariance is None:
            raise InvalidPerceptError(f"percept {percept.id!r} has no position to track")
        return cls(percept.position, percept.covariance, percept.time, process_noise)

    @property
    def time(self) -> float:
        """Time of the last update."""
        return self._t

    def predict(self, time: float) -> tuple[FloatArray, FloatArray]:
        """Mean and covariance at ``time``: the variance grows by ``q`` per second."""
        dt = max(0.0, float(time) - self._t)
        return self._x.copy(), self._p + np.eye(self._x.size) * self.q * dt

    def mahalanobis2(self, position: FloatArray, covariance: FloatArray, time: float) -> float:
        """Squared Mahalanobis distance of a measurement from the prediction."""
        x, p = self.predict(time)
        z = np.asarray(position, dtype=np.float64)[: x.size]
        r = np.asarray(covariance, dtype=np.float64)[: x.size, : x.size]
        y = z - x
        return float(y @ np.linalg.solve(p + r, y))

    def update(self, position: FloatArray, covariance: FloatArray, time: float) -> None:
        """Kalman update with an identity measurement model."""
        x, p = self.predict(time)
        z = np.asarray(position, dtype=np.float64)[: x.size]
        r = np.asarray(covariance, dtype=np.float64)[: x.size, : x.size]
        s = p + r
        k = np.linalg.solve(s.T, p.T).T  # P S^-1
        self._x = x + k @ (z - x)
        i_k = np.eye(x.size) - k
        self._p = i_k @ p @ i_k.T + k @ r @ k.T  # Joseph form keeps P symmetric PD
        self._t = max(self._t, float(time))

    def __repr__(self) -> str:
        sd = np.sqrt(np.diag(self._p))
        at, sds = np.round(self._x, 3).tolist(), np.round(sd, 3).tolist()
        return f"StaticTrack(at={at}, sd={sds}, t={self._t:g})"
