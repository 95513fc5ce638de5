"""Grounding: a domain and a problem compiled into numpy tables, once per problem.

Paper §4. The hypotheses become a :class:`belief.worlds.WorldTable`; the
fluents that actions assign and that every hypothesis agrees on
(``robot-at``) form the *known state*, interned as integers; for each known
state the planner reaches, every ground action is compiled once into its
cost, its belief-level preconditions (:mod:`planning.conditions`), an outcome
table ``(n_outcomes, n_worlds)`` with the observations of each outcome (typed
:class:`belief.observation.Observation` values, never text) and the known
state it leads to. The search then works on weight vectors only.

Causal effects on hidden fluents (PTLplan's actions that change the world,
e.g. ``(rotate ?y)`` turning a bottle so that its mark, if it has one, faces
the robot) are compiled into a :class:`belief.worlds.Transition` per outcome:
an assignment to a hidden fluent maps world ``i`` to the world ``j`` whose
situation is ``i``'s with that fluent changed; weighted alternatives with
different effects give a stochastic transition. Their meaning, as in
PTLplan, where a clause's effects and its observations are one result:

* the clause conditions (and the values generator conditions bind) are
  evaluated in the situation *before* the action;
* all effects of the chosen alternative happen together: the assignments
  change the situation, and the observations report the situation *after*
  the action (write them in terms of the new values, e.g. a clause that
  assigns ``(mark-visible-from ?y = ?p)`` may observe ``(mark! ?y = t)``);
* so an outcome ``o`` has, in world ``i``, the joint weight ``P(o, j | i)``
  of "``o`` is observed and the world becomes ``j``", and a belief progresses
  by the likelihood and then the transition (:func:`planning.progression.progress`).

An action that changes no hidden fluent has no transition (``None``: the
search's fast path). A fluent that actions assign is hidden when some
hypothesis gives it a value, or when an unobserved clause assigns it under a
condition on hidden fluents (as ``rotate`` does; actions that cannot apply
in the problem do not count); it is then hidden in every
instance an action assigns (an instance no hypothesis mentions takes its
``:init`` value, or ``f``, in every world), and it may not be the source of
an auxiliary precondition variable (``((?from) (robot-at = ?from))``).
The world table must contain every destination, and it must not change during
a search: when the problem is compiled, every reachable known state is
grounded and the worlds that effects reach are added to the table with weight
0, until nothing new appears (:meth:`CompiledProblem._close`); past
``max_worlds`` worlds this is an :class:`~planning.errors.InvalidProblemError`
naming the action.

Static checks made here: an effect on a known fluent that depends on hidden
ones without an observation that tells the cases apart, a cost fluent
without a value, and two groundings of one printed action in one state are
all reported as typed errors.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from itertools import product

import numpy as np
import numpy.typing as npt

from belief.observation import Observation
from belief.sensor_model import SensorModel
from belief.worlds import (
    BoolArray,
    FloatArray,
    FluentKey,
    OutcomeTable,
    Semantics,
    Transition,
    WorldTable,
    normalize,
)
from planning.budgets import NEVER, Deadline
from planning.conditions import (
    FALSE,
    TRUE,
    AndTest,
    BeliefTest,
    ConstTest,
    NecTest,
    NotTest,
    OrTest,
    PossTest,
    any_nec,
)
from planning.domain import (
    MAX_COST,
    ActionSchema,
    Assign,
    ControlRule,
    Domain,
    HistoryAtom,
    Observe,
)
from planning.errors import InvalidDomainError, InvalidProblemError, UndefinedNameError
from planning.formulas import (
    And,
    Const,
    Eq,
    Exists,
    Forall,
    Formula,
    Literal,
    Nec,
    Not,
    Or,
    Poss,
    free_variables,
    has_modality,
    is_var,
    iter_literals,
    literal_text,
)
from planning.options import check_semantics
from planning.problem import BUILTIN_CONSTANTS, Problem
from planning.reader import number

__all__ = ["MAX_KNOWN_STATES", "MAX_WORLDS", "CompiledProblem", "GroundAction", "KnownState"]

MAX_WORLDS = 4096
"""Default bound on the worlds of a compiled problem (hypotheses plus those effects reach)."""
MAX_KNOWN_STATES = 2000
"""Most known states explored when computing the worlds that hidden effects reach."""

Binding = Mapping[str, str]
Mask = bool | BoolArray
_SitKey = tuple[tuple[FluentKey, str], ...]
IntVec = npt.NDArray[np.int64]
_Entries = list[tuple[IntVec, IntVec, float, float]]
"""Transition entries of one outcome: (sources, destinations, probability, possibility)."""


@dataclass(frozen=True, slots=True)
class ControlCheck:
    """A control rule instantiated for one ground action."""

    rule: str
    history: tuple[HistoryAtom, ...]
    test: BeliefTest


@dataclass(eq=False, slots=True)
class GroundAction:
    """One ground action in one known state.

    Attributes
    ----------
    name : tuple of str
        The printed action, ``("look-at", "pi2")``.
    rank : int
        Declaration order (schema, then binding order): ties go to the lowest.
    cost : float
        The action's cost in this state.
    tests : tuple of BeliefTest
        Belief-level preconditions (all must hold).
    outcomes : OutcomeTable
        Outcome weights in the planning semantics.
    prob_table : ndarray, shape (n_outcomes, n_worlds)
        The same outcomes read as probabilities (for plan evaluation).
    observations : tuple of tuple of Observation
        The observations of each outcome (``(mark! pi2 = t)``), as typed values.
    next_known : tuple of int
        The known state after each outcome.
    classes : ndarray of int
        For each world, the class of its outcome distribution (worlds in one
        class cannot be told apart by this action).
    decision, fails : bool
        Decision actions close a branch; ``fails`` prints the leaf ``:fail``.
    controls : tuple of ControlCheck
        Control rules that may forbid this action.
    transitions : tuple of (Transition or None), or None
        The causal effects on hidden fluents: for each outcome, how it moves
        weight between worlds (``None`` for an outcome that changes no hidden
        fluent). ``None`` altogether when no outcome does (the fast path).
        Progress beliefs with :func:`planning.progression.progress`.
    """

    name: tuple[str, ...]
    rank: int
    known: int
    cost: float
    tests: tuple[BeliefTest, ...]
    outcomes: OutcomeTable
    prob_table: FloatArray
    observations: tuple[tuple[Observation, ...], ...]
    next_known: tuple[int, ...]
    classes: np.ndarray
    decision: bool = False
    fails: bool = False
    controls: tuple[ControlCheck, ...] = ()
    transitions: tuple[Transition | None, ...] | None = None

    @property
    def sensing(self) -> bool:
        """True when some worlds give different outcome distributions."""
        return bool(self.classes.max(initial=0) > 0)

    @property
    def pure_move(self) -> bool:
        """Whether this action only moves the known state.

        One certain outcome, no observation, no hidden effect, no belief
        precondition: it applies, and does the same, in every belief.
        """
        return (
            len(self.next_known) == 1
            and len(self.observations) == 1
            and not self.observations[0]
            and self.transitions is None
            and not self.tests
        )

    def text(self) -> str:
        """The action as printed in plans: ``(look-at pi2)``."""
        return "(" + " ".join(self.name) + ")"


@dataclass(eq=False, slots=True)
class KnownState:
    """Everything compiled for one known state.

    Attributes
    ----------
    index : int
        The interned known state.
    values : mapping FluentKey -> str
        Its dynamic known fluents (``robot-at``).
    actions : tuple of GroundAction
        The ground non-decision actions that can change some belief, in rank
        order (an action that never can, such as rotating an object that has
        no mark in any world, is only in ``by_name``).
    decisions : tuple of GroundAction
        The ground decision actions.
    goal : BeliefTest
        The goal, compiled for this state.
    by_name : dict
        Every ground action by its printed name.
    """

    index: int
    values: Mapping[FluentKey, str]
    actions: tuple[GroundAction, ...] = ()
    decisions: tuple[GroundAction, ...] = ()
    goal: BeliefTest = TRUE
    by_name: dict[tuple[str, ...], GroundAction] = field(default_factory=dict)


class CompiledProblem:
    """A problem compiled for the planner (see the module docstring).

    Parameters
    ----------
    domain, problem : Domain, Problem
    semantics : Semantics
        Probabilistic or possibilistic weights.
    confidence : float
        Threshold of ``nec`` (1 means: in every situation of non-zero weight).
    """

    def __init__(
        self,
        domain: Domain,
        problem: Problem,
        semantics: Semantics = Semantics.PROBABILISTIC,
        confidence: float = 1.0,
        noise: SensorModel | None = None,
        *,
        max_worlds: int = MAX_WORLDS,
        deadline: Deadline | None = None,
    ) -> None:
        self.deadline: Deadline = NEVER if deadline is None else deadline
        """Checked while known states compile (their ground actions): the planner lends its
        time budget's deadline here, and a state interrupted by it compiles again on next use."""
        self.noise = noise
        if not 0.0 < confidence <= 1.0:
            raise InvalidProblemError(f"confidence must be in (0, 1], got {confidence}")
        if isinstance(max_worlds, bool) or not isinstance(max_worlds, int) or max_worlds < 1:
            raise InvalidProblemError(f"max_worlds must be an integer >= 1, got {max_worlds!r}")
        self.domain = domain
        self.problem = problem
        self.semantics = check_semantics(semantics)
        self.confidence = float(confidence)
        self.constants = problem.constants()
        _check_names(domain, problem, self.deadline)
        self.dynamic = frozenset(
            e.fluent
            for a in domain.actions
            for c in a.results
            for alt in c.alternatives
            for e in alt.effects
            if isinstance(e, Assign)
        )
        given: set[FluentKey] = set()
        for h in problem.hypotheses:
            self.deadline.check()  # a problem may have hundreds of hypotheses of hundreds of facts
            given |= {f.key for f in h.facts}
        self.effect_fluents = _effect_fluents(domain, problem, self.dynamic, {k[0] for k in given})
        """Fluents whose assignments are hidden effects (see :func:`_effect_fluents`)."""
        self.known_dynamic = self.dynamic - self.effect_fluents
        """Fluents that actions assign and that every hypothesis agrees on: the known state."""
        _check_effect_bindings(domain, self.effect_fluents)
        self._hidden: set[FluentKey] = given
        self._extra: list[tuple[str, dict[FluentKey, str]]] = []
        self._pending: dict[_SitKey, tuple[str, dict[FluentKey, str]]] = {}
        self._pending_by: str | None = None
        self._promote: dict[FluentKey, str] = {}
        self._closed = False
        self._observations: dict[tuple[str, tuple[str, ...], str], Observation] = {}
        """One interned :class:`Observation` per observed literal the grounding builds."""
        self._setup()
        self.has_hidden_effects = False
        """True when some ground action changes hidden fluents (see :meth:`_close`)."""
        if self.effect_fluents:
            self._close(max_worlds)

    def _setup(self) -> None:
        """(Re)build the world table from the hypotheses and the closure worlds found so far."""
        problem = self.problem
        hidden = self._hidden
        common = {f.key: f.value for f in problem.init if f.key in hidden}
        situations: list[Mapping[FluentKey, str]] = []
        for h in problem.hypotheses:
            self.deadline.check()
            s = dict(common)
            for f in h.facts:
                s[f.key] = f.value
            situations.append(s)
        weights = [h.weight for h in problem.hypotheses]
        names = [h.name for h in problem.hypotheses]
        for name, sit in self._extra:
            situations.append(sit)
            weights.append(0.0)
            names.append(name)
        self.n_hypotheses = len(problem.hypotheses)
        """The worlds the problem gives; the table's later worlds are reached by effects only."""
        self.table = WorldTable.from_situations(
            situations, weights, names, allow_zero=True, check=self.deadline.check
        )
        self.n_worlds = self.table.n_worlds
        self._row_index: dict[bytes, int] = {}
        for i in range(self.n_worlds):
            self._row_index.setdefault(self.table.matrix[i].tobytes(), i)
        prior = np.asarray(self.table.prior, dtype=np.float64)
        self.prior = normalize(prior, self.semantics)
        self.prob_prior = normalize(prior, Semantics.PROBABILISTIC)
        known = {f.key: f.value for f in problem.init if f.key not in hidden}
        self.static = {k: v for k, v in known.items() if k[0] not in self.known_dynamic}
        self._known_index: dict[tuple[tuple[FluentKey, str], ...], int] = {}
        self._known: list[KnownState] = []
        self._compiled: set[int] = set()
        self.initial_known = self._intern(
            {k: v for k, v in known.items() if k[0] in self.known_dynamic}
        )
        self.goal_uses_known = any(
            lit.fluent in self.known_dynamic for lit in iter_literals(problem.goal)
        )
        self.decisions_use_known = any(
            a.cost.fluent in self.known_dynamic
            or any(
                lit.fluent in self.known_dynamic
                for f in (*(g.formula for g in a.precond), a.fail_when)
                for lit in iter_literals(f)
            )
            for a in self.domain.actions
            if a.decision
        )
        """Whether a decision's precondition, failure condition or cost reads a known fluent
        that actions change (``robot-at``): then where the robot is can matter to deciding."""

    def _close(self, max_worlds: int) -> None:
        """Add to the table every world that effects on hidden fluents can reach (weight 0).

        Every known state reachable from the initial one is compiled (ground
        actions in it, ignoring belief preconditions: a superset of what a
        plan can reach); an effect whose destination world is not in the
        table, or that assigns an instance of a hidden fluent no hypothesis
        mentions (it becomes hidden too, with its ``:init`` value in every
        world), is recorded; then the table is rebuilt and the pass repeated
        until nothing new appears. The result is the closure of the
        hypotheses under the effects, so the table never changes during a
        search and every transition is a map between its worlds.

        Raises
        ------
        InvalidProblemError
            Naming the action whose effects lead past ``max_worlds`` worlds,
            or when more than :data:`MAX_KNOWN_STATES` known states are reachable.
        """
        while True:
            self._pending, self._pending_by, self._promote = {}, None, {}
            order = [self.initial_known]
            seen = {self.initial_known}
            i = 0
            while i < len(order):
                ks = self.known(order[i])
                i += 1
                for ga in (*ks.actions, *ks.decisions):
                    for nk in ga.next_known:
                        if nk not in seen:
                            if len(seen) >= MAX_KNOWN_STATES:
                                raise InvalidProblemError(
                                    "cannot compute the worlds that the effects of "
                                    f"{self._effect_actions()} on hidden fluents reach: more than "
                                    f"{MAX_KNOWN_STATES} known states are reachable"
                                )
                            seen.add(nk)
                            order.append(nk)
            if self._promote:
                self._hidden |= set(self._promote)
                self._extra = []  # worlds found so far lack the new columns: start again
                self._setup()
                continue
            if not self._pending:
                break
            if self.n_worlds + len(self._pending) > max_worlds:
                raise InvalidProblemError(
                    f"the effects of action {self._pending_by} on hidden fluents lead to more than "
                    f"{max_worlds} worlds (from {self.n_hypotheses} hypotheses): the closure of "
                    "the hypotheses under the domain's effects cannot be built; bound the effects "
                    "(preconditions, fewer values) or raise max_worlds"
                )
            self._extra += list(self._pending.values())
            self._setup()
        self._closed = True
        self.has_hidden_effects = any(
            ga.transitions is not None for k in range(self.n_known) for ga in self.known(k).actions
        )

    def _effect_actions(self) -> str:
        """The names of the schemas that assign hidden fluents, for messages."""
        names = [
            a.name
            for a in self.domain.actions
            if any(
                isinstance(e, Assign) and e.fluent in self.effect_fluents
                for c in a.results
                for alt in c.alternatives
                for e in alt.effects
            )
        ]
        return ", ".join(f"({n} ...)" for n in names)

    # -------------------------------------------------------------- known states
    def _intern(self, values: Mapping[FluentKey, str]) -> int:
        key = tuple(sorted((k, v) for k, v in values.items() if v != "f"))
        i = self._known_index.get(key)
        if i is None:
            i = len(self._known)
            self._known_index[key] = i
            self._known.append(KnownState(i, dict(key)))
        return i

    @property
    def n_known(self) -> int:
        """Number of known states interned so far."""
        return len(self._known)

    def known(self, index: int) -> KnownState:
        """The compiled known state ``index`` (compiled on first use)."""
        ks = self._known[index]
        if index not in self._compiled:
            self._compile(ks)
            self._compiled.add(index)  # after: a compilation the deadline stopped starts again
        return ks

    def known_text(self, index: int) -> str:
        """The known state as literals, e.g. ``(robot-at = r1_2)``."""
        vals = self._known[index].values
        return " ".join(literal_text(k[0], k[1], v) for k, v in vals.items())

    def _value(self, ks: KnownState, key: FluentKey) -> str:
        if key[0] in self.known_dynamic:
            return ks.values.get(key, "f")
        return self.static.get(key, "f")

    # ------------------------------------------------------------------ formulas
    def world_mask(self, f: Formula, b: Binding, ks: KnownState) -> Mask:
        """The worlds where the world-level formula ``f`` holds (a bool when known)."""
        if isinstance(f, Literal):
            args = tuple(_ground(a, b) for a in f.args)
            value = _ground(f.value, b)
            key = (f.fluent, args)
            if self.table.is_hidden(key):
                return self.table.mask(key, value)
            return self._value(ks, key) == value
        if isinstance(f, Eq):
            return _ground(f.left, b) == _ground(f.right, b)
        if isinstance(f, Const):
            return f.value
        if isinstance(f, And):
            out: Mask = True
            for x in f.items:
                out = _and(out, self.world_mask(x, b, ks))
                if out is False:
                    return False
            return out
        if isinstance(f, Or):
            out = False
            for x in f.items:
                out = _or(out, self.world_mask(x, b, ks))
                if out is True:
                    return True
            return out
        if isinstance(f, Not):
            m = self.world_mask(f.item, b, ks)
            return (not m) if isinstance(m, bool) else ~m
        if isinstance(f, Exists | Forall):
            acc: Mask = isinstance(f, Forall)
            for combo in product(self.constants, repeat=len(f.variables)):
                m = self.world_mask(f.body, {**b, **dict(zip(f.variables, combo, strict=True))}, ks)
                acc = _and(acc, m) if isinstance(f, Forall) else _or(acc, m)
                if isinstance(acc, bool) and acc is not isinstance(f, Forall):
                    return acc
            return acc
        raise InvalidDomainError(f"{f}: nec and poss apply to belief states, not inside {f}")

    def belief_test(self, f: Formula, b: Binding, ks: KnownState) -> BeliefTest:
        """Compile the belief-level formula ``f`` (plain parts read as ``nec``)."""
        if not has_modality(f) or isinstance(f, Nec):
            body = f.body if isinstance(f, Nec) else f
            m = self.world_mask(body, b, ks)
            if isinstance(m, bool):
                return TRUE if m else FALSE
            if m.all():
                return TRUE
            if not m.any():
                return FALSE
            return NecTest(m, self.semantics, self.confidence)
        if isinstance(f, Poss):
            m = self.world_mask(f.body, b, ks)
            if isinstance(m, bool):
                return TRUE if m else FALSE
            return PossTest(m, self.semantics) if m.any() else FALSE
        if isinstance(f, Not):
            t = self.belief_test(f.item, b, ks)
            return ConstTest(not t.value) if isinstance(t, ConstTest) else NotTest(t)
        items: list[BeliefTest] = []
        is_and = isinstance(f, And | Forall)
        if isinstance(f, And | Or):
            subs = [(x, b) for x in f.items]
        else:
            assert isinstance(f, Exists | Forall)
            subs = [
                (f.body, {**b, **dict(zip(f.variables, combo, strict=True))})
                for combo in product(self.constants, repeat=len(f.variables))
            ]
        for x, bx in subs:
            t = self.belief_test(x, bx, ks)
            if isinstance(t, ConstTest):
                if t.value is not is_and:
                    return t
                continue
            items.append(t)
        if not items:
            return TRUE if is_and else FALSE
        if len(items) == 1:
            return items[0]
        if is_and:
            return AndTest(tuple(items))
        necs = tuple(t for t in items if isinstance(t, NecTest))
        if len(necs) == len(items):
            return any_nec(necs)
        return OrTest(tuple(items))

    # ----------------------------------------------------------------- grounding
    def _compile(self, ks: KnownState) -> None:
        ks.goal = self.belief_test(self.problem.goal, {}, ks)
        actions: list[GroundAction] = []
        decisions: list[GroundAction] = []
        rank = 0
        deadline = self.deadline
        for schema in self.domain.actions:
            seen: dict[tuple[str, ...], Binding] = {}
            deadline.check()
            for binding, tests in self._bindings(schema, ks):
                deadline.check()
                name = (schema.name, *(binding[p] for p in schema.params))
                if name in seen:
                    raise InvalidDomainError(
                        f"action ({' '.join(name)}) has two groundings in the state "
                        f"{self.known_text(ks.index) or '(initial)'}: its auxiliary variables "
                        "must be bound uniquely by :precond"
                    )
                seen[name] = binding
                ga = self._ground(schema, binding, tests, ks, rank)
                rank += 1
                ks.by_name[name] = ga
                if not schema.decision and _no_op(ga, ks.index):
                    continue  # e.g. (rotate cup1) of an object without a mark: never a candidate
                (decisions if schema.decision else actions).append(ga)
        ks.actions = tuple(actions)
        ks.decisions = tuple(decisions)

    def _bindings(
        self, schema: ActionSchema, ks: KnownState
    ) -> list[tuple[dict[str, str], tuple[BeliefTest, ...]]]:
        out: list[tuple[dict[str, str], tuple[BeliefTest, ...]]] = [({}, ())]
        for g in schema.precond:
            nxt = []
            for b, tests in out:
                fresh = [v for v in g.variables if v not in b]
                for combo in self._candidates(g.formula, fresh, b, ks):
                    b2 = {**b, **dict(zip(fresh, combo, strict=True))}
                    t = self.belief_test(g.formula, b2, ks)
                    if t is FALSE or (isinstance(t, ConstTest) and not t.value):
                        continue
                    nxt.append((b2, tests if isinstance(t, ConstTest) else (*tests, t)))
            out = nxt
        return out

    def _candidates(
        self, f: Formula, fresh: list[str], b: Binding, ks: KnownState
    ) -> list[tuple[str, ...]]:
        # Fast path: (fluent bound-args = ?v) on a known fluent binds ?v directly.
        if (
            len(fresh) == 1
            and isinstance(f, Literal)
            and f.value == fresh[0]
            and all(not is_var(a) or a in b for a in f.args)
        ):
            key = (f.fluent, tuple(_ground(a, b) for a in f.args))
            if not self.table.is_hidden(key):
                return [(self._value(ks, key),)]
        # Fast path: (fluent ... ?v ... = value) keeps the constants for which it can hold,
        # in declaration order (a pre-filter: the caller still compiles the test).
        if (
            len(fresh) == 1
            and isinstance(f, Literal)
            and fresh[0] in f.args
            and not is_var(f.value)
            and all(not is_var(a) or a in b or a == fresh[0] for a in f.args)
        ):
            out: list[tuple[str, ...]] = []
            for c in self.constants:
                key = (f.fluent, tuple(c if a == fresh[0] else _ground(a, b) for a in f.args))
                if self.table.is_hidden(key) or self._value(ks, key) == f.value:
                    out.append((c,))
            return out
        return list(product(self.constants, repeat=len(fresh)))

    def _cost(self, schema: ActionSchema, b: Binding, ks: KnownState) -> float:
        c = schema.cost
        if c.fluent is None:
            assert c.number is not None
            return c.number
        key = (c.fluent, tuple(_ground(a, b) for a in c.args))
        text = "(" + " ".join((key[0], *key[1])) + ")"
        if self.table.is_hidden(key):
            raise InvalidProblemError(
                f"the cost {text} of action {schema.name} differs between hypotheses"
            )
        v = self._value(ks, key)
        try:
            x = float(v)
        except ValueError:
            raise InvalidProblemError(
                f"the cost of action ({schema.name} ...) needs the numeric fluent {text}, "
                "which the problem does not give"
                if v == "f"
                else f"{text} = {v} is not a number"
            ) from None
        if not np.isfinite(x) or x < 0:
            raise InvalidProblemError(f"the cost {text} = {v} must be a finite number >= 0")
        if x > MAX_COST:
            raise InvalidProblemError(
                f"the cost {text} = {v} of action {schema.name} is larger than {MAX_COST:g}, "
                "the largest cost the planner can add up without overflow"
            )
        return x

    def _ground(
        self,
        schema: ActionSchema,
        b: Binding,
        tests: tuple[BeliefTest, ...],
        ks: KnownState,
        rank: int,
    ) -> GroundAction:
        n = self.n_worlds
        name = (schema.name, *(b[p] for p in schema.params))
        text = "(" + " ".join(name) + ")"
        assigned = np.zeros(n, dtype=bool)
        keys: dict[tuple[tuple[Observation, ...], int], int] = {}
        rows: list[FloatArray] = []
        prows: list[FloatArray] = []
        ents: list[_Entries] = []
        order: list[tuple[tuple[Observation, ...], int]] = []
        moves = False  # some effect changes a hidden fluent in some world

        def add(
            obs: tuple[Observation, ...],
            nxt: int,
            worlds: BoolArray,
            weight: float,
            poss: float,
            src: IntVec,
            dst: IntVec,
        ) -> None:
            k = (obs, nxt)
            if k not in keys:
                keys[k] = len(rows)
                rows.append(np.zeros(n))
                prows.append(np.zeros(n))
                ents.append([])
                order.append(k)
            i = keys[k]
            prows[i][worlds] += weight
            if self.semantics is Semantics.PROBABILISTIC:
                rows[i][worlds] += weight
            else:
                rows[i][worlds] = np.maximum(rows[i][worlds], poss)
            ents[i].append((src, dst, weight, poss))

        for clause in schema.results:
            combos = product(self.constants, repeat=len(clause.variables))
            for combo in combos:
                bc = {**b, **dict(zip(clause.variables, combo, strict=True))}
                m = self.world_mask(clause.condition, bc, ks)
                sel = (
                    (~assigned)
                    if m is True
                    else (np.zeros(n, dtype=bool) if m is False else m & ~assigned)
                )
                if not sel.any():
                    continue
                assigned |= sel
                src = np.flatnonzero(sel)
                top = max(a.weight for a in clause.alternatives)
                for alt in clause.alternatives:
                    obs: list[Observation] = []
                    vals = dict(ks.values)
                    hidden: list[tuple[FluentKey, str]] = []
                    for e in alt.effects:
                        args = tuple(_ground(a, bc) for a in e.args)
                        val = _ground(e.value, bc)
                        if isinstance(e, Observe):
                            obs.append(self._observation(e.name, args, val))
                        elif self.table.is_hidden((e.fluent, args)):
                            hidden.append(((e.fluent, args), val))
                        elif e.fluent in self.effect_fluents:
                            if self._closed:
                                raise InvalidProblemError(
                                    f"action {text} assigns a hidden fluent outside the closure"
                                )
                            self._promote.setdefault((e.fluent, args), text)
                        else:
                            vals[(e.fluent, args)] = val
                    dst = self._destinations(src, hidden, text) if hidden else src
                    moves = moves or dst is not src
                    add(tuple(obs), self._intern(vals), sel, alt.weight, alt.weight / top, src, dst)
        if not assigned.all():
            rest = np.flatnonzero(~assigned)
            add((), ks.index, ~assigned, 1.0, 1.0, rest, rest)
        if self.noise is not None and any(obs for obs, _ in order):
            order, rows, prows, ents = self._with_noise(order, rows, prows, ents)
        transitions = _transitions(ents, n) if moves else None
        by_obs: dict[tuple[Observation, ...], int] = {}
        for seen_obs, nxt in order:
            if seen_obs in by_obs and by_obs[seen_obs] != nxt:
                raise InvalidProblemError(
                    f"action {text}: outcomes with the same observations lead to different known "
                    f"states ({self.known_text(by_obs[seen_obs])} / {self.known_text(nxt)}); "
                    "an effect on a known fluent must not depend on hidden fluents unobserved"
                )
            by_obs[seen_obs] = nxt
        if len(order) > 1 and any(not obs for obs, _ in order):
            raise InvalidDomainError(
                f"action {text} has outcomes with and without observations; every outcome of an "
                "action that branches must observe something"
            )
        table = np.array(rows)
        ptable = np.array(prows)
        classes = _column_classes(np.round(table, 12))
        fails = False
        if schema.decision:
            fm = self.world_mask(schema.fail_when, b, ks)
            if not isinstance(fm, bool):
                raise InvalidDomainError(
                    f":fail-when of {schema.name} must not depend on hidden fluents"
                )
            fails = fm
        controls = tuple(self._controls(name, ks))
        return GroundAction(
            name,
            rank,
            ks.index,
            self._cost(schema, b, ks),
            tests,
            OutcomeTable(table, tuple(obs for obs, _ in order)),
            ptable,
            tuple(obs for obs, _ in order),
            tuple(nxt for _, nxt in order),
            np.asarray(classes, dtype=np.int64).reshape(-1),
            schema.decision,
            fails,
            controls,
            transitions,
        )

    def _with_noise(
        self,
        order: list[tuple[tuple[Observation, ...], int]],
        rows: list[FloatArray],
        prows: list[FloatArray],
        ents: list[_Entries],
    ) -> tuple[
        list[tuple[tuple[Observation, ...], int]],
        list[FloatArray],
        list[FloatArray],
        list[_Entries],
    ]:
        """Spread each outcome over what a noisy sensor reports (:meth:`SensorModel.reports`).

        The report depends on the observations only (the values each observed
        fluent instance takes across the outcomes, by :attr:`Observation.key`,
        are what a sensor may confuse), so a report's
        transition is the reported outcomes' transitions, scaled by its
        probability (capped at its relative possibility).
        """
        assert self.noise is not None
        values: dict[tuple[str, tuple[str, ...]], list[str]] = {}
        for obs, _ in order:
            for ob in obs:
                seen = values.setdefault(ob.key, [])
                if ob.value not in seen:
                    seen.append(ob.value)
        n_order: list[tuple[tuple[Observation, ...], int]] = []
        index: dict[tuple[tuple[Observation, ...], int], int] = {}
        n_rows: list[FloatArray] = []
        n_prows: list[FloatArray] = []
        n_ents: list[_Entries] = []
        for (obs, nxt), row, prow, ent in zip(order, rows, prows, ents, strict=True):
            reports = self.noise.reports(obs, values)
            top = max(q for _, q in reports)
            for reported, q in reports:
                k = (reported, nxt)
                if k not in index:
                    index[k] = len(n_rows)
                    n_order.append(k)
                    n_rows.append(np.zeros_like(row))
                    n_prows.append(np.zeros_like(prow))
                    n_ents.append([])
                i = index[k]
                n_prows[i] += q * prow
                if self.semantics is Semantics.PROBABILISTIC:
                    n_rows[i] += q * row
                else:
                    n_rows[i] = np.maximum(n_rows[i], np.minimum(row, q / top))
                n_ents[i] += [(src, dst, q * p, min(pi, q / top)) for src, dst, p, pi in ent]
        return n_order, n_rows, n_prows, n_ents

    def _observation(self, name: str, args: tuple[str, ...], value: str) -> Observation:
        """The observation ``(name args = value)``, built (and checked) once per problem."""
        key = (name, args, value)
        found = self._observations.get(key)
        if found is None:
            found = self._observations[key] = Observation(name, args, value)
        return found

    def _destinations(self, src: IntVec, hidden: list[tuple[FluentKey, str]], text: str) -> IntVec:
        """The world each world of ``src`` becomes when the hidden assignments are applied.

        ``src`` itself when nothing changes. A destination missing from the
        table is recorded for :meth:`_close` (and mapped to its source until
        the table is rebuilt).
        """
        t = self.table
        cols = [t.columns[k] for k, _ in hidden]
        codes = [t.values.index(v) if v in t.values else -1 for _, v in hidden]
        before = t.matrix[src]
        after = before.copy()
        after[:, cols] = codes
        changed = np.flatnonzero((after != before).any(axis=1))
        if changed.size == 0:
            return src
        dst = src.copy()
        for r in changed:
            j = self._row_index.get(after[r].tobytes()) if min(codes) >= 0 else None
            if j is None:
                if self._closed:  # every reachable known state was grounded by _close
                    raise InvalidProblemError(
                        f"action {text} leads to a world outside the closure of the hypotheses"
                    )
                world = int(src[r])
                sit = t.situation(world)
                for k, v in hidden:
                    sit[k] = v
                skey = tuple(sorted((k, v) for k, v in sit.items() if v != t.values[0]))
                if skey not in self._pending:
                    self._pending[skey] = (f"{t.names[world]} after {text}", sit)
                    self._pending_by = self._pending_by or text
                j = world
            dst[r] = j
        return dst

    def _controls(self, name: tuple[str, ...], ks: KnownState) -> list[ControlCheck]:
        out = []
        for rule in self.domain.controls:
            b = _match(rule, name)
            if b is None:
                continue
            hist = tuple(
                HistoryAtom(h.kind, h.action, tuple(b.get(a, a) for a in h.args))
                for h in rule.history
            )
            out.append(ControlCheck(rule.name, hist, self.belief_test(rule.formula, b, ks)))
        return out


def _no_op(ga: GroundAction, known: int) -> bool:
    """Whether ``ga`` leaves every belief as it is.

    One certain outcome that observes nothing, in the same known state, with
    no hidden effect: it costs and never helps, so no planner needs to try
    it (a plan that uses it still evaluates and executes, through ``by_name``).
    """
    return (
        len(ga.observations) == 1
        and not ga.observations[0]
        and ga.next_known[0] == known
        and ga.transitions is None
    )


def _effect_fluents(
    domain: Domain, problem: Problem, dynamic: frozenset[str], hidden_names: set[str]
) -> frozenset[str]:
    """The assigned fluents that must be hidden: their assignments are tracked by the belief.

    A fluent that actions assign is hidden when some hypothesis gives one of
    its instances a value, or when an action assigns it in a clause whose
    condition reads a fluent that hypotheses give and whose alternatives
    observe nothing (``(rotate ?y)`` sets ``(mark-visible-from ?y)`` only if
    ``(mark ?y = t)``, unobserved: only the belief can follow it). Other
    assigned fluents (``robot-at``) are known. Actions that cannot apply in
    the problem at all (:func:`_may_apply`) do not count, so such a problem
    keeps the static fast path.
    """
    out: set[str] = set()
    for a in domain.actions:
        if not _may_apply(a, problem, dynamic | hidden_names):
            continue
        for clause in a.results:
            reads = {lit.fluent for lit in iter_literals(clause.condition)}
            blind = not any(
                isinstance(e, Observe) for alt in clause.alternatives for e in alt.effects
            )
            for alt in clause.alternatives:
                for e in alt.effects:
                    if isinstance(e, Assign) and (
                        e.fluent in hidden_names or (blind and reads & hidden_names)
                    ):
                        out.add(e.fluent)
    return frozenset(out)


def _may_apply(schema: ActionSchema, problem: Problem, varying: set[str] | frozenset[str]) -> bool:
    """False when a precondition needs a fixed fact the problem does not have.

    A precondition generator that is a literal (or a conjunction of literals)
    on a fluent no action assigns and no hypothesis gives, with a constant
    value other than ``f``, such as ``((?y) (turnable ?y))``, needs some
    ``:init`` fact of that fluent with that value.
    """
    facts = {(f.fluent, f.value) for f in problem.init}
    for g in schema.precond:
        items = g.formula.items if isinstance(g.formula, And) else (g.formula,)
        for lit in items:
            if (
                isinstance(lit, Literal)
                and lit.fluent not in varying
                and not is_var(lit.value)
                and lit.value != "f"
                and (lit.fluent, lit.value) not in facts
            ):
                return False
    return True


def _check_effect_bindings(domain: Domain, effect_fluents: frozenset[str]) -> None:
    """A fluent that hypotheses disagree on and actions assign may not bind auxiliary variables.

    A precondition ``((?from) (robot-at = ?from))`` of ``(move ?to)`` reads
    where the robot is to ground the action (its cost, its effects); with
    ``robot-at`` hidden, one printed action would have one grounding per
    world. Such a fluent must be known.
    """
    for a in domain.actions:
        for g in a.precond:
            aux = set(g.variables) - set(a.params)
            for lit in iter_literals(g.formula):
                bound = sorted(aux & free_variables(lit))
                if lit.fluent in effect_fluents and bound:
                    raise InvalidProblemError(
                        f"fluent ({lit.fluent} ...) differs between hypotheses, but actions assign "
                        f"it and action ({a.name} ...) binds {bound[0]} from it in :precond; a "
                        "fluent that preconditions bind auxiliary variables from must be known "
                        "(give it in :init only)"
                    )


def _transitions(ents: list[_Entries], n: int) -> tuple[Transition | None, ...]:
    """Each outcome's transition, ``None`` for an outcome that leaves every world as it is."""
    out: list[Transition | None] = []
    for ent in ents:
        if all(src is dst for src, dst, _, _ in ent):
            out.append(None)
            continue
        src = np.concatenate([e[0] for e in ent])
        dst = np.concatenate([e[1] for e in ent])
        prob = np.concatenate([np.full(e[0].shape[0], e[2]) for e in ent])
        poss = np.concatenate([np.full(e[0].shape[0], e[3]) for e in ent])
        out.append(Transition(src, dst, prob, poss, n))
    return tuple(out)


def _match(rule: ControlRule, name: tuple[str, ...]) -> dict[str, str] | None:
    if rule.action != name[0]:
        return None
    b: dict[str, str] = {}
    for pat, val in zip(rule.args, name[1:], strict=True):
        if is_var(pat):
            if b.setdefault(pat, val) != val:
                return None
        elif pat != val:
            return None
    return b


def _column_classes(table: FloatArray) -> npt.NDArray[np.int64]:
    """Label the columns of ``table`` by equality, in order of first appearance.

    Only the partition matters (worlds with one label cannot be told apart);
    a dict over the columns' bytes is about ten times faster than
    ``np.unique(axis=0)`` on the small tables of ground actions.
    """
    seen: dict[bytes, int] = {}
    cols = np.ascontiguousarray(table.T)
    out = np.fromiter(
        (seen.setdefault(c.tobytes(), len(seen)) for c in cols), dtype=np.int64, count=len(cols)
    )
    return out


def _ground(term: str, b: Binding) -> str:
    if not is_var(term):
        return term
    v = b.get(term)
    if v is None:
        raise InvalidDomainError(f"variable {term} is not bound")
    return v


def _and(a: Mask, c: Mask) -> Mask:
    if a is False or c is False:
        return False
    if a is True:
        return c
    if c is True:
        return a
    return a & c


def _or(a: Mask, c: Mask) -> Mask:
    if a is True or c is True:
        return True
    if a is False:
        return c
    if c is False:
        return a
    return a | c


def _check_names(domain: Domain, problem: Problem, deadline: Deadline = NEVER) -> None:
    if problem.domain != domain.name:
        raise InvalidProblemError(
            f"{problem.source}: the problem is written for domain '{problem.domain}', "
            f"but the domain given is '{domain.name}'"
        )
    declared = dict(domain.fluents)
    facts = list(problem.init) + [f for h in problem.hypotheses for f in h.facts]
    objs = set(problem.objects) | set(BUILTIN_CONSTANTS)
    for i, f in enumerate(facts):
        if not i & 4095:
            deadline.check()
        if f.fluent not in declared:
            raise UndefinedNameError(
                f"{problem.source}: undefined fluent '{f.fluent}' in {f}: the domain "
                f"'{domain.name}' does not declare it",
                "fluent",
                f.fluent,
            )
        for t in (*f.args, f.value):
            if t not in objs and number(t) is None:
                raise UndefinedNameError(
                    f"{problem.source}: undefined object '{t}' in {f}", "object", t
                )
    for lit in iter_literals(problem.goal):
        if lit.fluent not in declared:
            raise UndefinedNameError(
                f"{problem.source}: undefined fluent '{lit.fluent}' in the goal",
                "fluent",
                lit.fluent,
            )
