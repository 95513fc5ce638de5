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
* every object carries an *existence* probability (a track-existence filter, as
  in IPDA trackers): a first sighting gives ``new_existence``, every later look
  that reports it raises it (a false detection rarely repeats where the object
  is), and every look whose :class:`~anchoring.measurement.FieldOfView` shows
  its predicted position well inside the image, in front of the walls and not
  behind a nearer object or furniture, without reporting it lowers it by the
  detector's miss rate (an image that reports nothing at all is a lost image,
  not evidence). Below ``drop_existence`` the object is dropped
  (:attr:`Association.lost`): a false detection, or an object that is gone (a
  person carried it away). A percept placed where the image could not have
  shown it (behind the camera, beyond its range or the walls of the robot's
  room, with ``wall_margin`` and 15 degrees to spare) is a wrong position: it is
  refused (:attr:`Association.refused`);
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

from anchoring.measurement import FieldOfView
from anchoring.memory import PerceptMemory
from anchoring.percept import Percept
from anchoring.relational import merge_percepts
from anchoring.tracks import chi2_gate
from anchoring.vocabulary import DEFAULT_VOCABULARY, Vocabulary
from belief.errors import BeliefError
from belief.tracking import KalmanTrack

__all__ = ["GATE_PROBABILITY", "Association", "TrackedMemory"]

GATE_PROBABILITY = 0.999
"""The association's position gate keeps this share of an object's true measurements.

The gate is :func:`anchoring.tracks.chi2_gate` of it in 2-D (13.8).
"""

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
        Sensor id -> the cost of its association (absent for a new object).
    offset : tuple of float
        The look's estimated self-localization offset ``(dx, dy)`` (metres), added to
        its percepts' positions: ``(0, 0)`` unless the look fits the objects better so.
    missed : tuple of str
        Objects the look should have shown and did not report.
    lost : tuple of str
        Objects dropped after this look: their existence fell below ``drop_existence``.
    refused : tuple of str
        Sensor ids of percepts placed where the look's field of view could not show them.
    """

    objects: Mapping[str, str] = field(default_factory=dict)
    new: tuple[str, ...] = ()
    ambiguous: Mapping[str, tuple[str, ...]] = field(default_factory=dict)
    costs: Mapping[str, float] = field(default_factory=dict)
    offset: tuple[float, ...] = (0.0, 0.0)
    missed: tuple[str, ...] = ()
    lost: tuple[str, ...] = ()
    refused: tuple[str, ...] = ()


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
    localization_sd : float
        The prior spread (m) of a look's self-localization offset.
    max_offset : float
        The largest offset (m) a look is searched for.
    pose_sd : (float, float)
        The believed pose's everyday uncertainty: position (m) and heading (rad), through
        which a percept's relative measurement is placed in the world.
    detection : float
        How often the detector reports an object its field of view shows (one minus
        its miss rate, partial views and segmentation failures included).
    new_existence : float
        The existence probability of an object seen once.
    clutter : float
        How much likelier a repeated report is of a real object than of a false one
        (the inverse: each report multiplies the odds of existence by ``1 / clutter``).
    drop_existence : float
        Objects whose existence falls below it are dropped.
    wall_margin : float
        How far (m) beyond the walls or the camera's range a percept may be placed
        (localization and measurement error) before it is refused.
    prefix : str
        Ids are ``f"{prefix}{n}"``.
    """

    _OUTSIDE_ANGLE = float(np.radians(15.0))
    """How far (rad) outside the camera's cone a percept may be placed before it is refused
    (an object half in the image, its centre outside; the heading's error)."""

    def __init__(
        self,
        vocabulary: Vocabulary = DEFAULT_VOCABULARY,
        *,
        trust_ids: bool = False,
        process_noise: float = 1e-4,
        gate: float | None = None,
        property_floor: float = 0.02,
        localization_sd: float = 0.1,
        max_offset: float = 1.0,
        pose_sd: tuple[float, float] = (0.04, 0.02),
        detection: float = 0.9,
        new_existence: float = 0.5,
        clutter: float = 0.1,
        drop_existence: float = 0.05,
        wall_margin: float = 0.5,
        prefix: str = "pi",
    ) -> None:
        for name, v in (
            ("process_noise", process_noise),
            ("property_floor", property_floor),
            ("localization_sd", localization_sd),
            ("max_offset", max_offset),
        ):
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
        self.gate = float(gate) if gate is not None else chi2_gate(2, GATE_PROBABILITY)
        self.property_floor = float(property_floor)
        if not localization_sd > 0:
            raise BeliefError(f"TrackedMemory: localization_sd must be > 0, got {localization_sd}")
        self.localization_sd = float(localization_sd)
        self.max_offset = float(max_offset)
        if len(pose_sd) != 2 or not all(np.isfinite(v) and v >= 0 for v in pose_sd):
            raise BeliefError(
                f"TrackedMemory: pose_sd must be two finite sds >= 0, got {pose_sd!r}"
            )
        self.pose_sd = (float(pose_sd[0]), float(pose_sd[1]))
        for name, v in (
            ("detection", detection),
            ("new_existence", new_existence),
            ("clutter", clutter),
            ("drop_existence", drop_existence),
        ):
            if not (isinstance(v, int | float) and 0.0 < v < 1.0):
                raise BeliefError(f"TrackedMemory: {name} must be in (0, 1), got {v!r}")
        if not drop_existence < new_existence:
            raise BeliefError(
                f"TrackedMemory: drop_existence ({drop_existence}) must be below "
                f"new_existence ({new_existence})"
            )
        if not (isinstance(wall_margin, int | float) and np.isfinite(wall_margin)):
            raise BeliefError(f"TrackedMemory: wall_margin must be finite, got {wall_margin!r}")
        self.detection = float(detection)
        self.new_existence = float(new_existence)
        self.clutter = float(clutter)
        self.drop_existence = float(drop_existence)
        self.wall_margin = float(wall_margin)
        self.prefix = prefix
        self._existence: dict[str, float] = {}
        self.dropped: set[str] = set()
        """Every object dropped so far (its id is never given again)."""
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
            raise self._unknown(oid) from None

    def object_of(self, sensor_id: str) -> str | None:
        """The object a sensor id was associated to (``None``: never seen)."""
        return self._object_of.get(sensor_id)

    def existence(self, oid: str) -> float:
        """The probability that perceived object ``oid`` exists (is not a false detection)."""
        try:
            return self._existence[oid]
        except KeyError:
            raise self._unknown(oid) from None

    def _unknown(self, oid: str) -> BeliefError:
        return BeliefError(f"no perceived object {oid!r} (have {', '.join(self._fused) or 'none'})")

    def place(self, oid: str, position: np.ndarray, covariance: np.ndarray) -> None:
        """Set object ``oid``'s fused position (a pose graph's estimate); its track is kept.

        The track still gates and predicts the associations; the fused percept
        (what matching, formulation and the planner read) takes this position
        until the object's next :meth:`see`.
        """
        self._fused.place(oid, position, covariance)

    def clear(self) -> None:
        """Forget every object (what was seen before the robot looked away may not hold)."""
        self._fused.clear()
        self._tracks.clear()
        self._object_of.clear()
        self._sensor_id.clear()
        self._existence.clear()

    def _drop(self, oid: str) -> None:
        """Forget one object; its sensor ids stay known, as ids of no object."""
        self._fused.drop(oid)
        self._tracks.pop(oid, None)
        self._sensor_id.pop(oid, None)
        self._existence.pop(oid, None)
        self.dropped.add(oid)
        for sid in [s for s, o in self._object_of.items() if o == oid]:
            del self._object_of[sid]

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

    def _pair_costs(
        self, placed: list[Percept], objects: list[str], shift: np.ndarray
    ) -> np.ndarray:
        """Squared Mahalanobis distances of the (shifted) percepts from every track's prediction.

        Vectorized over the look (one batched 2x2 inverse): the offset search below asks
        for it once per candidate offset.
        """
        z = np.array([p.position[:2] for p in placed]) + shift  # type: ignore[index]
        r = np.array([p.covariance[:2, :2] for p in placed])  # type: ignore[index]
        preds = [self._tracks[o].predict(placed[0].time) for o in objects]
        mu = np.array([m[:2] for m, _ in preds])
        pc = np.array([c[:2, :2] for _, c in preds])
        diff = z[:, None, :] - mu[None, :, :]
        s_inv = np.linalg.inv(r[:, None] + pc[None, :])
        return np.asarray(np.einsum("nmi,nmij,nmj->nm", diff, s_inv, diff))

    def _offsets(
        self, placed: list[Percept], objects: list[str], props: np.ndarray
    ) -> list[np.ndarray]:
        """Candidate offsets of a whole look: none, and each compatible percept-object pair's.

        A look is taken from one pose: a self-localization error shifts all its percepts
        alike (DESIGN.md: positions relative to an uncertain robot pose). Pairs whose
        properties agree (cost < 1) propose the shift that would make them coincide, within
        ``max_offset``; rounded to 5 cm, duplicates dropped.
        """
        out = [np.zeros(2)]
        seen = {(0, 0)}
        for i, p in enumerate(placed):
            for j, oid in enumerate(objects):
                if props[i, j] >= 1.0:
                    continue
                mean, _ = self._tracks[oid].predict(p.time)
                d = mean[:2] - p.position[:2]  # type: ignore[index]
                if float(np.hypot(*d)) > self.max_offset:
                    continue
                key = (round(float(d[0]) / 0.05), round(float(d[1]) / 0.05))
                if key not in seen:
                    seen.add(key)
                    out.append(np.asarray(d, dtype=np.float64))
        return out

    def _assign(
        self, placed: list[Percept], taken: set[str]
    ) -> tuple[dict[str, str], dict[str, float], dict[str, list[str]], np.ndarray]:
        """Optimal assignment of positioned percepts to objects (or to new objects).

        Inside an object's position gate a percept is that object whatever its
        properties say (two objects cannot be where one is; a camera misreads a
        shape and a colour now and then): the properties only choose among the
        objects whose gates it is in, and "a new object" costs more than any gated
        pair. The look's offset (a self-localization error) is the candidate that
        associates the most percepts, then the cheapest with the offset's own prior
        cost ``|d|^2 / localization_sd^2``; an offset other than none must associate
        at least two percepts, and more than none does.
        """
        from scipy.optimize import linear_sum_assignment

        objects = [o for o in self._tracks if o not in taken]
        n, m = len(placed), len(objects)
        none = np.zeros(2)
        if n == 0:
            return {}, {}, {}, none
        if m == 0:
            return {}, {}, {}, none
        props = np.array([[self._compatibility(o, p) for o in objects] for p in placed])
        new_cost = self.gate + float(props.max(initial=0.0)) + 1.0
        best: tuple[tuple[int, float], dict[str, str], dict[str, float], np.ndarray, np.ndarray]
        best = ((-1, 0.0), {}, {}, none, np.zeros((n, m), dtype=bool))
        at_zero = 0
        for shift in self._offsets(placed, objects, props):
            d2 = self._pair_costs(placed, objects, shift)
            gated = d2 <= self.gate
            cost = np.full((n, m + n), _IMPOSSIBLE)
            cost[:, :m] = np.where(gated, d2 + props, _IMPOSSIBLE)
            cost[np.arange(n), m + np.arange(n)] = new_cost
            rows, cols = linear_sum_assignment(cost)
            out: dict[str, str] = {}
            costs: dict[str, float] = {}
            for i, j in zip(rows.tolist(), cols.tolist(), strict=True):
                if j < m and gated[i, j]:
                    out[placed[i].id] = objects[j]
                    costs[placed[i].id] = float(cost[i, j])
            if not np.any(shift):
                at_zero = len(out)
            elif len(out) < 2 or len(out) <= at_zero:
                continue  # an offset must explain more of the look than none does
            prior = float(shift @ shift) / self.localization_sd**2
            score = (len(out), -(sum(costs.values()) + prior))
            if score > best[0]:
                best = (score, out, costs, shift, gated)
        _, out, costs, shift, gated = best
        fits = {
            placed[i].id: [objects[j] for j in np.nonzero(gated[i])[0]]
            for i in range(n)
            if placed[i].id in out and gated[i].sum() > 1
        }
        return out, costs, fits, shift

    def _through_pose(self, p: Percept, pose: tuple[float, float, float] | None) -> Percept:
        """``p`` with the covariance of its relative measurement placed through the pose.

        A percept that carries the detector's bearing and range (with their covariance,
        segmentation error included) measured from the believed ``pose`` gets the world
        covariance ``J (S + diag(heading_sd^2, 0)) J^T + position_sd^2 I``: the
        measurement's, the lever arm of the heading's uncertainty, and the position's. A
        percept without one keeps its own.
        """
        m = p.measurement
        if pose is None or m is None or p.position is None or p.covariance is None:
            return p
        phi = float(pose[2]) + float(m.bearing)
        r = float(m.range)
        jac = np.array([[-r * np.sin(phi), np.cos(phi)], [r * np.cos(phi), np.sin(phi)]])
        sigma = np.asarray(m.covariance, dtype=np.float64) + np.diag([self.pose_sd[1] ** 2, 0.0])
        cov = np.array(p.covariance, dtype=np.float64)
        world = jac @ sigma @ jac.T + np.eye(2) * self.pose_sd[0] ** 2
        cov[:2, :2] = 0.5 * (world + world.T)
        return dataclasses.replace(p, covariance=cov)

    def see(
        self,
        percepts: Iterable[Percept],
        pose: tuple[float, float, float] | None = None,
        fov: FieldOfView | None = None,
    ) -> set[str]:
        """Associate and fuse one look's percepts; returns the ids of the objects new in it.

        ``pose`` is the robot's believed pose when the look was taken: with it, a percept's
        relative measurement gives its covariance through the pose's uncertainty
        (:meth:`_through_pose`). ``fov`` is what the look could show (a camera image; not
        for a sample or a reading about one object): percepts beyond its walls are refused,
        and the objects it shows but did not report lose existence. :attr:`last` holds the
        association and :meth:`view` the look in objects' ids.
        """
        ps = [self._through_pose(p, pose) for p in merge_percepts(percepts)]
        refused: list[str] = []
        if fov is not None and not self.trust_ids:
            kept = []
            for p in ps:
                if p.position is not None and not fov.shows(
                    p.position,
                    angle_margin=-self._OUTSIDE_ANGLE,
                    range_margin=-self.wall_margin,
                    occlusion=False,
                ):
                    refused.append(p.id)  # not where this image could have seen it
                else:
                    kept.append(p)
            ps = kept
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
        if self.trust_ids:  # the oracle: an id never seen is an object never seen
            matched: dict[str, str] = {}
            costs: dict[str, float] = {}
            fits: dict[str, list[str]] = {}
            shift = np.zeros(2)
        else:
            matched, costs, fits, shift = self._assign(placed, taken)
        if np.any(shift):  # the look was taken from a pose off by -shift: its positions too
            placed_ids = {p.id for p in placed}
            ps = [_shifted(p, shift) if p.id in placed_ids else p for p in ps]
            placed = [p for p in ps if p.id in placed_ids]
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
        seen = set(assigned.values())
        for oid in seen:
            r = self._existence.get(oid)
            self._existence[oid] = (
                self.new_existence if r is None else r / (r + (1.0 - r) * self.clutter)
            )
        # an image with nothing at all in it is a lost image (the executor takes it for a sensor
        # failure too), not evidence that everything in view is gone
        empty = not ps and not refused
        missed, lost = (
            self._missed(ps, seen, fov, shift) if fov is not None and not empty else ((), ())
        )
        self.last = Association(
            dict(assigned),
            tuple(new),
            ambiguous,
            costs,
            tuple(shift.tolist()),
            missed,
            lost,
            tuple(refused),
        )
        return set(new)

    def _missed(
        self, ps: list[Percept], seen: set[str], fov: FieldOfView, shift: np.ndarray
    ) -> tuple[tuple[str, ...], tuple[str, ...]]:
        """The objects ``fov`` shows that the look did not report: less likely to exist.

        An object counts as shown when its predicted position (in the look's frame: less
        the look's offset) is well inside the image (5 degrees and 0.3 m from the cone's
        edges and the walls) and no object the look reported, nor the map's furniture, is
        in front of it (each reported object hides a disc of 0.35 m around it). Its
        existence ``r`` becomes ``r (1 - d) / (r (1 - d) + 1 - r)`` for the detection
        probability ``d``; the objects that fall below ``drop_existence`` are dropped.
        """
        if self.trust_ids:
            return (), ()
        blockers = tuple(
            (float(p.position[0]), float(p.position[1]), 0.35) for p in ps if p.position is not None
        )
        missed: list[str] = []
        lost: list[str] = []
        for oid, track in list(self._tracks.items()):
            if oid in seen:
                continue
            mean, _ = track.predict(track.time)
            if not fov.shows(
                mean[:2] - shift,
                angle_margin=np.radians(5.0),
                range_margin=0.3,
                blockers=tuple(
                    b for b in blockers if np.hypot(b[0] - mean[0], b[1] - mean[1]) > 0.35
                ),
            ):
                continue
            missed.append(oid)
            r = self._existence.get(oid, self.new_existence)
            r = r * (1.0 - self.detection) / (r * (1.0 - self.detection) + 1.0 - r)
            self._existence[oid] = r
            if r < self.drop_existence:
                lost.append(oid)
                self._drop(oid)
        return tuple(missed), tuple(lost)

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
        return [
            self._as_object(p, self._object_of)
            for p in merge_percepts(percepts)
            if self._object_of.get(p.id) in self._fused  # not refused, nor dropped since
        ]


def _shifted(p: Percept, shift: np.ndarray) -> Percept:
    """``p`` with its position moved by ``shift`` in x and y."""
    assert p.position is not None
    pos = np.array(p.position, dtype=np.float64)
    pos[:2] += shift
    return dataclasses.replace(p, position=pos)
