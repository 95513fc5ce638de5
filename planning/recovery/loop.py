"""The recovery loop: detect, formulate, plan, execute, anchor (paper §4, the five steps).

A recovery situation occurs when the robot, executing a top-level plan, meets
an ambiguous but recoverable anchoring case (§3):

1. the situation is detected and classified (``AnchorStore.find`` or
   ``reacquire``), and the top-level plan is halted;
2. the initial belief state and the goal are formulated from the situation
   (``belief.formulate``, then :mod:`planning.recovery.formulation`);
3. the planner is called (:func:`planning.search.solve`);
4. the plan is executed (:class:`planning.recovery.executor.Executor`) until the
   object is identified and anchored, or it is established that it cannot be;
5. on success the top-level plan resumes.

Two modes (:class:`Mode`):

``paper``
    As the paper: every observation is trusted. The noise-free plan is
    followed; an observation the plan did not foresee, or one that
    contradicts every hypothesis, starts a new recovery from a fresh look
    (the paper's recursive recovery), up to ``max_replans`` times.
``probabilistic``
    This library's answer to the paper's main failure cause, wrong
    perceptual data. The belief is kept with the noisy sensor model
    (:class:`belief.sensor_model.SensorModel`): each observation multiplies
    it by its likelihood, so no single look is final. The planner's
    noise-free optimal plan is followed as the information-gathering policy;
    before every ``anchor`` decision the anchor's probability must reach the
    confidence threshold (default 0.95), otherwise the loop replans from the
    current posterior and keeps observing, up to ``max_replans`` rounds.
    (Planning with the noisy model directly is exact but needs long branches
    to certify "no object matches" at 95%; see ``docs/recovery.md``.)

Two semantics (:attr:`RecoveryConfig.semantics`, paper §4: the recovery
planner is "a conditional possibilistic/probabilistic planner"): the belief's
weights are probabilities (Bayes' rule, expected-cost plans, the anchor's
probability against the confidence) or possibility degrees (min-combination
and max-normalization, worst-case-cost plans, the anchor's necessity against
the confidence). See the docstring of :class:`RecoveryConfig`.

A robot that raises :class:`~planning.recovery.robot.RobotError` (its driver
failed, or its report broke the protocol) ends the anchoring as ``failed``
with ``the robot failed: ...`` as its reason and no ``error``: the robot could
not go on, which is not the library's fault. Any other exception propagates
(an internal error); a planning error on a problem the loop generated is
caught and recorded as one (:attr:`RecoveryReport.error`).

In the probabilistic semantics the gtsam record of each round's real
observations (:class:`belief.record.BeliefRecord`) decides: the executor's
weights are its posterior over the compiled worlds, so the anchor's probability
against the confidence (:func:`_anchor_degree`), :meth:`Recovery._believed` and
every replan's problem (:meth:`Recovery._posterior_problem`) read it. Once an
action changes hidden state the record stops and the numpy progression goes on
from its posterior (see :mod:`planning.recovery.executor`). The possibility
degrees stay numpy's: the record decides only the probabilistic semantics.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field, replace
from enum import Enum

import numpy as np

from anchoring.anchors import AnchorStore, Outcome, Status
from anchoring.description import ObjectDescription
from anchoring.matching import MatchKind, match
from anchoring.percept import Percept
from anchoring.relational import CandidateKind, Situation
from anchoring.syntax import parse_description
from anchoring.vocabulary import DEFAULT_VOCABULARY, Vocabulary
from belief.errors import InconsistentEvidence
from belief.first_look import look_belief
from belief.hypotheses import formulate
from belief.record import BeliefRecord
from belief.sensor_model import SensorModel
from belief.tracking import kalman_track_factory
from belief.worlds import Semantics, necessity
from planning.budgets import Deadline, check_count, check_time_budget
from planning.domain import Domain
from planning.errors import BudgetExceeded, InvalidConfigError, NoPlanError, PlanningError
from planning.grounding import CompiledProblem
from planning.problem import Problem, format_problem
from planning.recovery.executor import ExecutionContext, Executor, RecoveryRound, TaskRegistry
from planning.recovery.formulation import (
    MapInfo,
    recovery_domain,
    recovery_problem,
    world_facts,
    worlds_problem,
)
from planning.recovery.robot import Robot, RobotError
from planning.search import PlanResult, solve

__all__ = [
    "DEFAULT_STEP_BUDGET",
    "DEFAULT_TIME_BUDGET",
    "Mode",
    "Recovery",
    "RecoveryConfig",
    "RecoveryReport",
]

DEFAULT_STEP_BUDGET = 60_000
"""Checked planner steps per planner call by default (:attr:`RecoveryConfig.step_budget`)."""

DEFAULT_TIME_BUDGET = 20.0
"""CPU seconds per planner call by default (:attr:`RecoveryConfig.time_budget`): a safety net."""


class _CannotGoOn(PlanningError):
    """The robot cannot carry on with the recovery: a failure with its reason, not a bug."""


class Mode(Enum):
    """How observations are trusted (see the module docstring)."""

    PAPER = "paper"
    PROBABILISTIC = "probabilistic"


@dataclass(frozen=True, slots=True)
class RecoveryConfig:
    """Parameters of the recovery loop.

    Attributes
    ----------
    mode : Mode
        ``paper`` (trust every observation) or ``probabilistic``.
    confidence : float
        Probabilistic mode: the anchor's probability needed to anchor.
    noise : SensorModel
        The sensor model: what each sensor observes, from where, at what cost
        (the recovery domain's generated sensing actions) and, in the
        probabilistic mode, how reliably (the belief updates).
    max_replans : int
        Bound on the recursive recoveries / planning rounds of one anchoring.
    smell_reach : float
        The place nearest to an object's *estimated* centre, if within this
        distance (metres), is where the plan goes to smell it. Generous on
        purpose: a camera's position estimate of a small cup a few metres
        away is off by tens of centimetres, and the e-nose itself reports
        when it is out of range (an unforeseen event: the loop replans).
    p_none : float
        Prior mass of "no perceived object is the symbol's".
    step_budget : int, optional
        Planner steps per call (:mod:`planning.budgets`: every checked step of
        compiling, bounding and expanding; 11,000 to 25,000 a CPU second),
        default 60,000: the budget that binds. It is deterministic, so a
        trial's plans, and its results, are the same on any machine, under any
        load, in any process or Dask worker; Table 1's largest plan takes
        about 51,000 steps, and a recovery facing hundreds of candidates
        (fresh ids piling up) ends in bounded time. A plan the budget stopped
        is executed (the anytime best); when it stops the planner before any
        plan was found, the anchoring is a clean failure whose reason says so.
        ``None``: no step budget.
    node_budget : int, optional
        Planner search nodes (expanded beliefs) per call, default ``None``;
        deterministic too.
    time_budget : float, optional
        Planner time per call, in CPU seconds of the planning thread
        (:meth:`planning.budgets.Deadline.cpu`: the machine's load does not
        change results), default 20: a safety net far beyond the step budget
        (60,000 steps take 2.4 to 5.5 s), which binds only if a step took far
        longer than measured. ``None``: no time budget. See
        ``docs/recovery.md``, "Budgets".
    cautious : bool
        Case 4 (one complete, some partial candidates) is recovered from too.
    trust_percept_ids : bool
        The stable-id oracle, an ablation only (with a robot whose percept ids
        are stable across looks, ``SimulatedRobot(stable_ids=True)``): a percept
        id seen before is that object. Default: each look's percepts are
        associated to the perceived objects by their Kalman tracks and
        properties (:class:`belief.association.TrackedMemory`), as a real
        detector's fresh ids need.
    turn_objects : bool
        Let the plans turn objects (the domain's ``(rotate ?y)``, executed by the
        robot's ``turn_object``) that have a close place, so that a mark, if any,
        faces the robot. Off by default: the paper's robot turns nothing.
    view_radius : float
        A recovery moves among the robot's place and the places within this
        distance (metres) of its candidates: a mark is looked for from nearby,
        not from across the building. This also keeps plans small.
    semantics : Semantics
        What the belief's weights are (paper §4: a possibilistic/probabilistic
        planner). ``Semantics.PROBABILISTIC`` (default): probabilities; plans
        minimize the expected cost; the probabilistic mode anchors when
        ``P(anchor s = x)`` reaches ``confidence`` and the report's
        ``probability`` holds it. ``Semantics.POSSIBILISTIC``: possibility
        degrees, max-normalized; an observation is combined by minimum with
        the possibility of its report, which the noisy model gives as
        ``q / top`` (the report's probability over that of the likeliest
        report in the same world, as ``CompiledProblem`` compiles noise);
        plans minimize the worst-case cost; the probabilistic mode anchors
        when the necessity ``N(anchor s = x) = 1 - max`` possibility of the
        worlds where ``s`` is not ``x`` reaches ``confidence``, and observes
        more otherwise. The report's ``necessity`` holds it (``probability``
        stays ``None``: a necessity is not a probability; ``record_probability``
        is still the gtsam record's probability). In the paper mode every
        observation is trusted, so beliefs only lose worlds and both semantics
        keep the same support and take the same decisions (``nec`` at
        confidence 1 means "in every world left" in both); they differ only
        in the plan they choose, expected against worst-case cost.
        Anything but a :class:`~belief.worlds.Semantics` member raises
        :class:`~planning.errors.InvalidConfigError`.

    Raises
    ------
    InvalidConfigError
        A semantics that is not one; a step or node budget or ``max_replans`` that is
        not a whole number (>= 1, >= 0); a time budget that is not a finite
        number of seconds > 0 (or ``None``); a confidence outside (0, 1]; a
        ``p_none`` outside [0, 1).
    """

    mode: Mode = Mode.PAPER
    confidence: float = 0.95
    noise: SensorModel = field(default_factory=SensorModel.default)
    max_replans: int = 6
    smell_reach: float = 0.8
    p_none: float = 0.1
    step_budget: int | None = DEFAULT_STEP_BUDGET
    node_budget: int | None = None
    time_budget: float | None = DEFAULT_TIME_BUDGET
    cautious: bool = False
    view_radius: float = 3.0
    turn_objects: bool = False
    semantics: Semantics = Semantics.PROBABILISTIC
    trust_percept_ids: bool = False

    def __post_init__(self) -> None:
        if not isinstance(self.semantics, Semantics):
            known = ", ".join(f"Semantics.{s.name}" for s in Semantics)
            raise InvalidConfigError(
                f"RecoveryConfig.semantics = {self.semantics!r} is not one of {known}"
            )
        check_count(self.step_budget, "RecoveryConfig.step_budget", minimum=1)
        check_count(self.node_budget, "RecoveryConfig.node_budget", minimum=1)
        check_count(self.max_replans, "RecoveryConfig.max_replans", none=False)
        object.__setattr__(
            self, "time_budget", check_time_budget(self.time_budget, "RecoveryConfig.time_budget")
        )
        for name, lo, hi, closed in (("confidence", 0.0, 1.0, True), ("p_none", 0.0, 1.0, False)):
            x = getattr(self, name)
            ok = isinstance(x, int | float) and not isinstance(x, bool)
            if not ok or not (lo < x <= hi if closed else lo <= x < hi):
                interval = f"({lo:g}, {hi:g}]" if closed else f"[{lo:g}, {hi:g})"
                raise InvalidConfigError(
                    f"RecoveryConfig.{name} must be a number in {interval}, got {x!r}"
                )


@dataclass
class RecoveryReport:
    """What one anchoring operation did."""

    symbol: str
    functionality: str
    status: str
    """``anchored``, ``not-found`` (decided that no object matches), ``failed`` or ``conflict``."""
    percept: str | None = None
    """The perceived object anchored (the recovery's own id, as the plans print it)."""
    detection: str | None = None
    """The robot's id of that object's newest percept (what the robot itself calls it:
    score it against a simulator's ground truth with this one)."""
    case: int = 0
    actions: int = 0
    cost: float = 0.0
    replans: int = 0
    planning_times: list[float] = field(default_factory=list)
    plans: list[str] = field(default_factory=list)
    problems: list[str] = field(default_factory=list)
    log: list[str] = field(default_factory=list)
    reason: str = ""
    probability: float | None = None
    """The anchor's posterior probability in the belief that decides: the gtsam record's
    (the numpy progression's once the round's record stopped, after a hidden effect);
    probabilistic semantics; ``None`` in the possibilistic one."""
    record_probability: float | None = None
    """The same probability in the gtsam record of the observations (either semantics: in the
    possibilistic one a second opinion that decides nothing); ``None`` once the record stopped."""
    necessity: float | None = None
    """Possibilistic semantics: the anchor's necessity ``N(anchor s = x)`` in the
    executor's compiled belief (``None`` in the probabilistic semantics)."""
    belief: str | None = None
    """Which belief gave the decision's degree (:attr:`probability` or :attr:`necessity`):
    ``"recovery"`` (the recovery's record of its observations, or its compiled belief),
    ``"look"`` (the look's own reports, :func:`belief.first_look.look_belief`: an "ok" look
    no recovery belief has a say on), ``None`` in the paper mode."""
    error: str | None = None
    """``"Type: message"`` of an exception the loop caught (status ``failed``): the failure
    is an internal error of the library (a planning error raised on a problem the loop itself
    generated), not a decision. ``None`` when the status is a decision: an anchor, not-found,
    a conflict, no decision after the recovery rounds, or a robot that could not go on (it could
    not reach a place, or raised :class:`~planning.recovery.robot.RobotError`: its driver
    failed, which is not the library's error)."""

    @property
    def recovered(self) -> bool:
        """True when a recovery plan was needed."""
        return bool(self.plans)


class Recovery:
    """Anchoring with recovery on one robot.

    Parameters
    ----------
    robot : Robot
        The robot (``sensors.SimulatedRobot`` or a real one).
    store : AnchorStore, optional
        The anchoring module; by default a new one whose anchors keep a static
        filterpy Kalman track (:func:`belief.tracking.kalman_track_factory`:
        things stay where they are, known less well as time passes). Pass a
        store with ``kalman_track_factory("cv")`` for objects that move.
    domain : Domain, optional
        The planning domain (default: the shipped ``anchoring.ptl``).
    config : RecoveryConfig
        Mode and parameters.
    registry : TaskRegistry, optional
        Tasks for the domain's ``:execute`` forms.
    """

    def __init__(
        self,
        robot: Robot,
        store: AnchorStore | None = None,
        *,
        domain: Domain | None = None,
        config: RecoveryConfig | None = None,
        registry: TaskRegistry | None = None,
        vocabulary: Vocabulary = DEFAULT_VOCABULARY,
    ) -> None:
        self.robot = robot
        self.config = config or RecoveryConfig()
        if store is None:  # not ``store or ...``: an empty store is falsy (``len`` 0)
            store = AnchorStore(
                vocabulary, cautious=self.config.cautious, track_factory=kalman_track_factory()
            )
        self.store = store
        self.domain = domain
        """A user's domain for every problem; ``None``: the recovery domain with the sensing
        actions each problem needs (:func:`planning.recovery.formulation.recovery_domain`)."""
        self.registry = registry
        self.vocabulary = vocabulary
        self.ctx = ExecutionContext(
            robot,
            self.store,
            {},
            vocabulary=vocabulary,
            sensor_model=self.config.noise,
            trust_ids=self.config.trust_percept_ids,
        )
        self._belief: tuple[CompiledProblem, np.ndarray] | None = None
        self._searched_for: dict[str, tuple[str, tuple[str, ...]]] = {}
        """For each secondary symbol not seen yet: its relation and the primaries searched for."""
        self._plans: dict[Problem, PlanResult] = {}
        """Plans by problem: replanning after a failed sensing action from the same
        belief asks the same question again (bounded: one entry per distinct problem)."""

    # ------------------------------------------------------------ public API
    def look(self) -> list[Percept]:
        """Take an image from where the robot is; the view under the perceived objects' ids."""
        return self.ctx.look()

    def find(self, symbol: str, description: ObjectDescription | str) -> RecoveryReport:
        """Find ``symbol``: anchor it now, or recover from the ambiguity first."""
        desc = (
            parse_description(description, self.vocabulary, primary=symbol)
            if isinstance(description, str)
            else description
        )
        self._describe(desc)
        try:
            self.look()
        except RobotError as e:
            return self._robot_failed(RecoveryReport(symbol, "find", "failed"), e)
        outcome = self.store.find(
            symbol, desc, list(self.ctx.percepts.values()), relate=self.ctx.relation_degree
        )
        return self._resolve(symbol, desc, outcome, "find")

    def track(self, symbol: str) -> Outcome:
        """Track an anchored symbol (paper §2): look, and update its anchor from the view.

        :meth:`AnchorStore.track` on the new look's percepts: the nearest
        percept inside the anchor's gate that does not contradict its
        remembered properties updates the anchor (``UPDATED``); none gives
        ``LOST`` (then :meth:`reacquire` when the object is in view again).
        A :class:`~planning.recovery.robot.RobotError` of the look propagates
        (there is no report to carry it).
        """
        return self.store.track(symbol, self.look())

    def reacquire(self, symbol: str) -> RecoveryReport:
        """Reacquire an anchored symbol after it was out of view."""
        anchor = self.store[symbol]
        desc = anchor.reacquire_description(self.vocabulary)
        self._describe(desc)
        # what was seen before the object went out of view may no longer hold
        self.ctx.percepts.clear()
        self._searched_for.clear()
        try:
            view = self.look()
        except RobotError as e:
            return self._robot_failed(RecoveryReport(symbol, "reacquire", "failed"), e)
        outcome = self.store.reacquire(symbol, view, relate=self.ctx.relation_degree)
        return self._resolve(symbol, desc, outcome, "reacquire", view)

    # -------------------------------------------------------------- helpers
    def _describe(self, desc: ObjectDescription) -> None:
        for obj in desc.iter_objects():
            self.ctx.descriptions[obj.symbol] = obj

    def _nearby(self, situation: Situation) -> tuple[str, ...]:
        """The robot's place and the places within ``view_radius`` of a candidate."""
        pts = []
        for c in situation.candidates:
            for pid in c.percepts():
                p = self.ctx.percepts.get(pid)
                if p is not None and p.position is not None:
                    pts.append(p.position[:2])
        out = []
        for name in self.robot.places:
            xy = np.asarray(self.robot.place_position(name))
            near = any(float(np.linalg.norm(xy - q)) <= self.config.view_radius for q in pts)
            if name == self.robot.at or near or not pts:
                out.append(name)
        return tuple(out)

    def _map(self, places: tuple[str, ...] | None = None) -> MapInfo:
        places = self.robot.places if places is None else places
        smell: dict[str, str] = {}
        for pid, p in self.ctx.percepts.items():
            if p.position is None:
                continue
            best, best_d = None, self.config.smell_reach
            for name in places:
                d = float(
                    np.linalg.norm(np.asarray(self.robot.place_position(name)) - p.position[:2])
                )
                if d <= best_d:
                    best, best_d = name, d
            if best is not None:
                smell[pid] = best
        turnable = frozenset(smell) if self.config.turn_objects else frozenset()
        return MapInfo(places, self.robot.distance, smell, turnable)

    def _searched(self, situation: Situation) -> None:
        """Remember, for each secondary not seen yet, its relation and the primaries it is for."""
        for cand in situation.candidates:
            for sec in cand.secondaries:
                if not sec.candidates:
                    rel = sec.relations[0].name
                    prev = self._searched_for.get(sec.symbol, (rel, ()))[1]
                    ids = tuple(dict.fromkeys([*prev, cand.percept.id]))
                    self._searched_for[sec.symbol] = (rel, ids)

    def _resolve(
        self,
        symbol: str,
        desc: ObjectDescription,
        outcome: Outcome,
        functionality: str,
        view: list[Percept] | None = None,
    ) -> RecoveryReport:
        report = RecoveryReport(symbol, functionality, "failed")
        report.case = outcome.situation.case if outcome.situation is not None else 0
        cost0, log0 = self.ctx.cost, len(self.ctx.log)
        try:
            self._run(symbol, desc, outcome, functionality, report)
        except RobotError as e:  # not our code: the robot (its driver) could not go on
            self._robot_failed(report, e)
        except _CannotGoOn as e:  # a decision: the robot cannot carry on
            report.status, report.reason = "failed", str(e)
        except PlanningError as e:  # not a decision: an error on a problem the loop generated
            report.status, report.reason = "failed", f"{type(e).__name__}: {e}"
            report.error = report.reason
        report.cost = self.ctx.cost - cost0
        report.log = self.ctx.log[log0:]
        if report.percept is not None and report.percept in self.ctx.percepts:
            report.detection = self.ctx.sensor_id(report.percept)
        return report

    def _robot_failed(self, report: RecoveryReport, e: RobotError) -> RecoveryReport:
        """The anchoring ends as a clean failure: the robot raised ``e`` (it could not go on)."""
        report.status, report.percept = "failed", None
        report.reason = f"the robot failed: {e}"
        self.ctx.log.append(report.reason)
        report.log.append(report.reason)  # ``_resolve`` replaces it with the whole log slice
        return report

    def _run(
        self,
        symbol: str,
        desc: ObjectDescription,
        outcome: Outcome,
        functionality: str,
        report: RecoveryReport,
    ) -> None:
        cfg = self.config
        visited: set[str] = set()
        self._belief = None
        self._plans.clear()
        again = True  # whether a look's own belief below the confidence may be observed again
        for round_ in range(cfg.max_replans + 1):
            if outcome.ok:
                if self._decide_ok(symbol, desc, outcome, functionality, report, again):
                    return
                again = False  # once per anchoring: a second time, the look's verdict stands
                # below the confidence by the look's own belief: its uncertain reports (marks,
                # properties reported as a distribution) are set aside and observed again
                outcome = self._unconfirmed(symbol, desc, functionality, outcome)
                if outcome.ok or outcome.status is Status.CONFLICT:  # nothing to observe again
                    return  # failed, with the degree as its reason
                report.reason = ""
                report.probability = report.necessity = report.belief = None
            if outcome.status is Status.CONFLICT:
                report.status, report.reason = "conflict", outcome.reason
                return
            situation = outcome.situation
            assert situation is not None
            report.replans = round_
            if self.robot.at is None:  # a move stopped between places: go on to the nearest one
                self._recover_position(report)
            here = self.robot.at
            assert here is not None
            visited.add(here)
            self._searched(situation)
            candidates = frozenset(p for c in situation.candidates for p in c.percepts())
            own = desc.own()
            self.ctx.round = RecoveryRound(
                watch={symbol: desc},
                candidates=candidates,
                mismatched=frozenset(
                    pid
                    for pid, p in self.ctx.percepts.items()
                    if pid not in candidates
                    and match(own, p, self.vocabulary).kind is MatchKind.NONE
                ),
                searched=dict(self._searched_for),
            )
            nearby = self._nearby(situation)
            views = list(nearby)
            if cfg.mode is Mode.PAPER:
                views = [p for p in views if p not in visited] or views
            try:
                hset = formulate(
                    situation,
                    self.vocabulary,
                    viewpoints=views,
                    p_none=cfg.p_none,
                    cautious=cfg.cautious,
                )
            except InconsistentEvidence as e:
                # what was observed rules out every hypothesis: for a definite description,
                # several objects match it fully (case 5); the anchoring cannot choose
                report.status, report.reason = "conflict", f"{e}: the description is insufficient"
                return
            problem = recovery_problem(
                hset, robot_at=here, world_map=self._map(nearby), name=f"recover-{symbol}"
            )
            noise = cfg.noise if cfg.mode is Mode.PROBABILISTIC else cfg.noise.perfect()
            record = BeliefRecord(hset, views, noise, facts=world_facts(hset))
            decided = self._plan_and_execute(problem, report, record)
            if decided is not None:
                sym, x = decided
                if x == "f":
                    report.status, report.percept = "not-found", None
                    report.reason = "the recovery established that no perceived object matches"
                    self.store.anchor(sym, None)
                    return
                percept = self.ctx.percepts[x]
                self.store.anchor(sym, percept, description=desc, time=self.robot.clock)
                report.status, report.percept = "anchored", x
                return
            # nothing decided: look again and classify the new situation
            self.look()
            seen, relate = list(self.ctx.percepts.values()), self.ctx.relation_degree
            outcome = (
                self.store.reacquire(symbol, seen, relate=relate)
                if functionality == "reacquire"
                else self.store.find(symbol, desc, seen, relate=relate)
            )
        report.status = "failed"
        report.reason = report.reason or f"no decision after {cfg.max_replans + 1} recovery rounds"

    def _decide_ok(
        self,
        symbol: str,
        desc: ObjectDescription,
        outcome: Outcome,
        functionality: str,
        report: RecoveryReport,
        again: bool,
    ) -> bool:
        """A look the anchoring module classified "ok": anchor, fail, or (False) recover.

        In the probabilistic mode the anchor is confirmed by a belief: the
        recovery's, when it has a say on the percept, else the look's own
        (:func:`belief.first_look.look_belief`). Below the confidence the
        anchoring fails with that degree as its reason; when the look's own
        belief is below it and some of its reports can be observed again
        (:meth:`_set_aside`), the loop recovers instead, once per anchoring
        (``again``; returns False; the report keeps the reason in case nothing
        can be observed again).
        """
        cfg = self.config
        assert outcome.anchor is not None
        pid = outcome.anchor.percept.id
        p = self._believed(symbol, pid)
        source = "recovery"
        if p is None and cfg.mode is Mode.PROBABILISTIC:
            p, source = self._look_degree(desc, outcome, pid), "look"
        if p is not None and p < cfg.confidence - 1e-12:
            degree = f"{self._measure}(anchor {symbol} = {pid}) = {p:.3f}"
            if functionality == "find" and symbol in self.store:
                self.store.remove(symbol)  # the Find's anchor is not confirmed
            # the anchoring module matched it, but the belief (all the observations so far,
            # or the look's own reports) does not reach the confidence
            report.status, report.percept = "failed", None
            self._degree(report, p, source)
            report.reason = (
                f"{pid} matches the description, but the {source}'s belief gives "
                f"{degree} < {cfg.confidence}"
            )
            if again and source == "look" and any(self._set_aside(desc, outcome).values()):
                self.ctx.log.append(f"{report.reason}: observe again")
                return False
            return True
        report.status, report.percept = "anchored", pid
        self._degree(report, p, source if p is not None else None)  # None: the paper mode
        report.reason = report.reason or str(outcome.reason)
        return True

    @staticmethod
    def _chosen(desc: ObjectDescription, outcome: Outcome, pid: str) -> dict[str, str]:
        """The decision's percepts: the primary's, and each secondary's best complete candidate."""
        chosen = {desc.symbol: pid}
        situation = outcome.situation
        if situation is None:
            return chosen
        cand = next((c for c in situation.candidates if c.percept.id == pid), None)
        todo = [] if cand is None else [cand]
        while todo:  # down the tree of secondaries
            c = todo.pop()
            for sec in c.secondaries:
                best = max(
                    (x for x in sec.candidates if x.kind is CandidateKind.COMPLETE),
                    key=lambda x: x.degree,
                    default=None,
                )
                if best is not None:
                    chosen[sec.symbol] = best.percept.id
                    todo.append(best)
        return chosen

    def _set_aside(self, desc: ObjectDescription, outcome: Outcome) -> dict[str, frozenset[str]]:
        """Per percept, the described properties whose reports a recovery may observe again.

        A viewpoint-dependent property (the mark, seen or not from one place)
        on every percept, as in any recovery, and a property the decision's own
        percepts report as a distribution (looks that disagreed: ``{"ball":
        0.5, "cup": 0.5}``); only theirs, so that the hypotheses stay few.
        """
        wanted = {c.name for o in desc.iter_objects() for c in o.properties}
        vd = {n for n in wanted if self.vocabulary.property(n).viewpoint_dependent}
        assert outcome.anchor is not None
        chosen = set(self._chosen(desc, outcome, outcome.anchor.percept.id).values())
        out = {}
        for pid, p in self.ctx.percepts.items():
            soft = (
                {n for n in wanted if len(p.properties.get(n, {})) > 1} if pid in chosen else set()
            )
            out[pid] = frozenset((vd & (set(p.properties) | set(p.unobserved))) | soft)
        return out

    def _unconfirmed(
        self, symbol: str, desc: ObjectDescription, functionality: str, outcome: Outcome
    ) -> Outcome:
        """The situation with the looks' uncertain reports set aside (:meth:`_set_aside`).

        A look's belief below the confidence means that a mark it reported (or
        did not), or a property it is unsure of, is not to be trusted alone:
        the percepts are classified again as if those properties had not been
        observed (partial candidates, case 2), and the recovery observes them
        again, from here and elsewhere, with every report entered in its record.
        """
        aside = self._set_aside(desc, outcome)
        seen = [
            replace(
                p,
                properties={k: v for k, v in p.properties.items() if k not in aside[p.id]},
                unobserved=p.unobserved | (aside[p.id] & set(p.properties)),
            )
            for p in self.ctx.percepts.values()
        ]
        relate = self.ctx.relation_degree
        if functionality == "reacquire":
            return self.store.reacquire(symbol, seen, relate=relate)
        return self.store.find(symbol, desc, seen, relate=relate)

    def _look_degree(self, desc: ObjectDescription, outcome: Outcome, pid: str) -> float:
        """``P`` (or ``N``) of an "ok" decision by the look's own belief (its reports)."""
        situation = outcome.situation
        chosen = self._chosen(desc, outcome, pid)
        views: tuple[str, ...] = tuple(self.robot.places)
        if situation is not None:
            views = self._nearby(situation) or views
        missing = [o.symbol for o in desc.iter_objects() if o.symbol not in chosen]
        if missing:  # a secondary the module did not establish: judge the primary alone
            desc = desc.own()
            chosen = {desc.symbol: pid}
        percepts = list(self.ctx.percepts.values())
        candidates = None  # relations are taken as the anchoring module established them:
        if situation is not None and desc.secondaries:  # a candidate whose related object was
            candidates = [  # not found (no complete candidate) is not established as one
                c.percept.id
                for c in situation.candidates
                if all(
                    any(x.kind is CandidateKind.COMPLETE for x in sec.candidates)
                    for sec in c.secondaries
                )
            ]
        look = look_belief(
            desc,
            percepts,
            chosen,
            self.config.noise,
            self.vocabulary,
            facing=1.0 / max(len(views), 1),
            p_none=self.config.p_none,
            candidates=candidates,
        )
        if self.config.semantics is Semantics.PROBABILISTIC:
            return look.probability()
        return look.necessity()

    def _believed(self, symbol: str, pid: str) -> float | None:
        """Probabilistic mode: ``P`` (or ``N``) ``(anchor symbol = pid)`` in the latest belief.

        ``None`` when no belief was formed in this anchoring yet, or when the percept
        is not one of its candidates (it was first seen after it was formed).
        """
        if self.config.mode is not Mode.PROBABILISTIC or self._belief is None:
            return None
        model, weights = self._belief
        key = ("anchor", (symbol,))
        if not model.table.is_hidden(key) or not model.table.mask(key, pid).any():
            return None
        return _anchor_degree(model, weights, symbol, pid)

    @property
    def _measure(self) -> str:
        """How the decision's degree is written: ``P`` or ``N`` (necessity)."""
        return "P" if self.config.semantics is Semantics.PROBABILISTIC else "N"

    def _degree(
        self, report: RecoveryReport, value: float | None, source: str | None = "recovery"
    ) -> None:
        """Put a decision's degree in the report's field of the configured semantics.

        ``source`` is the belief it comes from (:attr:`RecoveryReport.belief`).
        """
        report.belief = source if value is not None else None
        if self.config.semantics is Semantics.PROBABILISTIC:
            report.probability = value
        else:
            report.necessity = value

    def _compile(
        self, domain: Domain, problem: Problem, noise: SensorModel | None = None
    ) -> CompiledProblem:
        """``problem`` compiled in the configured semantics (noise-free unless ``noise``)."""
        return CompiledProblem(domain, problem, self.config.semantics, 1.0, noise=noise)

    def _recover_position(self, report: RecoveryReport) -> None:
        """After a move that stopped part-way: drive to the nearest place."""
        x, y, _ = self.robot.believed_pose()
        nearest = min(
            self.robot.places,
            key=lambda n: float(np.hypot(*(np.asarray(self.robot.place_position(n)) - (x, y)))),
        )
        for _ in range(3):
            rep = self.robot.move_to(nearest)
            report.actions += 1
            self.ctx.cost += float(rep.cost)
            if rep.ok:
                return
        raise _CannotGoOn(f"the robot could not reach a place (last: {rep.reason})")

    def _plan_and_execute(
        self, problem: Problem, report: RecoveryReport, record: BeliefRecord | None = None
    ) -> tuple[str, str] | None:
        """Plan for a problem and execute; return the decision, if one was taken."""
        cfg = self.config
        domain = self._domain(problem)
        report.problems.append(format_problem(problem))
        plan_model = self._compile(domain, problem)
        belief_model = (
            plan_model if cfg.mode is Mode.PAPER else self._compile(domain, problem, cfg.noise)
        )
        # probabilities (sum 1) or possibility degrees (max 1); while the round's record decides,
        # the executor starts from its posterior (before any observation: this prior)
        known, weights = belief_model.initial_known, belief_model.prior
        self._belief = (belief_model, weights)
        key = problem
        for _ in range(cfg.max_replans + 1):
            t0 = time.perf_counter()
            result = self._plans.get(key)
            if result is None:  # the planner is deterministic: the same problem, the same plan
                deadline = Deadline.cpu(cfg.time_budget, steps=cfg.step_budget)
                try:
                    result = solve(plan_model, node_budget=cfg.node_budget, deadline=deadline)
                except BudgetExceeded as e:
                    # a decision: the robot cannot afford this recovery (hundreds of candidates)
                    n = len(key.hypotheses)
                    raise _CannotGoOn(
                        f"no recovery plan within the planner's budget ({n} hypotheses): {e}"
                    ) from None
                except NoPlanError as e:
                    if not e.proven:
                        raise  # the search gave up within its depth: not a decision
                    # a decision: the planner proved that no observation the robot can make
                    # from the places it knows tells the candidates apart (say, a cup with no
                    # place within the e-nose's reach)
                    raise _CannotGoOn(f"no available observation resolves it: {e.reason}") from None
                if deadline.spent != "time":  # the same problem gives the same plan: keep it
                    self._plans[key] = result
            report.planning_times.append(time.perf_counter() - t0)
            report.plans.append(result.plan.to_text(pretty=False))
            execution = Executor(belief_model, self.ctx, self.registry, record).run(
                result.plan, known, weights
            )
            report.actions += execution.actions
            self._belief = (belief_model, execution.weights)
            if execution.decision is not None:
                sym, x = execution.decision
                p = _anchor_degree(belief_model, execution.weights, sym, x)
                self._degree(report, p)
                if record is not None:
                    report.record_probability = record.anchor_probability(sym, x)
                if cfg.mode is Mode.PAPER or p >= cfg.confidence - 1e-12:
                    return execution.decision
                degree = f"{self._measure}(anchor {sym} = {x}) = {p:.3f}"
                report.reason = f"{degree} < {cfg.confidence}: observe more"
                self.ctx.decision = None
            elif execution.unforeseen:
                report.reason = execution.unforeseen
                if (
                    cfg.mode is Mode.PAPER
                    or execution.kind in ("new-candidate", "lost", "move")
                    or self.robot.at is None
                ):
                    # a fresh look and a new recovery from it (the paper's recursive recovery);
                    # the probabilistic mode replans from its posterior unless the situation changed
                    return None
            # replan from the current (noisy) posterior
            known, weights = execution.known, execution.weights
            replan = self._posterior_problem(belief_model, known, weights)
            if replan is None:
                return None
            key, plan_model = replan
        return None

    def _posterior_problem(
        self, model: CompiledProblem, known: int, weights: np.ndarray
    ) -> tuple[Problem, CompiledProblem] | None:
        """The noise-free planning model of the current posterior (worlds of weight > 1e-6).

        ``weights`` are the executor's: the gtsam record's posterior while it decides.

        Compiled in the configured semantics (the weights are probabilities or
        possibility degrees); returned with its problem (the key of the plan cache).
        """
        at = dict(model.known(known).values).get(("robot-at", ()))
        if at is None or self.robot.at is None:
            return None
        worlds = [(float(w), model.table.situation(i)) for i, w in enumerate(weights) if w > 1e-6]
        if not worlds:
            return None
        prob = model.problem

        def objects(fluent: str) -> list[str]:
            return [f.args[0] for f in prob.init if f.fluent == fluent]

        places = tuple(objects("place"))
        if self.robot.at not in places:
            places = (*places, self.robot.at)
        problem = worlds_problem(
            worlds,
            symbols=objects("symbol"),
            percepts=objects("perceived-object"),
            searched=objects("searched-object"),
            goal=prob.goal,
            robot_at=self.robot.at,
            world_map=self._map(places),
            name=prob.name,
        )
        if problem in self._plans:
            return problem, model  # planned before: the cached plan is used, no model needed
        return problem, self._compile(self._domain(problem), problem)

    def _domain(self, problem: Problem) -> Domain:
        """The user's domain, or the recovery domain with the sensing actions ``problem`` needs."""
        return (
            self.domain if self.domain is not None else recovery_domain(problem, self.config.noise)
        )


def _anchor_degree(model: CompiledProblem, weights: np.ndarray, symbol: str, x: str) -> float:
    """The decision's degree: ``P(anchor symbol = x)``, or ``N(anchor symbol = x)``.

    The necessity (possibilistic semantics, paper §4) is ``1 - max`` of the
    possibility degrees of the worlds where ``symbol`` is not anchored to ``x``.
    """
    key = ("anchor", (symbol,))
    w = np.asarray(weights, dtype=np.float64)
    if not model.table.is_hidden(key):  # every world has the default value (f)
        mask = np.full(w.shape, model.table.value(0, key) == x)
    else:
        mask = model.table.mask(key, x)
    if model.semantics is Semantics.PROBABILISTIC:
        return float(w[mask].sum())
    return necessity(w, mask, Semantics.POSSIBILISTIC)
