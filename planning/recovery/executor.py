"""Executing a conditional plan on a robot (paper §4, "Plan execution").

Each plan action is translated through its ``:execute`` forms into robot and
perception tasks: ``(look-at pi2)`` has ``:execute ((aiming-at me ?y)
(anchor-find ?y))``, so the executor aims the camera at ``pi2`` and runs the
perceptual find on it, which yields the observation ``(mark! pi2 = t)`` or
``(mark! pi2 = f)``. The forms are looked up in a :class:`TaskRegistry` that a
user extends for other robots and sensors.

After each action the executor

* updates the belief over the compiled problem's worlds with the real
  observation. In the probabilistic semantics the gtsam record of the
  recovery's observations decides (:class:`belief.record.BeliefRecord`): the
  observation enters the record, and the weights are the record's posterior
  over the worlds (:meth:`~belief.record.BeliefRecord.world_weights`). Once
  the record stops (an action changed hidden state, ``(rotate ?y)``; or an
  observation it has no factor for tells worlds apart) the numpy progression
  with the planner's own outcome tables and transitions
  (:func:`planning.progression.progress`) goes on from the record's last
  posterior; it is also the belief without a record, and in the possibilistic
  semantics (possibility degrees by minimum and max-normalization, which
  gtsam's sum-product does not compute; the record is then the reports'
  probabilistic second opinion). Either way the belief that replanning
  starts from is exact;
* follows the branch of the plan that the observation selects;
* stops with an :class:`Unforeseen` event when the world does something the
  plan did not foresee (an observation no world explains, a move that ended
  elsewhere, an object that can no longer be seen): the recovery loop then
  replans from the current belief (the paper's recursive recovery).

The ``anchor`` action is the decision: the executor reports the chosen
percept (or ``f``) and the recovery loop informs the anchoring module.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field

import numpy as np

from anchoring.anchors import AnchorStore
from anchoring.description import ObjectDescription
from anchoring.matching import relation_degree
from anchoring.measurement import FieldOfView
from anchoring.percept import Percept
from anchoring.relational import merge_percepts
from anchoring.sexpr import SList, parse_one
from anchoring.vocabulary import DEFAULT_VOCABULARY, RelationSpec, Vocabulary
from belief.association import TrackedMemory
from belief.errors import BeliefError, InconsistentEvidence, PoseStampError
from belief.object_map import ObjectMap
from belief.observation import Observation
from belief.record import BeliefRecord
from belief.sensor_model import From, SensorModel
from belief.worlds import FloatArray, Semantics
from planning.errors import PlanningError
from planning.grounding import CompiledProblem, GroundAction
from planning.plan import ConditionalPlan
from planning.progression import progress
from planning.recovery.robot import MalformedReportError, Robot, checked_report

__all__ = [
    "ExecutionContext",
    "ExecutionResult",
    "Executor",
    "RecoveryRound",
    "TaskRegistry",
    "Unforeseen",
    "default_registry",
]

Observations = list[Observation]
"""What one task observed: typed literals such as ``(mark! pi2 = t)``."""


class ExecutionError(PlanningError):
    """A plan action that the executor cannot carry out (no task for a form)."""


class TaskArityError(ExecutionError, ValueError):
    """An ``:execute`` form with the wrong number of arguments for its task (names the task)."""


Arity = tuple[int, int | None]
"""The fewest and most arguments a task takes (``None``: no most)."""


@dataclass(frozen=True)
class RecoveryRound:
    """What one recovery round knows when its plan starts: set by the loop, read by the tasks.

    Attributes
    ----------
    watch : mapping of str to ObjectDescription
        Descriptions whose new matching percepts interrupt the plan (a
        candidate it did not know of came into view).
    candidates : frozenset of str
        The perceived objects the plan knows of.
    mismatched : frozenset of str
        Perceived objects that did not match when the round was formulated: if
        more looks make one match, it interrupts the plan like a new candidate.
    searched : mapping of str to (str, tuple of str)
        For a secondary object not seen yet: its relation to the primary and
        the primary's candidate percepts (``{"b1": ("near", ("pi1", "pi2"))}``).
    """

    watch: Mapping[str, ObjectDescription] = field(default_factory=dict)
    candidates: frozenset[str] = frozenset()
    mismatched: frozenset[str] = frozenset()
    searched: Mapping[str, tuple[str, tuple[str, ...]]] = field(default_factory=dict)


@dataclass
class ExecutionContext:
    """What the tasks share while a recovery runs: the robot, the anchoring module, memory.

    Attributes
    ----------
    robot : Robot
        The robot being driven.
    store : AnchorStore
        The anchoring module (the ``anchor`` decision informs it).
    descriptions : dict of str to ObjectDescription
        The description of every symbol involved (primary and secondary).
    vocabulary : Vocabulary
        For matching percepts against descriptions.
    near_threshold : float
        Degree at or above which a found object counts as near a candidate.
    sensor_retries : int
        Looks repeated when the camera reports nothing at all, before the plan
        is interrupted.
    sensor_model : SensorModel
        Which sensor observes what, from where (how a ``sense`` task reads a report).
    trust_ids : bool
        The stable-id oracle (an ablation, for a robot whose percept ids are
        stable across looks): a known id is its object. Default: association.
    percepts : TrackedMemory
        Every perceived object seen so far, under the memory's own ids, each
        percept associated to one by its Kalman track and properties and fused
        across looks (one merge rule). The robot's ids of an object's newest
        percept (what the robot aims at, smells, turns) are
        ``percepts.sensor_id(oid)``. An object with a landmark in
        :attr:`positions` has the landmark's position and covariance.
    pose_graph : bool
        Keep :attr:`positions` (default). ``False`` is the ablation: the
        percepts' world positions through the believed pose, as before issue 12.3.
    positions : ObjectMap or None
        The pose graph of the robot's odometry, fixes and each associated
        percept's relative measurement, by the memory's object ids
        (:class:`belief.object_map.ObjectMap`): the positions and covariances
        of the perceived objects and the degree of ``near`` between two of them
        (:meth:`relation_degree`) are read from it. ``None`` for a robot that
        reports no ``start_fix`` and ``odometry`` (or with ``pose_graph=False``):
        the memory's tracks and the percepts' positions are then all there is.
    round : RecoveryRound
        The current round's frozen knowledge (the loop replaces it each round).
    log : list of str
        One line per task, for reports.
    cost : float
        Cost paid so far (the robot's move costs plus the actions' own costs).
    decision : tuple of str or None
        The ``(anchor s x)`` decision, once taken.
    """

    robot: Robot
    store: AnchorStore
    descriptions: dict[str, ObjectDescription]
    vocabulary: Vocabulary = DEFAULT_VOCABULARY
    near_threshold: float = 0.5
    sensor_retries: int = 2
    sensor_model: SensorModel = field(default_factory=SensorModel.default)
    trust_ids: bool = False
    pose_graph: bool = True
    percepts: TrackedMemory = field(init=False)
    positions: ObjectMap | None = field(init=False)
    round: RecoveryRound = field(default_factory=RecoveryRound)
    log: list[str] = field(default_factory=list)
    cost: float = 0.0
    decision: tuple[str, str] | None = None
    aim: str | None = None
    """The percept the next look is aimed at (set by ``aiming-at``)."""
    last_view: list[Percept] = field(default_factory=list)
    """The latest look, under the perceived objects' ids."""
    fresh: set[str] = field(default_factory=set)
    """Objects first seen in the latest look."""

    def __post_init__(self) -> None:
        self.percepts = TrackedMemory(self.vocabulary, trust_ids=self.trust_ids)
        self.positions = ObjectMap.of(self.robot) if self.pose_graph else None

    def see(
        self, percepts: list[Percept], sensor: str = "robot", fov: FieldOfView | None = None
    ) -> list[Percept]:
        """Associate what a sensor reported to the perceived objects, fuse it with earlier looks.

        Returns the report under the objects' ids. An association that more
        than one object fits is logged (the assignment took the cheapest), and
        so are the objects an image (``fov``: what it could show) should have
        shown and did not and those dropped for it. A report that breaks the
        robot protocol (two detections under one id, a measurement stamped with
        a pose the robot's odometry does not reach) raises
        :class:`~planning.recovery.robot.MalformedReportError`.

        With :attr:`positions`, the robot's new odometry steps and fixes and
        the report's relative measurements (under the objects the association
        gave them) go into the pose graph, and every object with a landmark
        takes its position and covariance from it.
        """
        percepts = checked_report(percepts, sensor)
        pose = getattr(self.robot, "believed_pose", None)
        self.fresh = self.percepts.see(percepts, pose() if callable(pose) else None, fov)
        last = self.percepts.last
        for sid, fit in last.ambiguous.items():
            self.log.append(f"associate {sid}: {fit[0]} (also fits {', '.join(fit[1:])})")
        if last.refused:
            self.log.append(
                f"refuse {', '.join(last.refused)}: placed where the image could not show them"
            )
        if last.lost:
            self.log.append(f"drop {', '.join(last.lost)}: not seen where they should be")
            if self.aim in last.lost:
                self.aim = None
        self._localize(percepts, sensor)
        return self.percepts.view(percepts)

    def _localize(self, percepts: list[Percept], sensor: str) -> None:
        """Feed the pose graph one report; the memory's objects take its positions."""
        graph = self.positions
        if graph is None:
            return
        try:
            graph.follow(getattr(self.robot, "odometry", ()), getattr(self.robot, "fixes", ()))
        except BeliefError as e:
            raise MalformedReportError(f"the robot's odometry or fixes: {e}") from e
        last = self.percepts.last
        try:
            moved = graph.observe(
                percepts, last.objects, known=set(self.percepts), offset=last.offset
            )
        except PoseStampError as e:
            raise MalformedReportError(f"the {sensor} reported {e}") from e
        for oid in moved:
            self.log.append(f"{oid} is not where it was seen: its landmark restarts")
        for oid in graph:
            placed = graph.placement(self.percepts[oid])
            if placed is not None:
                self.percepts.place(oid, *placed)

    def relation_degree(self, spec: RelationSpec, subject: Percept, obj: Percept) -> float | None:
        """The degree of ``(spec subject obj)`` between two perceived objects, as the loop decides.

        A distance relation (``near``) between two objects with landmarks in
        :attr:`positions` is the pose graph's: the expected membership under
        their joint Gaussian (:func:`belief.landmarks.near_degree`, the shared
        poses' correlation included). Anything else is
        :func:`anchoring.matching.relation_degree` of the two percepts.
        """
        if self.positions is not None:
            degree = self.positions.near(spec, subject.id, obj.id)
            if degree is not None:
                return degree
        return relation_degree(spec, subject, obj)

    def sensor_id(self, oid: str) -> str:
        """The robot's id of perceived object ``oid``'s newest percept.

        An object the memory dropped (not seen where it should be) raises
        :class:`Unforeseen` (``lost``): the plan reasons about an object that is not there.
        """
        if oid in self.percepts.dropped:
            raise Unforeseen(f"{oid} not seen where it should be: dropped", "lost")
        return self.percepts.sensor_id(oid)

    def look(self, at: str | None = None) -> list[Percept]:
        """Look (aimed at perceived object ``at``, if given), remember and return the view."""
        target = None if at is None else self.sensor_id(at)
        percepts = self.robot.look(target=target)
        fov = getattr(self.robot, "field_of_view", None)  # optional in the Robot protocol
        view = self.see(percepts, "camera", fov() if callable(fov) else None)
        self.last_view = view
        return view

    def check_lost(self) -> None:
        """Raise :class:`Unforeseen` when a candidate of the round was dropped (not where it was).

        The plan reasons about an object that, by the looks since, is not there (a
        false detection, or carried away): a new recovery starts from what is there.
        """
        gone = sorted(self.percepts.dropped & self.round.candidates)
        if gone:
            raise Unforeseen(
                f"candidate {', '.join(gone)} not seen where it should be: dropped", "lost"
            )

    def check_new_candidates(self, view: list[Percept]) -> None:
        """Raise :class:`Unforeseen` when an unknown percept matches a watched description."""
        from anchoring.matching import MatchKind, match

        rnd = self.round
        for seen in view:
            if seen.id in rnd.candidates or (
                seen.id not in self.fresh and seen.id not in rnd.mismatched
            ):
                continue
            p = self.percepts.get(seen.id, seen)
            for desc in rnd.watch.values():
                if match(desc.own(), p, self.vocabulary).kind is not MatchKind.NONE:
                    raise Unforeseen(
                        f"a new candidate for {desc.symbol} came into view: {p.id}", "new-candidate"
                    )


Task = Callable[[ExecutionContext, tuple[str, ...]], Observations]
"""A task: runs one ``:execute`` form with its ground arguments, returns observations."""


class TaskRegistry:
    """Maps ``:execute`` form names (``goto``, ``anchor-find``, ...) to tasks."""

    def __init__(
        self,
        tasks: Mapping[str, Task] | None = None,
        arities: Mapping[str, int | Arity] | None = None,
    ) -> None:
        self._tasks: dict[str, Task] = dict(tasks or {})
        self._arity: dict[str, Arity] = {}
        for name, n in (arities or {}).items():
            self._arity[name] = _arity(n)

    def register(self, name: str, task: Task, arity: int | Arity | None = None) -> None:
        """Add or replace the task for form ``name``.

        ``arity`` (a count, or the fewest and most, ``None`` for no most) is
        checked before the task runs: a form with another number of arguments
        raises :class:`TaskArityError` naming the task. Without it, any number
        is passed on (and a task that replaces one keeps no old arity).
        """
        self._tasks[name] = task
        self._arity.pop(name, None)
        if arity is not None:
            self._arity[name] = _arity(arity)

    def get(self, name: str) -> Task:
        """The task for form ``name`` (to wrap it, e.g. to record every look)."""
        try:
            return self._tasks[name]
        except KeyError:
            raise ExecutionError(f"no task for :execute form ({name} ...)") from None

    def copy(self) -> TaskRegistry:
        """An independent registry with the same tasks."""
        return TaskRegistry(self._tasks, self._arity)

    def run(self, ctx: ExecutionContext, form: str) -> Observations:
        """Run one ground form such as ``(goto r1_2)``."""
        node = parse_one(form, "<execute>", "an :execute form")
        if not isinstance(node, SList) or node.head() is None:
            raise ExecutionError(f"malformed :execute form {form!r}")
        name = node.head()
        assert name is not None
        task = self._tasks.get(name)
        if task is None:
            known = ", ".join(sorted(self._tasks))
            raise ExecutionError(f"no task for :execute form ({name} ...); known tasks: {known}")
        args = tuple(str(x) for x in node.items[1:])
        if name in self._arity:
            lo, hi = self._arity[name]
            if len(args) < lo or (hi is not None and len(args) > hi):
                want = f"{lo}" if lo == hi else f"{lo} or more" if hi is None else f"{lo} to {hi}"
                raise TaskArityError(
                    f":execute form {form}: task {name!r} takes {want} argument(s), got {len(args)}"
                )
        return task(ctx, args)


def _arity(n: int | Arity) -> Arity:
    lo, hi = (n, n) if isinstance(n, int) else n
    if lo < 0 or (hi is not None and hi < lo):
        raise ValueError(f"bad task arity {n!r}")
    return lo, hi


class Unforeseen(Exception):
    """The world did something the plan did not foresee."""

    def __init__(self, reason: str, kind: str = "observation") -> None:
        super().__init__(reason)
        self.reason = reason
        self.kind = kind
        """``move`` (ended elsewhere), ``sensor`` (could not sense), ``observation``
        (not foreseen), ``new-candidate`` (an unknown candidate came into view), or
        ``lost`` (a candidate was dropped: not seen where it should be)."""


# ------------------------------------------------------------------ the tasks
def _goto(ctx: ExecutionContext, args: tuple[str, ...]) -> Observations:
    (place,) = args
    report = ctx.robot.move_to(place)
    ctx.cost += float(report.cost)
    ctx.log.append(f"move to {place}: {report.reason or ('ok' if report.ok else 'failed')}")
    if not report.ok or report.reached != place:
        raise Unforeseen(f"move to {place} ended at {report.reached}: {report.reason}", "move")
    return []


def _aim(ctx: ExecutionContext, args: tuple[str, ...]) -> Observations:
    ctx.aim = args[-1]
    return []


def _nothing(ctx: ExecutionContext, args: tuple[str, ...]) -> Observations:
    return []


def _anchor_find(ctx: ExecutionContext, args: tuple[str, ...]) -> Observations:
    (what,) = args
    if what in ctx.descriptions:  # a symbol whose object was not seen yet: scan for it
        return _find_missing(ctx, what)
    target = what if ctx.aim == what else None
    view = ctx.look(target)
    for _ in range(ctx.sensor_retries):
        if view:
            break
        ctx.log.append(f"look at {what} from {ctx.robot.at}: the camera reported nothing, again")
        view = ctx.look(target)
    ctx.aim = None
    ctx.check_lost()
    ctx.check_new_candidates(view)
    if not view:
        # an image with nothing at all in it says nothing about the mark: a sensor failure
        ctx.log.append(f"look at {what} from {ctx.robot.at}: the camera reported nothing")
        raise Unforeseen(f"the camera reported nothing when looking at {what}", "sensor")
    seen = next((p for p in view if p.id == what), None)
    mark = "t" if seen is not None and seen.most_likely("mark") == "t" else "f"
    ctx.log.append(
        f"look at {what} from {ctx.robot.at}: "
        + ("not in view" if seen is None else f"mark {'seen' if mark == 't' else 'not seen'}")
    )
    return [Observation("mark!", (what,), mark)]


def _scan(ctx: ExecutionContext, args: tuple[str, ...]) -> Observations:
    """Look around: toward every candidate a searched object should be near, or straight ahead."""
    targets = list(dict.fromkeys(c for _, cands in ctx.round.searched.values() for c in cands))
    targets = [t for t in targets if t in ctx.percepts]
    views = []
    for t in targets:
        if t in ctx.percepts:  # an earlier look of the scan may have dropped it
            views.append(ctx.look(t))
    if not views:
        views.append(ctx.look())
    view = merge_percepts([p for v in views for p in v])  # one look after another: associated
    ctx.last_view = view
    ctx.check_lost()
    ctx.check_new_candidates(view)
    return []


def _find_missing(ctx: ExecutionContext, symbol: str) -> Observations:
    """Run ``(anchor-find s)`` for a searched object: is it in view, near which candidate."""
    from anchoring.matching import MatchKind, match

    desc = ctx.descriptions[symbol].own()
    parent_rel = ctx.round.searched.get(symbol)
    found = [p for p in ctx.last_view if match(desc, p, ctx.vocabulary).kind is MatchKind.FULL]
    if not found:
        ctx.log.append(f"search {symbol} from {ctx.robot.at}: not seen")
        return [Observation("seen!", (symbol,), "f")]
    near = "f"
    if parent_rel is not None:
        name, candidates = parent_rel
        spec = ctx.vocabulary.relation(name)
        best = 0.0
        for obj in found:
            for cid in candidates:
                cand = ctx.percepts.get(cid)
                if cand is None:
                    continue
                d = ctx.relation_degree(spec, cand, obj)
                if d is not None and d >= max(best, ctx.near_threshold):
                    best, near = d, cid
    ctx.log.append(f"search {symbol} from {ctx.robot.at}: seen ({found[0].id}), near {near}")
    return [Observation("seen!", (symbol,), "t"), Observation("near!", (symbol,), near)]


def _smell(ctx: ExecutionContext, args: tuple[str, ...]) -> Observations:
    (what,) = args
    p = ctx.robot.smell(ctx.sensor_id(what))
    if p is None or not p.observes("odor"):
        ctx.log.append(f"smell {what} from {ctx.robot.at}: out of range")
        raise Unforeseen(f"the e-nose could not sample {what} from {ctx.robot.at}", "sensor")
    ctx.see([p])
    odor = p.most_likely("odor")
    assert odor is not None
    ctx.log.append(f"smell {what} from {ctx.robot.at}: {odor}")
    return [Observation("odor!", (what,), odor)]


def _sense(ctx: ExecutionContext, args: tuple[str, ...]) -> Observations:
    """``(sense SENSOR NAME TARGET...)``: a sensing action generated from the sensor model.

    The robot's sensor reports a percept of the first target with the property
    (or, for a relation, with the relation to the second target). A feature seen
    only from the place it faces reads ``f`` when this view does not show it (the
    paper's ``(mark! pi2 = f)``); any other missing report is a sensor failure.
    """
    if len(args) < 3:
        raise ExecutionError(f"(sense {' '.join(args)}): expected (sense SENSOR NAME TARGET...)")
    sensor, name, *rest = args
    targets = tuple(rest)
    where = ctx.sensor_model[name].where if name in ctx.sensor_model else From.ANY
    p: Percept | None
    if sensor == "camera" and name != "touching":
        # a look: which of its percepts is the target is the association's answer
        view = {q.id: q for q in ctx.look(targets[0])}
        ctx.check_lost()
        p = view.get(targets[-1])
    else:
        p = ctx.robot.sense(sensor, name, tuple(ctx.sensor_id(t) for t in targets))
        if p is not None:
            (p,) = ctx.see([p])
    here = ctx.robot.at
    value: str | None = None
    if p is not None and len(targets) == 1:
        value = p.most_likely(name)
    elif p is not None and len(targets) == 2:
        spec = ctx.vocabulary.relation(name)
        a, b = (ctx.percepts.get(x) for x in targets)
        deg = None if a is None or b is None else ctx.relation_degree(spec, a, b)
        value = None if deg is None else ("t" if deg >= spec.threshold else "f")
    if value is None and where is From.FACING and p is not None:
        value = "f"
    if value is None:
        ctx.log.append(f"sense {name} of {' '.join(targets)} with {sensor} from {here}: no report")
        raise Unforeseen(
            f"the {sensor} reported no {name} of {' '.join(targets)} from {here}", "sensor"
        )
    ctx.log.append(f"sense {name} of {' '.join(targets)} with {sensor} from {here}: {value}")
    return [Observation(f"{name}!", targets, value)]


def _turn_object(ctx: ExecutionContext, args: tuple[str, ...]) -> Observations:
    """``(turn-object y)``: the robot turns ``y`` so that its mark, if any, faces it."""
    (what,) = args
    if not ctx.robot.turn_object(ctx.sensor_id(what)):
        ctx.log.append(f"turn {what} from {ctx.robot.at}: out of reach")
        raise Unforeseen(f"the robot could not turn {what} from {ctx.robot.at}", "sensor")
    ctx.log.append(f"turn {what} from {ctx.robot.at}: done")
    return []


def _anchor_symbol(ctx: ExecutionContext, args: tuple[str, ...]) -> Observations:
    symbol, x = args
    ctx.decision = (symbol, x)
    ctx.log.append(f"anchor {symbol} -> {x}")
    return []


def default_registry() -> TaskRegistry:
    """The tasks of the shipped anchoring domain's ``:execute`` forms."""
    return TaskRegistry(
        {
            "goto": _goto,
            "aiming-at": _aim,
            "approach": _nothing,
            "anchor-find": _anchor_find,
            "scan-around": _scan,
            "e-nose-sample": _smell,
            "sense": _sense,
            "turn-object": _turn_object,
            "anchor-symbol": _anchor_symbol,
        },
        {
            "goto": 1,
            "aiming-at": (1, None),
            "anchor-find": 1,
            "e-nose-sample": 1,
            "sense": (2, None),
            "turn-object": 1,
            "anchor-symbol": 2,
        },
    )


# -------------------------------------------------------------- the executor
@dataclass
class ExecutionResult:
    """Where execution stopped and what the belief is then."""

    decision: tuple[str, str] | None
    known: int
    weights: np.ndarray
    actions: int
    unforeseen: str = ""
    kind: str = ""
    observations: list[tuple[tuple[str, ...], Observations]] = field(default_factory=list)


def _substitute(form: str, binding: Mapping[str, str]) -> str:
    node = parse_one(form, "<execute>")
    if not isinstance(node, SList):
        return form
    items = [binding.get(str(x), str(x)) for x in node.items]
    return "(" + " ".join(items) + ")"


class Executor:
    """Runs conditional plans on a robot, keeping the compiled belief up to date.

    Parameters
    ----------
    compiled : CompiledProblem
        The problem the plan was made for (its outcome tables update the belief).
    ctx : ExecutionContext
        Robot, anchor store, descriptions and percepts.
    registry : TaskRegistry, optional
        Tasks for the ``:execute`` forms (default :func:`default_registry`).
    record : BeliefRecord, optional
        The gtsam record that each real observation is entered into, built
        from the hypotheses of ``compiled``'s problem; in the probabilistic
        semantics it decides the belief while it is not ``stale``.
    """

    def __init__(
        self,
        compiled: CompiledProblem,
        ctx: ExecutionContext,
        registry: TaskRegistry | None = None,
        record: BeliefRecord | None = None,
    ) -> None:
        self.compiled = compiled
        self.ctx = ctx
        self.registry = registry or default_registry()
        self.record = record
        self._schemas = {a.name: a for a in compiled.domain.actions}

    def _forms(self, action: tuple[str, ...]) -> list[str]:
        schema = self._schemas.get(action[0])
        if schema is None:
            raise ExecutionError(f"plan action ({' '.join(action)}) is not in the domain")
        binding = dict(zip(schema.params, action[1:], strict=True))
        binding["me"] = "me"
        return [_substitute(f, binding) for f in schema.execute]

    @staticmethod
    def _outcome(ga: GroundAction, observed: Observations) -> int | None:
        """The outcome of ``ga`` that the observations select (``None``: unforeseen).

        The robot's observations and the outcomes' are compared as values
        (:attr:`Observation.key` and :attr:`Observation.value`), never as text.

        A value the outcomes do not list is read as ``other`` when an outcome
        lists ``other`` (the hypotheses lump the odors that are not the
        described one). With several matching outcomes the most specific wins.
        """
        options = [{o.key: o.value for o in outcome} for outcome in ga.observations]
        norm: dict[tuple[str, tuple[str, ...]], str] = {}
        for obs in observed:
            vals = {o[obs.key] for o in options if obs.key in o}
            norm[obs.key] = obs.value if obs.value in vals or "other" not in vals else "other"
        best, best_len = None, -1
        for i, o in enumerate(options):
            if all(norm.get(k) == v for k, v in o.items()) and len(o) > best_len:
                best, best_len = i, len(o)
        return best

    def _record_decides(self) -> bool:
        """True while the record decides the belief (probabilistic semantics, not stale)."""
        rec = self.record
        return (
            rec is not None
            and rec.stale is None
            and self.compiled.semantics is Semantics.PROBABILISTIC
        )

    def _belief_after(
        self, ga: GroundAction, o: int, observed: Observations, w: FloatArray
    ) -> FloatArray | None:
        """The belief after outcome ``o`` of ``ga`` (``None``: it contradicts every hypothesis).

        The record's posterior while it decides; the numpy progression of ``w``
        otherwise (the record, if any, still enters the observations it holds).
        """
        rec, place = self.record, self.ctx.robot.at
        moved = ga.transitions is not None and any(tr is not None for tr in ga.transitions)
        if rec is not None and moved:
            rec.moved(ga.text())
        if rec is not None and self._record_decides():
            unheld = rec.unheld(observed, place)
            lik = ga.prob_table[o][w > 0.0]  # the outcome's likelihood in the worlds left
            if (unheld or not observed) and lik.size and float(lik.max() - lik.min()) > 1e-12:
                what = " ".join(map(str, unheld)) or "nothing the record can enter"
                rec.stop(f"{ga.text()} observed {what}, which tells worlds apart")
        if rec is not None and self._record_decides():
            if not observed:
                return w  # nothing observed (a move), nothing told apart
            try:
                rec.observe(observed, place)
            except InconsistentEvidence:
                return None
            return rec.world_weights(self.compiled.table)
        p, post = progress(w, ga, o, self.compiled.semantics)
        if p <= 0.0:
            return None
        if rec is not None and observed:
            try:
                rec.observe(observed, place)  # a no-op once the record is stale
            except InconsistentEvidence as e:
                rec.stop(f"the record found {ga.text()}'s observations contradictory: {e}")
        return post

    def run(
        self, plan: ConditionalPlan, known: int | None = None, weights: np.ndarray | None = None
    ) -> ExecutionResult:
        """Execute ``plan`` from the given belief (default: the compiled problem's initial one).

        While the record decides, the run starts from the record's posterior
        (``weights`` is the belief of a run without one, or after it stopped).
        """
        c = self.compiled
        k = c.initial_known if known is None else known
        if self._record_decides():
            assert self.record is not None
            w = self.record.world_weights(c.table)
        else:
            prior = c.prob_prior if c.semantics is Semantics.PROBABILISTIC else c.prior
            w = np.array(prior if weights is None else weights, dtype=np.float64)
        node: ConditionalPlan | None = plan
        done = 0
        history: list[tuple[tuple[str, ...], Observations]] = []
        last_obs: tuple[Observation, ...] = ()
        while node is not None:
            for action in node.actions:
                ga = c.known(k).by_name.get(action)
                if ga is None:
                    return ExecutionResult(
                        None,
                        k,
                        w,
                        done,
                        f"({' '.join(action)}) is not applicable now",
                        observations=history,
                    )
                observed: Observations = []
                try:
                    for form in self._forms(action):
                        observed.extend(self.registry.run(self.ctx, form))
                except Unforeseen as u:
                    return ExecutionResult(
                        None, k, w, done + 1, u.reason, u.kind, observations=history
                    )
                done += 1
                self.ctx.cost += float(ga.cost) if action[0] != "move" else 0.0
                history.append((action, observed))
                o = self._outcome(ga, observed) if any(ga.observations) else 0
                if o is None:
                    return ExecutionResult(
                        None,
                        k,
                        w,
                        done,
                        f"observation {' '.join(map(str, observed))} was not foreseen",
                        observations=history,
                    )
                post = self._belief_after(ga, o, observed, w)
                if post is None:
                    return ExecutionResult(
                        None,
                        k,
                        w,
                        done,
                        f"observation {' '.join(map(str, observed))} contradicts every hypothesis",
                        observations=history,
                    )
                w, k = post, ga.next_known[o]
                last_obs = ga.observations[o]
                if ga.decision:
                    return ExecutionResult(self.ctx.decision, k, w, done, observations=history)
            if node.is_leaf:
                return ExecutionResult(
                    self.ctx.decision,
                    k,
                    w,
                    done,
                    "the plan ended without a decision",
                    observations=history,
                )
            nxt = next((b.plan for b in node.branches if b.observations == last_obs), None)
            if nxt is None:
                printed = tuple(map(str, last_obs))  # the message as it has always read
                return ExecutionResult(
                    None, k, w, done, f"no branch for {printed}", observations=history
                )
            node = nxt
        return ExecutionResult(self.ctx.decision, k, w, done, observations=history)
