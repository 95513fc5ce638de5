"""Which of a domain's control rules are proved sound on a compiled problem.

A control rule (:class:`planning.domain.ControlRule`, the paper's "eliminate
belief states that invalidate a given temporal logic formula") prunes plans;
it is *sound* on a problem when some optimal plan survives it. The planner
applies a rule only where that is proved here, on the problem's own ground
actions, and drops it otherwise (:attr:`planning.search.PlanResult.dropped_controls`
says which and why): a rule that holds "with distances that obey the triangle
inequality" is wrong on a robot's map whose path lengths do not (measured on
the simulator's: 107 of Table 1's 131 b4 problems break it, and on one of
them the shipped ``no-double-move`` rule returned a plan costing 4.7735
against the optimum 4.7050).

The shape proved is "no two ``X`` in a row": ``:forbid (X ?a ...)`` ``:when
((last (X ?b ...)))`` with variables only and no belief condition. It is sound
when every ground ``X`` only moves the known state (one outcome, no
observation, no hidden effect, no belief precondition) and any two in a row,
from ``k`` through ``k1`` to ``k2``, either come back to ``k`` or are matched
by one ground ``X`` from ``k`` to ``k2`` costing no more. Then replacing the
pair by the single action leaves the belief, the known state and the rule's
history (the last action is an ``X`` either way) as they were, at no more
cost, so every plan has a counterpart of no more cost that the rule keeps.
Checked over the known states reachable from the initial one (at most
:data:`planning.heuristics.MAX_KNOWN_STATES`). A rule of any
other shape cannot be proved here and is dropped too.
"""

from __future__ import annotations

from planning.budgets import NEVER, Deadline
from planning.domain import ControlRule
from planning.formulas import Const, is_var
from planning.grounding import CompiledProblem
from planning.heuristics import MAX_KNOWN_STATES, reachable_known

__all__ = ["proved_controls"]


def proved_controls(
    c: CompiledProblem,
    deadline: Deadline = NEVER,
    known: tuple[list[int], bool] | None = None,
) -> tuple[frozenset[str], dict[str, str]]:
    """The names of the rules proved sound on ``c``, and why each other rule is dropped.

    ``known``: the reachable known states and whether that is all of them, when already
    walked (:func:`planning.heuristics.reachable_known`, as :class:`~planning.heuristics.Bounds`
    keeps them); else they are walked here.
    """
    kept: set[str] = set()
    dropped: dict[str, str] = {}
    for rule in c.domain.controls:
        why = _why_unsound(c, rule, deadline, known)
        if why is None:
            kept.add(rule.name)
        else:
            dropped[rule.name] = why
    return frozenset(kept), dropped


def _shape(rule: ControlRule) -> bool:
    """Whether ``rule`` is "no two ``X`` in a row" with variables only."""
    if rule.formula != Const(True) or len(rule.history) != 1:
        return False
    h = rule.history[0]
    return (
        h.kind == "last"
        and h.action == rule.action
        and all(is_var(a) for a in (*rule.args, *h.args))
        and len(set(rule.args)) == len(rule.args)
        and not set(rule.args) & set(h.args)
    )


def _why_unsound(
    c: CompiledProblem,
    rule: ControlRule,
    deadline: Deadline,
    known: tuple[list[int], bool] | None,
) -> str | None:
    if not _shape(rule):
        return "its shape is not one the planner can prove sound (no two X in a row)"
    name = rule.action
    reachable, complete = known if known is not None else reachable_known(c, deadline)
    if not complete:
        return f"more than {MAX_KNOWN_STATES} known states to check"
    moves: dict[int, dict[int, float]] = {}  # known state -> next known state -> cheapest X
    for k in reachable:
        deadline.check()
        out: dict[int, float] = {}
        for ga in (*c.known(k).actions, *c.known(k).decisions):
            if ga.name[0] == name and len(ga.name) - 1 == len(rule.args):
                if not ga.pure_move:
                    return f"({' '.join(ga.name)}) does more than move the known state"
                nk = ga.next_known[0]
                out[nk] = min(out.get(nk, ga.cost), ga.cost)
        moves[k] = out
    for k, first in moves.items():
        deadline.check()
        for k1, c1 in first.items():
            for k2, c2 in moves.get(k1, {}).items():
                if k2 == k:
                    continue
                direct = first.get(k2)
                if direct is None or direct > c1 + c2 + 1e-12 * max(1.0, c1 + c2):
                    return (
                        f"two {name} in a row, {c.known_text(k)} -> {c.known_text(k1)} -> "
                        f"{c.known_text(k2)}, cost {c1 + c2:g}, "
                        + ("and no single one" if direct is None else f"against {direct:g} for one")
                    )
    return None
