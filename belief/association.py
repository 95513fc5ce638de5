"""Which perceived object is each new percept: association by Kalman tracks and properties.

A real detector gives every percept of every frame a new id (DESIGN.md: "Percept
ids are never assumed stable across looks"). :class:`TrackedMemory` keeps the
robot's perceived objects under ids of its own (``pi1``, ``pi2``, ... in the
order they are first seen: the names plans print) and associates each look's
percepts to them:

* every perceived object has a filterpy Kalman track (:class:`~belief.tracking.KalmanTrack`,
  static model: objects stay put unless someone moves them, with a small
  random-walk process noise) started at its first percept and updated by each
  percept associated to it;
* the cost of "percept ``i`` is object ``j``" is the squared Mahalanobis distance
  of the percept's position from the track's prediction plus ``-2 log`` of the
  property compatibility ``sum_v P_j(v) P_i(v)`` (floored, since a camera
  confuses a colour now and then), per property both report; a pair outside the
  position gate (chi-square, :func:`anchoring.tracks.gate_threshold`) is
  impossible;
* one optimal assignment of the look's percepts to the objects, or to "a new
  object" at the gate's cost, by ``scipy.optimize.linear_sum_assignment`` (the
  global nearest neighbour); a look never assigns two of its percepts to one
  object;
* a percept inside the gates of several objects is reported in
  :attr:`Association.ambiguous` (with every object it could be), so that the
  loop can say so rather than guess silently;
* a report without a position (an e-nose sample, a scale's reading, a contact
  seen) answers a question about an object the caller named: its sensor id is
  the one the caller passed to the robot (:meth:`TrackedMemory.sensor_id`), and
  it goes to that object.

The fused percept of each object is the library's one merge rule
(:class:`anchoring.memory.PerceptMemory`, :meth:`Percept.merged`), with the
position and covariance of its track.

``trust_ids=True`` is the simulator's stable-id oracle (an ablation): a percept
whose sensor id was seen before is that id's object, whatever its position.
"""

from __future__ import annotations

import dataclasses
import itertools
from collections.abc import Iterable, Iterator, Mapping
from dataclasses import dataclass, field

import numpy as np

from anchoring.memory import PerceptMemory
from anchoring.percept import Percept
from anchoring.relational import merge_percepts
from anchoring.vocabulary import DEFAULT_VOCABULARY, Vocabulary
from belief.errors import BeliefError
from belief.tracking import KalmanTrack

__all__ = ["Association", "TrackedMemory"]

_IMPOSSIBLE = 1e9
"""An assignment cost ``linear_sum_assignment`` never picks over a new object."""


@dataclass(frozen=True)
class Association:
    """How one look's percepts were associated.

    Attributes
    ----------
    objects : mapping of str to str
        Sensor id of each percept -> the perceived object's id.
    new : tuple of str
        Objects first seen in this look.
    ambiguous : mapping of str to tuple of str
        Sensor id -> every object whose gate (and properties) it fits, when it
        fits more than one: the assignment chose the cheapest, with doubt.
    costs : mapping of str to float
        Sensor id -> the cost of its association (0 for a new object).
    """

    objects: Mapping[str, str] = field(default_factory=dict)
    new: tuple[str, ...] = ()
    ambiguous: Mapping[str, tuple[str, ...]] = field(default_factory=dict)
    costs: Mapping[str, float] = field(default_factory=dict)


class TrackedMemory(Mapping[str, Percept]):
    """Perceived objects by the memory's own ids, each fused across the looks associated to it.

    Parameters
    ----------
    vocabulary : Vocabulary
        Which properties are viewpoint-dependent (newest report wins, not compared).
    trust_ids : bool
        The stable-id oracle (an ablation): a known sensor id is its object.
    process_noise : float
        The tracks' random walk (m^2/s per axis): how fast an object's position
        is trusted less while nobody looks.
    gate : float, optional
        The squared-Mahalanobis gate (default: chi-square 99.9 % in 2-D, 13.8;
        the camera's covariance leaves out the lever arm of the heading error).
    property_floor : float
        The least compatibility of two reports of a property (a confused colour).
    prefix : str
        Ids are ``f"{prefix}{n}"``.
    """

    def __init__(
        self,
        vocabulary: Vocabulary = DEFAULT_VOCABULARY,
        *,
        trust_ids: bool = False,
        process_noise: float = 1e-4,
        gate: float | None = None,
        property_floor: float = 0.02,
        prefix: str = "pi",
    ) -> None:
        for name, v in (("process_noise", process_noise), ("property_floor", property_floor)):
            if not (isinstance(v, int | float) and np.isfinite(v) and v >= 0):
                raise BeliefError(f"TrackedMemory: {name} must be finite and >= 0, got {v!r}")
        if not 0 < property_floor <= 1:
            raise BeliefError(
                f"TrackedMemory: property_floor must be in (0, 1], got {property_floor}"
            )
        if gate is not None and not (np.isfinite(gate) and gate > 0):
            raise BeliefError(f"TrackedMemory: gate must be finite and > 0, got {gate!r}")
        self.vocabulary = vocabulary
        self.trust_ids = trust_ids
        self.process_noise = float(process_noise)
        self.gate = float(gate) if gate is not None else 13.815511
        self.property_floor = float(property_floor)
        self.prefix = prefix
        self._fused = PerceptMemory(vocabulary)
        self._tracks: dict[str, KalmanTrack] = {}
        self._object_of: dict[str, str] = {}  # sensor id -> object id
        self._sensor_id: dict[str, str] = {}  # object id -> its newest sensor id
        self._ids = itertools.count(1)
        self._compared = frozenset(
            n for n, s in vocabulary.properties.items() if not s.viewpoint_dependent
        )
        self.last = Association()
        """The latest look's association."""
        self.ambiguous: list[tuple[float, str, tuple[str, ...]]] = []
        """Every ambiguous association so far: (time, chosen object, all it fitted)."""

    # ------------------------------------------------------------ mapping
    def __getitem__(self, oid: str) -> Percept:
        return self._fused[oid]

    def __iter__(self) -> Iterator[str]:
        return iter(self._fused)

    def __len__(self) -> int:
        return len(self._fused)

    def __repr__(self) -> str:
        return f"TrackedMemory({', '.join(self._fused)})"

    def observations(self, oid: str, name: str) -> int:
        """How many reports of property ``name`` of object ``oid`` are fused so far."""
        return self._fused.observations(oid, name)

    def sensor_id(self, oid: str) -> str:
        """The robot's id of object ``oid``'s newest percept (what to aim at, smell, turn)."""
        try:
            return self._sensor_id[oid]
        except KeyError:
            raise BeliefError(
                f"no perceived object {oid!r} (have {', '.join(self._fused) or 'none'})"
            ) from None

    def object_of(self, sensor_id: str) -> str | None:
        """The object a sensor id was associated to (``None``: never seen)."""
        return self._object_of.get(sensor_id)

    def clear(self) -> None:
        """Forget every object (what was seen before the robot looked away may not hold)."""
        self._fused.clear()
        self._tracks.clear()
        self._object_of.clear()
        self._sensor_id.clear()

    # -------------------------------------------------------- association
    def _new_id(self) -> str:
        while True:
            oid = f"{self.prefix}{next(self._ids)}"
            if oid not in self._sensor_id:
                return oid

    def _track(self, p: Percept) -> KalmanTrack:
        return KalmanTrack.from_percept(p, model="static", q=self.process_noise)

    def _compatibility(self, oid: str, p: Percept) -> float:
        """``-2 log`` of how well ``p``'s property reports fit object ``oid``'s."""
        fused = self._fused[oid]
        cost = 0.0
        for name, dist in p.properties.items():
            old = fused.properties.get(name)
            if old is None or name not in self._compared:
                continue
            agree = sum(q * old.get(v, 0.0) for v, q in dist.items())
            cost += -2.0 * float(np.log(max(agree, self.property_floor)))
        return cost

    def _cost(self, oid: str, p: Percept) -> float | None:
        track = self._tracks.get(oid)
        if track is None or p.position is None or p.covariance is None:
            return None
        d2 = track.mahalanobis2(p.position, p.covariance, p.time)
        if d2 > self.gate:
            return None
        return float(d2) + self._compatibility(oid, p)

    def _assign(
        self, placed: list[Percept], taken: set[str]
    ) -> tuple[dict[str, str], dict[str, float], dict[str, list[str]]]:
        """Optimal assignment of positioned percepts to objects (or to new objects)."""
        from scipy.optimize import linear_sum_assignment

        objects = [o for o in self._tracks if o not in taken]
        n, m = len(placed), len(objects)
        if n == 0:
            return {}, {}, {}
        cost = np.full((n, m + n), _IMPOSSIBLE)
        fits: dict[str, list[str]] = {}
        for i, p in enumerate(placed):
            for j, oid in enumerate(objects):
                c = self._cost(oid, p)
                if c is not None:
                    cost[i, j] = c
                    if c <= self.gate:
                        fits.setdefault(p.id, []).append(oid)
            cost[i, m + i] = self.gate  # "a new object": no association costs more than this
        rows, cols = linear_sum_assignment(cost)
        out: dict[str, str] = {}
        costs: dict[str, float] = {}
        for i, j in zip(rows.tolist(), cols.tolist(), strict=True):
            if j < m and cost[i, j] < self.gate:
                out[placed[i].id] = objects[j]
                costs[placed[i].id] = float(cost[i, j])
        return out, costs, {sid: fit for sid, fit in fits.items() if len(fit) > 1 and sid in out}

    def see(self, percepts: Iterable[Percept]) -> set[str]:
        """Associate and fuse one look's percepts; returns the ids of the objects new in it.

        :attr:`last` holds the association and :meth:`view` the look in objects' ids.
        """
        ps = merge_percepts(percepts)
        taken: set[str] = set()
        assigned: dict[str, str] = {}
        placed: list[Percept] = []
        for p in ps:
            known = self._object_of.get(p.id)
            positioned = p.position is not None and p.covariance is not None
            if known is not None and (self.trust_ids or not positioned) and known in self._fused:
                assigned[p.id] = known  # the oracle, or a report about an object asked for
                taken.add(known)
            elif positioned:
                placed.append(p)
            else:
                raise BeliefError(
                    f"percept {p.id!r} has no position and is about no object seen before: "
                    "it cannot be associated"
                )
        matched, costs, fits = self._assign(placed, taken)
        assigned.update(matched)
        new: list[str] = []
        for p in placed:
            if p.id not in assigned:
                oid = self._new_id()
                assigned[p.id] = oid
                new.append(oid)
        renamed = [self._as_object(p, assigned) for p in ps]
        self._fused.see(renamed)
        for p, q in zip(ps, renamed, strict=True):
            oid = assigned[p.id]
            self._object_of[p.id] = oid
            self._sensor_id[oid] = p.id
            if q.position is not None and q.covariance is not None:
                track = self._tracks.get(oid)
                if track is None:
                    self._tracks[oid] = self._track(q)
                else:
                    track.update(q.position, q.covariance, q.time)
            self._placed(oid)
        ambiguous = {
            sid: (assigned[sid], *(o for o in fit if o != assigned[sid]))
            for sid, fit in fits.items()
        }
        for sid, fit in ambiguous.items():
            self.ambiguous.append((self._fused[assigned[sid]].time, assigned[sid], fit))
        self.last = Association(dict(assigned), tuple(new), ambiguous, costs)
        return set(new)

    def _as_object(self, p: Percept, assigned: Mapping[str, str]) -> Percept:
        """``p`` under its object's id, its relations' other ends too."""
        relations = {
            (name, assigned.get(other) or self._object_of.get(other, other)): d
            for (name, other), d in p.relations.items()
        }
        return dataclasses.replace(p, id=assigned[p.id], relations=relations)

    def _placed(self, oid: str) -> None:
        """The fused percept takes its track's position and covariance."""
        track = self._tracks.get(oid)
        if track is None:
            return
        mean, cov = track.predict(track.time)
        self._fused.place(oid, mean, cov)

    def view(self, percepts: Iterable[Percept]) -> list[Percept]:
        """A look's percepts (already :meth:`see`-n) under their objects' ids."""
        return [self._as_object(p, self._object_of) for p in merge_percepts(percepts)]
