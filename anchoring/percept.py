"""Percepts: what a sensor reports about one perceived object.

Paper §2: anchoring connects symbols to *percepts*, the perceptual
representations a sensor produces (a region of a segmented image, an e-nose
sample). A :class:`Percept` carries

* an ``id`` (``"pi1"``) that names the perceived object across modalities;
* the ``modality`` that produced it (``"vision"``, ``"olfaction"``);
* the *observed* properties, each a distribution over values (a certain value
  is a distribution with one entry of mass 1; ``{"red": 0.8}`` is red with
  confidence 0.8, the remaining 0.2 on "some other value");
* properties known to be *unobserved*, the paper's ``(mark pi2 = t f)``
  (every property a description names that the percept does not observe is
  unobserved too; listing it just says so explicitly);
* an estimated position (1-D, 2 or 3 coordinates, metres) with covariance;
* the viewpoint (a place name or a pose label) and the time of the observation;
* relation degrees a sensor reported directly (``touching``), by relation
  name and the other percept's id;
* optionally, the measurement behind the position as the detector made it: a
  :class:`~anchoring.measurement.RelativeMeasurement` (bearing and range in
  the robot frame, with covariance, stamped with the robot pose), which
  :class:`belief.localization.PoseGraph` places in the world through the
  robot's uncertain pose.

Percepts are immutable values; invalid data (NaN or infinite coordinates, a
covariance that is not symmetric positive definite, a distribution with
negative mass or summing past 1) raise :class:`InvalidPerceptError` naming the
percept and the field.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass, replace
from types import MappingProxyType

import numpy as np
import numpy.typing as npt

from anchoring._checks import checked_covariance
from anchoring._typing import FloatArray
from anchoring.errors import InvalidPerceptError
from anchoring.measurement import RelativeMeasurement
from anchoring.sexpr import is_atom
from anchoring.vocabulary import Vocabulary

__all__ = ["Percept", "ValueDistribution"]

ValueDistribution = Mapping[str, float]
"""Observed value -> probability (the masses sum to at most 1)."""

_TOL = 1e-9


def _distribution(pid: str, name: str, raw: object) -> Mapping[str, float]:
    if isinstance(raw, str):
        return MappingProxyType({raw: 1.0})
    if not isinstance(raw, Mapping) or not raw:
        raise InvalidPerceptError(
            f"percept {pid!r}: property {name!r} must be a value or a non-empty "
            f"mapping value -> probability, got {raw!r}"
        )
    out: dict[str, float] = {}
    for v, p in raw.items():
        if not isinstance(v, str) or not v:
            raise InvalidPerceptError(f"percept {pid!r}: property {name!r} has a bad value {v!r}")
        try:
            q = float(p)
        except (TypeError, ValueError):
            raise InvalidPerceptError(
                f"percept {pid!r}: property {name!r} value {v!r} has a non-numeric mass {p!r}"
            ) from None
        if not np.isfinite(q) or q < 0.0:
            raise InvalidPerceptError(
                f"percept {pid!r}: property {name!r} value {v!r} has mass {q}, expected a "
                "finite number >= 0"
            )
        out[v] = q
    total = sum(out.values())
    if total > 1.0 + 1e-6:
        raise InvalidPerceptError(
            f"percept {pid!r}: property {name!r} masses sum to {total:.6g} > 1"
        )
    if total <= 0.0:
        raise InvalidPerceptError(f"percept {pid!r}: property {name!r} has no mass on any value")
    return MappingProxyType(out)


def _vector(pid: str, raw: object) -> FloatArray:
    try:
        arr = np.array(raw, dtype=np.float64)
    except (TypeError, ValueError):
        raise InvalidPerceptError(f"percept {pid!r}: position {raw!r} is not numeric") from None
    if arr.ndim != 1 or arr.shape[0] not in (2, 3):
        raise InvalidPerceptError(
            f"percept {pid!r}: position must be a 1-D array of 2 or 3 coordinates, got "
            f"shape {arr.shape}"
        )
    if not np.all(np.isfinite(arr)):
        raise InvalidPerceptError(f"percept {pid!r}: position {arr.tolist()} is not finite")
    arr.flags.writeable = False
    return arr


def _covariance(pid: str, raw: object, dim: int) -> FloatArray:
    return checked_covariance(
        raw, dim, f"percept {pid!r}", InvalidPerceptError, " to match the position"
    )


@dataclass(frozen=True, slots=True, eq=False, init=False)
class Percept:
    """One perceived object as one sensor saw it at one time.

    Parameters
    ----------
    id : str
        The perceived object's name, e.g. ``"pi1"``.
    modality : str
        The producing sensor's modality.
    properties : mapping of str to (str or mapping of str to float)
        Observed properties: a value, or a distribution over values.
    position : array_like, shape (2,) or (3,), optional
        Estimated position in metres (world frame).
    covariance : array_like, shape (d, d), optional
        Covariance of ``position``; defaults to 0.01 m^2 on each axis when a
        position is given.
    unobserved : iterable of str
        Properties explicitly not observed (``= t f``).
    viewpoint : str, optional
        Where the robot was (a place name such as ``"r1_2"``).
    time : float
        Observation time in seconds.
    relations : mapping of (str, str) to float
        Relation degrees reported by a sensor: ``{("touching", "pi3"): 0.9}``.
    measurement : RelativeMeasurement, optional
        The robot-relative measurement that ``position`` was computed from
        (it needs a position: ``position`` stays the world-frame estimate).
    """

    id: str
    modality: str
    properties: Mapping[str, Mapping[str, float]]
    position: FloatArray | None
    covariance: FloatArray | None
    unobserved: frozenset[str]
    viewpoint: str | None
    time: float
    relations: Mapping[tuple[str, str], float]
    measurement: RelativeMeasurement | None

    def __init__(
        self,
        id: str,
        modality: str = "vision",
        properties: Mapping[str, str | Mapping[str, float]] | None = None,
        position: npt.ArrayLike | None = None,
        covariance: npt.ArrayLike | None = None,
        unobserved: Iterable[str] = (),
        viewpoint: str | None = None,
        time: float = 0.0,
        relations: Mapping[tuple[str, str], float] | None = None,
        measurement: RelativeMeasurement | None = None,
    ) -> None:
        # An explicit __init__ so that the parameters accept what users write
        # (plain values, lists) while the attributes keep the checked types.
        for name, value in (
            ("id", id),
            ("modality", modality),
            ("properties", {} if properties is None else properties),
            ("position", position),
            ("covariance", covariance),
            ("unobserved", unobserved),
            ("viewpoint", viewpoint),
            ("time", time),
            ("relations", {} if relations is None else relations),
            ("measurement", measurement),
        ):
            object.__setattr__(self, name, value)
        self.__post_init__()

    def __post_init__(self) -> None:
        pid = self.id
        if not is_atom(pid):
            raise InvalidPerceptError(f"percept id {pid!r} is not a valid atom")
        if not isinstance(self.modality, str) or not self.modality:
            raise InvalidPerceptError(f"percept {pid!r}: modality must be a non-empty string")
        if not isinstance(self.properties, Mapping):
            raise InvalidPerceptError(f"percept {pid!r}: properties must be a mapping")
        props = {str(k): _distribution(pid, str(k), v) for k, v in self.properties.items()}
        object.__setattr__(self, "properties", MappingProxyType(props))
        unobs = frozenset(self.unobserved)
        both = unobs & set(props)
        if both:
            raise InvalidPerceptError(
                f"percept {pid!r}: {sorted(both)} listed both as observed and unobserved"
            )
        object.__setattr__(self, "unobserved", unobs)
        if self.viewpoint is not None and not isinstance(self.viewpoint, str):
            raise InvalidPerceptError(f"percept {pid!r}: viewpoint must be a string or None")
        if self.position is None:
            if self.covariance is not None:
                raise InvalidPerceptError(f"percept {pid!r}: a covariance needs a position")
        else:
            pos = _vector(pid, self.position)
            object.__setattr__(self, "position", pos)
            raw_cov = self.covariance if self.covariance is not None else np.eye(pos.size) * 0.01
            object.__setattr__(self, "covariance", _covariance(pid, raw_cov, pos.size))
        try:
            t = float(self.time)
        except (TypeError, ValueError):
            raise InvalidPerceptError(
                f"percept {pid!r}: time {self.time!r} is not a number"
            ) from None
        if not np.isfinite(t):
            raise InvalidPerceptError(f"percept {pid!r}: time {self.time!r} is not finite")
        object.__setattr__(self, "time", t)
        rels: dict[tuple[str, str], float] = {}
        for key, deg in dict(self.relations).items():
            if not (isinstance(key, tuple) and len(key) == 2):
                raise InvalidPerceptError(
                    f"percept {pid!r}: relation keys are (name, other percept id), got {key!r}"
                )
            d = float(deg)
            if not 0.0 <= d <= 1.0:
                raise InvalidPerceptError(
                    f"percept {pid!r}: relation {key} has degree {d}, expected one in [0, 1]"
                )
            rels[(str(key[0]), str(key[1]))] = d
        object.__setattr__(self, "relations", MappingProxyType(rels))
        if self.measurement is not None:
            if not isinstance(self.measurement, RelativeMeasurement):
                raise InvalidPerceptError(
                    f"percept {pid!r}: measurement must be a RelativeMeasurement, got "
                    f"{type(self.measurement).__name__}"
                )
            if self.position is None:
                raise InvalidPerceptError(
                    f"percept {pid!r}: a measurement needs a position (its world-frame estimate)"
                )

    # ------------------------------------------------------------------ queries
    def observes(self, name: str) -> bool:
        """True when the percept reports a value for property ``name``."""
        return name in self.properties

    def most_likely(self, name: str) -> str | None:
        """The most probable observed value of ``name`` (ties: first listed)."""
        dist = self.properties.get(name)
        if not dist:
            return None
        return max(dist, key=lambda v: dist[v])

    def distance_to(self, other: Percept) -> float | None:
        """Euclidean distance between the estimated positions (over shared axes)."""
        if self.position is None or other.position is None:
            return None
        n = min(self.position.size, other.position.size)  # 2-D vs 3-D: compare on the floor
        return float(np.linalg.norm(self.position[:n] - other.position[:n]))

    # ---------------------------------------------------------------- builders
    def with_properties(self, **properties: str | Mapping[str, float]) -> Percept:
        """A copy with more (or replaced) observed properties."""
        props: dict[str, Mapping[str, float]] = dict(self.properties)
        for k, v in properties.items():
            props[k] = {v: 1.0} if isinstance(v, str) else v
        return replace(self, properties=props, unobserved=self.unobserved - set(properties))

    def merged(
        self,
        other: Percept,
        *,
        weights: Mapping[str, float] | None = None,
        newest: Iterable[str] = (),
    ) -> Percept:
        """Combine two percepts of the same perceived object: two sensors, or two looks.

        The library's one merge rule (:class:`anchoring.memory.PerceptMemory` keeps
        percepts across looks with it):

        * a property both report is the weighted average of the two distributions,
          ``self``'s with ``weights[name]`` (default 1: the number of observations
          fused into it), ``other``'s with 1, so one confused colour among three
          looks no longer rules the object out;
        * a property in ``newest`` (viewpoint-dependent, such as the mark) takes
          the later report;
        * a property only one reports keeps that report;
        * the later position (with its covariance and measurement) wins, since
          objects move; the earlier is kept when the later has none;
        * relations are united (the later wins), the modality becomes ``"a+b"``,
          the viewpoint and the time are the later ones.
        """
        if other.id != self.id:
            raise InvalidPerceptError(
                f"cannot merge percept {other.id!r} into {self.id!r}: different objects"
            )
        first, last = (self, other) if self.time <= other.time else (other, self)
        keep_last = set(newest)
        w = dict(weights or {})
        props: dict[str, Mapping[str, float]] = {}
        for name in dict.fromkeys([*first.properties, *last.properties]):
            a, b = first.properties.get(name), last.properties.get(name)
            if a is None or b is None or name in keep_last:
                props[name] = b if b is not None else a  # type: ignore[assignment]
                continue
            # self's accumulated weight goes with self, whichever is earlier
            wa, wb = (w.get(name, 1.0), 1.0) if first is self else (1.0, w.get(name, 1.0))
            values = dict.fromkeys([*a, *b])
            props[name] = {v: (wa * a.get(v, 0.0) + wb * b.get(v, 0.0)) / (wa + wb) for v in values}
        pos, cov, meas = first.position, first.covariance, first.measurement
        if last.position is not None:
            pos, cov, meas = last.position, last.covariance, last.measurement
        mods = list(dict.fromkeys([*first.modality.split("+"), *last.modality.split("+")]))
        return Percept(
            self.id,
            "+".join(mods),
            props,
            pos,
            cov,
            (first.unobserved | last.unobserved) - set(props),
            last.viewpoint or first.viewpoint,
            last.time,
            {**first.relations, **last.relations},
            meas,
        )

    # ---------------------------------------------------------------- printing
    def literals(
        self, names: Iterable[str] = (), vocabulary: Vocabulary | None = None
    ) -> list[str]:
        """The paper's literals for this percept, e.g. ``(mark pi2 = t f)``.

        Observed properties print their values with non-zero mass. Unobserved
        ones (listed in :attr:`unobserved` or in ``names``) print every value
        of their domain when ``vocabulary`` gives a closed one (the paper's
        ``= t f``: unknown), and ``?`` otherwise.
        """
        out = []
        for k, dist in self.properties.items():
            vals = " ".join(v for v, p in dist.items() if p > 0)
            out.append(f"({k} {self.id} = {vals})")
        for k in dict.fromkeys([*sorted(self.unobserved), *names]):
            if k in self.properties:
                continue
            spec = vocabulary.properties.get(k) if vocabulary is not None else None
            unknown = " ".join(spec.values) if spec is not None and spec.values else "?"
            out.append(f"({k} {self.id} = {unknown})")
        return out

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Percept):
            return NotImplemented
        return (
            self.id == other.id
            and self.modality == other.modality
            and dict(self.properties) == dict(other.properties)
            and _arr_eq(self.position, other.position)
            and _arr_eq(self.covariance, other.covariance)
            and self.unobserved == other.unobserved
            and self.viewpoint == other.viewpoint
            and self.time == other.time
            and dict(self.relations) == dict(other.relations)
            and self.measurement == other.measurement
        )

    def __hash__(self) -> int:
        return hash((self.id, self.modality, self.time, self.viewpoint))

    def __repr__(self) -> str:
        props = ", ".join(
            f"{k}={next(iter(d))}"
            if len(d) == 1 and next(iter(d.values())) == 1.0
            else f"{k}={dict(d)}"
            for k, d in self.properties.items()
        )
        pos = "" if self.position is None else f", at={np.round(self.position, 3).tolist()}"
        return f"Percept({self.id!r}, {self.modality}, {props}{pos})"


def _arr_eq(a: FloatArray | None, b: FloatArray | None) -> bool:
    if a is None or b is None:
        return a is b
    return a.shape == b.shape and bool(np.array_equal(a, b))
