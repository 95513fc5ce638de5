"""Grounding: a domain and a problem compiled into numpy tables, once per problem.

Paper §4. The hypotheses become a :class:`belief.worlds.WorldTable`; the
fluents that actions assign (``robot-at``) form the *known state*, interned
as integers; for each known state the planner reaches, every ground action
is compiled once into its cost, its belief-level preconditions
(:mod:`planning.conditions`), an outcome table ``(n_outcomes, n_worlds)``
with the observed literals of each outcome and the known state it leads to.
The search then works on weight vectors only.

Static checks made here: a hidden fluent that an action assigns, an effect
on a known fluent that depends on hidden ones without an observation that
tells the cases apart, a cost fluent without a value, and two groundings of
one printed action in one state are all reported as typed errors.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from itertools import product

import numpy as np
import numpy.typing as npt

from belief.sensor_model import SensorModel
from belief.worlds import (
    BoolArray,
    FloatArray,
    FluentKey,
    OutcomeTable,
    Semantics,
    WorldTable,
    normalize,
)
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
from planning.domain import ActionSchema, Assign, ControlRule, Domain, HistoryAtom, Observe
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
    has_modality,
    is_var,
    iter_literals,
    literal_text,
)
from planning.problem import BUILTIN_CONSTANTS, Problem
from planning.reader import number

__all__ = ["CompiledProblem", "GroundAction", "KnownState"]

Binding = Mapping[str, str]
Mask = bool | BoolArray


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
    observations : tuple of tuple of str
        The observed literals of each outcome.
    next_known : tuple of int
        The known state after each outcome.
    classes : ndarray of int
        For each world, the class of its outcome distribution (worlds in one
        class cannot be told apart by this action).
    decision, fails : bool
        Decision actions close a branch; ``fails`` prints the leaf ``:fail``.
    controls : tuple of ControlCheck
        Control rules that may forbid this action.
    """

    name: tuple[str, ...]
    rank: int
    known: int
    cost: float
    tests: tuple[BeliefTest, ...]
    outcomes: OutcomeTable
    prob_table: FloatArray
    observations: tuple[tuple[str, ...], ...]
    next_known: tuple[int, ...]
    classes: np.ndarray
    decision: bool = False
    fails: bool = False
    controls: tuple[ControlCheck, ...] = ()

    @property
    def sensing(self) -> bool:
        """True when some worlds give different outcome distributions."""
        return bool(self.classes.max(initial=0) > 0)

    def text(self) -> str:
        """The action as printed in plans: ``(look-at pi2)``."""
        return "(" + " ".join(self.name) + ")"


@dataclass(eq=False, slots=True)
class KnownState:
    """Everything compiled for one known state."""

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
    ) -> None:
        self.noise = noise
        if not 0.0 < confidence <= 1.0:
            raise InvalidProblemError(f"confidence must be in (0, 1], got {confidence}")
        self.domain = domain
        self.problem = problem
        self.semantics = semantics
        self.confidence = float(confidence)
        self.constants = problem.constants()
        _check_names(domain, problem)
        self.dynamic = frozenset(
            e.fluent
            for a in domain.actions
            for c in a.results
            for alt in c.alternatives
            for e in alt.effects
            if isinstance(e, Assign)
        )
        hidden: set[FluentKey] = set()
        for h in problem.hypotheses:
            hidden |= {f.key for f in h.facts}
        for k in sorted(hidden):
            if k[0] in self.dynamic:
                raise InvalidProblemError(
                    f"fluent ({' '.join((k[0], *k[1]))}) differs between hypotheses, but actions "
                    "assign it; dynamic fluents must be known (give them in :init only)"
                )
        common = {f.key: f.value for f in problem.init if f.key in hidden}
        situations = []
        for h in problem.hypotheses:
            s = dict(common)
            for f in h.facts:
                s[f.key] = f.value
            situations.append(s)
        self.table = WorldTable.from_situations(
            situations, [h.weight for h in problem.hypotheses], [h.name for h in problem.hypotheses]
        )
        self.n_worlds = self.table.n_worlds
        self.prior = normalize(np.asarray(self.table.prior, dtype=np.float64), semantics)
        self.prob_prior = normalize(
            np.asarray(self.table.prior, dtype=np.float64), Semantics.PROBABILISTIC
        )
        known = {f.key: f.value for f in problem.init if f.key not in hidden}
        self.static = {k: v for k, v in known.items() if k[0] not in self.dynamic}
        self._known_index: dict[tuple[tuple[FluentKey, str], ...], int] = {}
        self._known: list[KnownState] = []
        self._compiled: set[int] = set()
        self.initial_known = self._intern({k: v for k, v in known.items() if k[0] in self.dynamic})
        self.goal_uses_known = any(
            lit.fluent in self.dynamic for lit in iter_literals(problem.goal)
        )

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
            self._compiled.add(index)
            self._compile(ks)
        return ks

    def known_text(self, index: int) -> str:
        """The known state as literals, e.g. ``(robot-at = r1_2)``."""
        vals = self._known[index].values
        return " ".join(literal_text(k[0], k[1], v) for k, v in vals.items())

    def _value(self, ks: KnownState, key: FluentKey) -> str:
        if key[0] in self.dynamic:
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
        for schema in self.domain.actions:
            seen: dict[tuple[str, ...], Binding] = {}
            for binding, tests in self._bindings(schema, ks):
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
                (decisions if schema.decision else actions).append(ga)
                ks.by_name[name] = ga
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
        keys: dict[tuple[tuple[str, ...], int], int] = {}
        rows: list[FloatArray] = []
        prows: list[FloatArray] = []
        order: list[tuple[tuple[str, ...], int]] = []

        def add(
            obs: tuple[str, ...], nxt: int, worlds: BoolArray, weight: float, poss: float
        ) -> None:
            k = (obs, nxt)
            if k not in keys:
                keys[k] = len(rows)
                rows.append(np.zeros(n))
                prows.append(np.zeros(n))
                order.append(k)
            i = keys[k]
            prows[i][worlds] += weight
            if self.semantics is Semantics.PROBABILISTIC:
                rows[i][worlds] += weight
            else:
                rows[i][worlds] = np.maximum(rows[i][worlds], poss)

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
                top = max(a.weight for a in clause.alternatives)
                for alt in clause.alternatives:
                    obs = []
                    vals = dict(ks.values)
                    for e in alt.effects:
                        args = tuple(_ground(a, bc) for a in e.args)
                        val = _ground(e.value, bc)
                        if isinstance(e, Observe):
                            obs.append(literal_text(e.name, args, val))
                        else:
                            vals[(e.fluent, args)] = val
                    add(tuple(obs), self._intern(vals), sel, alt.weight, alt.weight / top)
        if not assigned.all():
            add((), ks.index, ~assigned, 1.0, 1.0)
        if self.noise is not None and any(obs for obs, _ in order):
            order, rows, prows = self._with_noise(order, rows, prows)
        by_obs: dict[tuple[str, ...], int] = {}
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
        )

    def _with_noise(
        self,
        order: list[tuple[tuple[str, ...], int]],
        rows: list[FloatArray],
        prows: list[FloatArray],
    ) -> tuple[list[tuple[tuple[str, ...], int]], list[FloatArray], list[FloatArray]]:
        """Spread each outcome over what a noisy sensor reports (:meth:`SensorModel.reports`)."""
        assert self.noise is not None
        values: dict[str, list[str]] = {}
        for obs, _ in order:
            for lit in obs:
                key, _, value = lit[1:-1].partition(" = ")
                values.setdefault(key, [])
                if value not in values[key]:
                    values[key].append(value)
        n_order: list[tuple[tuple[str, ...], int]] = []
        index: dict[tuple[tuple[str, ...], int], int] = {}
        n_rows: list[FloatArray] = []
        n_prows: list[FloatArray] = []
        for (obs, nxt), row, prow in zip(order, rows, prows, strict=True):
            reports = self.noise.reports(obs, values)
            top = max(q for _, q in reports)
            for lits, q in reports:
                k = (lits, nxt)
                if k not in index:
                    index[k] = len(n_rows)
                    n_order.append(k)
                    n_rows.append(np.zeros_like(row))
                    n_prows.append(np.zeros_like(prow))
                i = index[k]
                n_prows[i] += q * prow
                if self.semantics is Semantics.PROBABILISTIC:
                    n_rows[i] += q * row
                else:
                    n_rows[i] = np.maximum(n_rows[i], np.minimum(row, q / top))
        return n_order, n_rows, n_prows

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


def _check_names(domain: Domain, problem: Problem) -> None:
    if problem.domain != domain.name:
        raise InvalidProblemError(
            f"{problem.source}: the problem is written for domain '{problem.domain}', "
            f"but the domain given is '{domain.name}'"
        )
    declared = dict(domain.fluents)
    facts = list(problem.init) + [f for h in problem.hypotheses for f in h.facts]
    objs = set(problem.objects) | set(BUILTIN_CONSTANTS)
    for f in facts:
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
