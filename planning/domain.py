"""The action model: ``ptl-action`` schemas, control rules and domains.

Paper §4, "Generating the recovery plan". An action schema has

* a ``:name`` with parameters, ``(look-at ?y)``;
* a ``:precond``: generators ``((?vars) formula)`` that bind the parameters
  (and auxiliary variables such as the robot's place ``?p``) in order, each
  formula a belief-level condition (``(nec ...)`` may appear, as in the
  ``anchor`` action);
* ``:results``, a ``cond`` of clauses ``(condition effect ...)``: in every
  situation the first clause whose condition holds applies. Effects are
  causal assignments ``(robot-at = ?p)`` and observations
  ``(obs (mark! ?y = t))``; a clause may instead list weighted alternatives
  ``(0.9 (obs (mark! ?y = t))) (0.1 (obs (mark! ?y = f)))`` (probabilities,
  or possibility degrees in the possibilistic semantics);
* an optional ``:cost`` (a number or a numeric fluent, default 1);
* ``:execute``, the executable tasks the action translates to (kept as text
  for the executor);
* the extensions ``:decision t`` (the action is the decision that closes a
  branch, like ``(anchor ?s ?x)``; see :mod:`planning.search`) and
  ``:fail-when F`` (a branch closed by this decision is printed ``:fail``
  when F holds, e.g. ``(= ?x f)``: the object could not be identified).

A ``ptl-control`` rule forbids actions in given search contexts, the paper's
pruning of belief states "that invalidate a given temporal logic formula",
in a restricted form (see :class:`ControlRule`).
"""

from __future__ import annotations

from dataclasses import dataclass, field

from planning.formulas import Const, Formula, NumericTerm

MAX_COST = 1e100
"""The largest action cost (and failure cost) the planner accepts.

Costs add up along a plan's paths and are weighed by probabilities: a cost near the largest
float (``1e308``) would overflow to ``inf`` after two actions, and every plan would look
equally bad. Larger costs are typed errors (:class:`~planning.errors.InvalidDomainError` for a
domain's ``:cost``, :class:`~planning.errors.InvalidProblemError` for a cost fluent's value).
"""

_UNIT_COST = NumericTerm(number=1.0)
_NEVER = Const(False)
_ALWAYS = Const(True)

__all__ = [
    "MAX_COST",
    "ActionSchema",
    "Alternative",
    "Assign",
    "ControlRule",
    "Domain",
    "Generator",
    "HistoryAtom",
    "Observe",
    "ResultClause",
]


@dataclass(frozen=True, slots=True)
class Assign:
    """A causal effect ``(fluent args = value)``: the fluent takes ``value``."""

    fluent: str
    args: tuple[str, ...]
    value: str


@dataclass(frozen=True, slots=True)
class Observe:
    """An observation effect ``(obs (name args = value))``: the agent observes this literal."""

    name: str
    args: tuple[str, ...]
    value: str


Effect = Assign | Observe


@dataclass(frozen=True, slots=True)
class Alternative:
    """One weighted outcome of a result clause."""

    weight: float
    effects: tuple[Effect, ...]


@dataclass(frozen=True, slots=True)
class ResultClause:
    """``(condition effect ...)`` or ``(condition (w effect ...) ...)``.

    A clause whose condition is written as a generator, ``((?o) (odor ?y = ?o))``,
    binds ``variables`` in each situation to the first constants (in
    declaration order) that make the condition hold, so that an effect can
    report a hidden value: ``(obs (odor! ?y = ?o))``.
    """

    condition: Formula
    alternatives: tuple[Alternative, ...]
    variables: tuple[str, ...] = ()


@dataclass(frozen=True, slots=True)
class Generator:
    """A precondition item ``((?vars) formula)``: bind ``variables`` so that ``formula`` holds."""

    variables: tuple[str, ...]
    formula: Formula


@dataclass(frozen=True, slots=True)
class ActionSchema:
    """A ``ptl-action``.

    Attributes
    ----------
    name : str
        The action's name (``"look-at"``).
    params : tuple of str
        The parameters of ``:name`` (``("?y",)``), printed in plans.
    precond : tuple of Generator
        Bind parameters and auxiliary variables, in order.
    results : tuple of ResultClause
        The ``cond`` clauses, in order.
    cost : NumericTerm
        The action's cost.
    execute : tuple of str
        The ``:execute`` tasks, as text.
    decision : bool
        A decision action closes a branch (``anchor``).
    fail_when : Formula
        A decision for which this holds ends its branch in ``:fail``.
    index : int
        Declaration order in the domain (ties are broken by it).
    """

    name: str
    params: tuple[str, ...]
    precond: tuple[Generator, ...]
    results: tuple[ResultClause, ...]
    cost: NumericTerm = _UNIT_COST
    execute: tuple[str, ...] = ()
    decision: bool = False
    fail_when: Formula = _NEVER
    index: int = 0


@dataclass(frozen=True, slots=True)
class HistoryAtom:
    """A condition on the branch's past actions.

    ``kind`` is ``"last"`` (the previous action matches ``pattern``) or
    ``"since-obs"`` (an action matching it was done since the branch's last
    observation split). ``pattern`` is ``(action-name, args)``; variables in
    it are shared with the rule's ``:forbid`` pattern.
    """

    kind: str
    action: str
    args: tuple[str, ...]


@dataclass(frozen=True, slots=True)
class ControlRule:
    """``(ptl-control :name N :forbid (action args) :when (cond ...))``.

    The planner never applies a ground action that matches ``forbid`` while
    every history atom and ``formula`` holds. This is the past-time fragment
    of PTLplan's temporal control formulas that a memoizing planner can use
    soundly (the relevant history is part of the memo key).
    """

    name: str
    action: str
    args: tuple[str, ...]
    history: tuple[HistoryAtom, ...] = ()
    formula: Formula = _ALWAYS


@dataclass(frozen=True, slots=True)
class Domain:
    """A ``ptl-domain``: fluent declarations, action schemas and control rules."""

    name: str
    fluents: tuple[tuple[str, int], ...]
    actions: tuple[ActionSchema, ...]
    controls: tuple[ControlRule, ...] = ()
    source: str = field(default="<string>", compare=False)

    def arity(self, fluent: str) -> int | None:
        """The declared arity of ``fluent``, or ``None`` when it is not declared."""
        for name, n in self.fluents:
            if name == fluent:
                return n
        return None

    def action(self, name: str) -> ActionSchema | None:
        """The schema called ``name``, if any."""
        for a in self.actions:
            if a.name == name:
                return a
        return None
