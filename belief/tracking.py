"""Kalman position tracks (filterpy) for Track and Reacquire.

Paper §2: Track keeps an anchor's position up to date from new percepts, and
Reacquire finds an object again after it was out of view, from its
predicted position; experiment b (§5) is the hard case, where the gas bottles
were moved while the robot was away. :class:`KalmanTrack` implements the
anchoring core's :class:`~anchoring.tracks.PositionTrack` protocol with a
filterpy ``KalmanFilter``:

* a *static* model (the object stays put; its position uncertainty grows as a
  random walk, ``q`` m^2/s per axis) or a *constant-velocity* model (state
  ``[position, velocity]``, white-noise acceleration of spectral density
  ``q``);
* gating on the squared Mahalanobis distance of a measurement from the
  *predicted* state (computed here: filterpy's ``S`` and ``mahalanobis`` are
  only valid after ``update``); a percept outside the gate is not the object,
  or the object was displaced;
* association likelihoods ``N(z; H x, H P H^T + R)`` for the discrete belief's
  ``(anchor s)`` (with a clutter density for ``f``).

1-D numpy arrays go in and out. filterpy (about 1.4 s to import) is imported
when the first track is made, never by ``import belief``.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from functools import partial
from typing import Any, Literal

import numpy as np

from anchoring._markdown import markdown_table
from anchoring._typing import FloatArray
from anchoring.errors import InvalidPerceptError
from anchoring.percept import Percept
from anchoring.tracks import gate_threshold
from belief.errors import BeliefError

__all__ = ["KalmanTrack", "association_likelihoods", "kalman_track_factory"]

Model = Literal["static", "cv"]


def _vec(x: object, dim: int, what: str) -> FloatArray:
    a = _array(x, what)
    if a.ndim != 1 or a.size < dim:
        raise BeliefError(f"{what} must be a 1-D array of at least {dim} values, got {a.shape}")
    return np.array(a[:dim])


def _array(x: object, what: str) -> FloatArray:
    try:
        return np.asarray(x, dtype=np.float64)
    except (TypeError, ValueError, OverflowError):
        raise BeliefError(f"KalmanTrack: {what} must be an array of numbers, got {x!r}") from None


def _number(v: object, what: str) -> float:
    if isinstance(v, bool) or not isinstance(v, int | float | np.integer | np.floating):
        raise BeliefError(f"KalmanTrack: {what} must be a number, got {v!r}")
    f = float(v)
    if not np.isfinite(f):
        raise BeliefError(f"KalmanTrack: {what} must be finite, got {v!r}")
    return f


def _pd(p: FloatArray) -> bool:
    try:
        np.linalg.cholesky(p)
    except np.linalg.LinAlgError:
        return False
    return True


def _mat(x: object, dim: int, what: str) -> FloatArray:
    a = _array(x, what)
    if a.ndim != 2 or a.shape[0] < dim or a.shape[1] < dim:
        raise BeliefError(f"{what} must be at least {dim}x{dim}, got {a.shape}")
    return np.array(a[:dim, :dim])


class KalmanTrack:
    """A filterpy Kalman filter on an object's position (implements ``PositionTrack``).

    Parameters
    ----------
    position : array_like, shape (d,)
        Initial position (d = 2 or 3).
    covariance : array_like, shape (d, d)
        Its covariance.
    time : float
        When it was measured (s).
    model : {"static", "cv"}
        Static (random walk) or constant velocity.
    q : float
        Process noise: m^2/s per axis (static) or acceleration spectral
        density m^2/s^3 (cv). Default 1e-3 (static), 0.05 (cv).
    velocity_sd : float
        Initial velocity standard deviation (cv only), m/s.
    """

    def __init__(
        self,
        position: FloatArray | Sequence[float],
        covariance: FloatArray | Sequence[Sequence[float]],
        time: float = 0.0,
        *,
        model: Model = "static",
        q: float | None = None,
        velocity_sd: float = 0.5,
    ) -> None:
        from filterpy.kalman import KalmanFilter

        x = _array(position, "position")
        if x.ndim != 1 or x.size not in (2, 3):
            raise BeliefError(f"position must be a 1-D array of 2 or 3 values, got {x.shape}")
        d = x.size
        p = _mat(covariance, d, "covariance")
        if not (np.all(np.isfinite(x)) and np.all(np.isfinite(p))):
            raise BeliefError("KalmanTrack: position and covariance must be finite")
        if not np.allclose(p, p.T, rtol=1e-9, atol=1e-12) or not _pd(p):
            raise BeliefError("KalmanTrack: covariance must be symmetric positive definite")
        if model not in ("static", "cv"):
            raise BeliefError(f"model must be 'static' or 'cv', not {model!r}")
        time = _number(time, "time")
        velocity_sd = _number(velocity_sd, "velocity_sd")
        if not velocity_sd > 0:
            raise BeliefError(f"KalmanTrack: velocity_sd must be > 0, got {velocity_sd}")
        self.dim = d
        self.model: Model = model
        self.q = _number(q, "q") if q is not None else (1e-3 if model == "static" else 0.05)
        if not np.isfinite(self.q) or self.q < 0:
            raise BeliefError(f"q must be finite and >= 0, got {self.q}")
        n = d if model == "static" else 2 * d
        kf = KalmanFilter(dim_x=n, dim_z=d)
        kf.H = np.hstack([np.eye(d), np.zeros((d, n - d))])
        kf.x = np.concatenate([x, np.zeros(n - d)])
        big = np.zeros((n, n))
        big[:d, :d] = p
        if n > d:
            big[d:, d:] = np.eye(d) * velocity_sd**2
        kf.P = big
        kf.R = p.copy()
        self._kf: Any = kf
        self._t = float(time)

    # ------------------------------------------------------------ model
    def _fq(self, dt: float) -> tuple[FloatArray, FloatArray]:
        d = self.dim
        if self.model == "static":
            return np.eye(d), np.asarray(np.eye(d) * self.q * dt, dtype=np.float64)
        f = np.eye(2 * d)
        f[:d, d:] = np.eye(d) * dt
        blk = self.q * np.array([[dt**3 / 3, dt**2 / 2], [dt**2 / 2, dt]])
        return f, np.asarray(np.kron(blk, np.eye(d)), dtype=np.float64)

    def _predicted(self, time: float) -> tuple[FloatArray, FloatArray]:
        dt = max(0.0, float(time) - self._t)
        f, qm = self._fq(dt)
        x = np.asarray(f @ self._kf.x, dtype=np.float64)
        p = np.asarray(f @ self._kf.P @ f.T + qm, dtype=np.float64)
        return x, p

    # ------------------------------------------------------- PositionTrack
    @property
    def time(self) -> float:
        """Time of the last update."""
        return self._t

    @property
    def state(self) -> FloatArray:
        """The filter state (position, and velocity for cv), a copy."""
        return np.array(self._kf.x, dtype=np.float64)

    def predict(self, time: float) -> tuple[FloatArray, FloatArray]:
        """Predicted position mean and covariance at ``time`` (state unchanged)."""
        x, p = self._predicted(time)
        d = self.dim
        return x[:d].copy(), p[:d, :d].copy()

    def innovation(
        self, position: FloatArray, covariance: FloatArray, time: float
    ) -> tuple[FloatArray, FloatArray]:
        """Innovation ``y = z - H x`` and its covariance ``S = H P H^T + R`` at ``time``."""
        z = _vec(position, self.dim, "position")
        r = _mat(covariance, self.dim, "covariance")
        mean, cov = self.predict(time)
        return z - mean, cov + r

    def mahalanobis2(self, position: FloatArray, covariance: FloatArray, time: float) -> float:
        """Squared Mahalanobis distance of a measurement from the prediction."""
        y, s = self.innovation(position, covariance, time)
        return float(y @ np.linalg.solve(s, y))

    def log_likelihood(self, position: FloatArray, covariance: FloatArray, time: float) -> float:
        """``log N(z; H x, S)`` at the predicted state."""
        y, s = self.innovation(position, covariance, time)
        _, logdet = np.linalg.slogdet(2 * np.pi * s)
        return float(-0.5 * (y @ np.linalg.solve(s, y) + logdet))

    def gate(self, position: FloatArray, covariance: FloatArray, time: float) -> bool:
        """True when the measurement is inside the chi-square 99 % gate."""
        return self.mahalanobis2(position, covariance, time) <= gate_threshold(self.dim)

    def displaced(self, position: FloatArray, covariance: FloatArray, time: float) -> bool:
        """True when a measurement of this object (known by other means) is outside the gate.

        That is the paper's experiment b: the object was moved while out of view.
        """
        return not self.gate(position, covariance, time)

    def update(self, position: FloatArray, covariance: FloatArray, time: float) -> None:
        """Predict to ``time`` and fuse a measured position with covariance ``R``."""
        z = _vec(position, self.dim, "position")
        r = _mat(covariance, self.dim, "covariance")
        if not np.all(np.isfinite(z)) or not np.all(np.isfinite(r)):
            raise BeliefError("measurement and covariance must be finite")
        dt = max(0.0, float(time) - self._t)
        f, qm = self._fq(dt)
        self._kf.F = f
        self._kf.Q = qm
        self._kf.predict()
        self._kf.update(z, R=r)
        self._t = max(self._t, float(time))

    # ---------------------------------------------------------- helpers
    @classmethod
    def from_percept(
        cls, percept: Percept, *, model: Model = "static", q: float | None = None
    ) -> KalmanTrack:
        """A track started at a percept's position."""
        if percept.position is None or percept.covariance is None:
            raise InvalidPerceptError(f"percept {percept.id!r} has no position to track")
        d = min(percept.position.size, 3)
        return cls(percept.position[:d], percept.covariance[:d, :d], percept.time, model=model, q=q)

    def _repr_markdown_(self) -> str:
        mean, cov = self.predict(self._t)
        sd = np.sqrt(np.diag(cov))
        return markdown_table(
            ["track", "model", "t", "position", "sd"],
            [
                [
                    "Kalman",
                    self.model,
                    f"{self._t:g}",
                    np.round(mean, 3).tolist(),
                    np.round(sd, 3).tolist(),
                ]
            ],
        )

    def __repr__(self) -> str:
        mean, cov = self.predict(self._t)
        sd = np.round(np.sqrt(np.diag(cov)), 3).tolist()
        return f"KalmanTrack({self.model}, at={np.round(mean, 3).tolist()}, sd={sd}, t={self._t:g})"


def kalman_track_factory(
    model: Model = "static", q: float | None = None
) -> Callable[[Percept], KalmanTrack]:
    """A ``track_factory`` for :class:`anchoring.AnchorStore`: Kalman tracks per anchor.

    The factory is a :func:`functools.partial` of :meth:`KalmanTrack.from_percept`,
    so a store that holds it pickles (trials run in worker processes).
    """
    if model not in ("static", "cv"):
        raise BeliefError(f"model must be 'static' or 'cv', not {model!r}")
    if q is not None:
        q = _number(q, "q")
        if q < 0:
            raise BeliefError(f"q must be finite and >= 0, got {q}")
    return partial(KalmanTrack.from_percept, model=model, q=q)


def association_likelihoods(
    track: KalmanTrack,
    percepts: Sequence[Percept],
    time: float,
    *,
    clutter_density: float = 0.05,
    gated: bool = True,
) -> dict[str, float]:
    """Position evidence for ``(anchor s)``: ``N(z_i; H x, S_i)`` per percept, and ``f``.

    Percepts outside the gate (when ``gated``) get 0; ``f`` ("none of them
    is the object") gets ``clutter_density`` (per m^2 in 2-D), the density
    of a percept that is not the object. Feed the result to
    :meth:`belief.discrete.AnchorBelief.add_anchor_likelihood`.
    """
    out: dict[str, float] = {}
    for p in percepts:
        if p.position is None or p.covariance is None:
            out[p.id] = clutter_density  # no position: the position says nothing
            continue
        if gated and not track.gate(p.position, p.covariance, time):
            out[p.id] = 0.0
            continue
        out[p.id] = float(np.exp(track.log_likelihood(p.position, p.covariance, time)))
    out["f"] = clutter_density
    return out
