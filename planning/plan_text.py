"""Printing conditional plans in the paper's form, and parsing them back.

Paper §4, the printed plan::

    ((move r1_2) (look-at pi2)
     (cond
      ((mark! pi2 = f) (move r1_3) (look-at pi2) ...)
      ((mark! pi2 = t) (anchor g1 pi1) :success)))

A plan is a list of actions followed by ``(cond clause ...)`` or by a leaf
keyword ``:success`` / ``:fail``; each clause starts with the observations
``(name args = value)`` that select it (they contain ``=``, actions do not),
printed from and read into :class:`belief.observation.Observation` values.
:func:`parse_plan` of :func:`format_plan`'s text gives an equal plan.
"""

from __future__ import annotations

from anchoring.errors import ParseError
from anchoring.sexpr import Atom, Node, SList, read
from belief.errors import BeliefError
from belief.observation import Observation
from planning.domain import Domain
from planning.errors import PlanningParseError, UndefinedNameError
from planning.plan import Branch, ConditionalPlan

__all__ = ["format_plan", "parse_plan"]


def _act(a: tuple[str, ...]) -> str:
    return "(" + " ".join(a) + ")"


def _obs(observations: tuple[Observation, ...]) -> list[str]:
    return [str(o) for o in observations]


def format_plan(plan: ConditionalPlan, pretty: bool = True) -> str:
    """The plan in the paper's syntax.

    Parameters
    ----------
    plan : ConditionalPlan
    pretty : bool
        Lay the plan out on several lines as the paper prints it (each
        ``cond`` and each clause on its own line); otherwise one line.
    """
    if not pretty:
        return _one(plan, [])
    return "\n".join(_lines(plan, [], 0))


def _one(plan: ConditionalPlan, head: list[str]) -> str:
    """The plan on one line (iterative: a plan may be hundreds of branches deep)."""
    out: list[str] = []
    todo: list[str | tuple[ConditionalPlan, list[str]]] = [(plan, head)]
    while todo:
        item = todo.pop()
        if isinstance(item, str):
            out.append(item)
            continue
        p, h = item
        items = [*h, *(_act(a) for a in p.actions)]
        lead = "(" + " ".join(items) + (" " if items else "")
        if p.is_leaf:
            out.append(f"{lead}:{p.outcome})")
            continue
        out.append(lead + "(cond ")
        todo.append("))")
        for i in reversed(range(len(p.branches))):
            b = p.branches[i]
            todo.append((b.plan, _obs(b.observations)))
            if i:
                todo.append(" ")
    return "".join(out)


def _lines(plan: ConditionalPlan, head: list[str], col: int) -> list[str]:
    """The plan laid out as the paper prints it (iterative)."""
    lines: list[str] = []
    todo: list[tuple[ConditionalPlan, list[str], int, str] | None] = [(plan, head, col, "")]
    while todo:
        item = todo.pop()
        if item is None:  # a cond's last clause is done: close it and its plan
            lines[-1] += "))"
            continue
        p, h, c, indent = item
        items = [*h, *(_act(a) for a in p.actions)]
        if p.is_leaf:
            lines.append(indent + "(" + " ".join([*items, f":{p.outcome}"]) + ")")
            continue
        lines.append(indent + "(" + " ".join(items))
        lines.append(" " * (c + 1) + "(cond")
        todo.append(None)
        for b in reversed(p.branches):
            todo.append((b.plan, _obs(b.observations), c + 2, " " * (c + 2)))
    return lines


def parse_plan(
    text: str, source: str = "<string>", domain: Domain | None = None
) -> ConditionalPlan:
    """Parse a plan printed by :func:`format_plan` (or written by hand).

    Parameters
    ----------
    text : str
    source : str
        The file name for error messages.
    domain : Domain, optional
        When given, action names and arities are checked against it.

    Raises
    ------
    PlanningParseError
        With the file, line and column and what was expected.
    UndefinedNameError
        An action the domain does not define.
    """
    try:
        forms = read(text, source)
    except ParseError as e:
        raise PlanningParseError(e.reason, e.source, e.line, e.column) from None
    if len(forms) != 1:
        node = forms[1] if forms else Atom("", 1, 1)
        raise PlanningParseError(
            "expected exactly one plan ((action ...) ...)", source, node.line, node.column
        )
    top = forms[0]
    if not isinstance(top, SList):
        raise PlanningParseError("expected a plan: a list of actions", source, top.line, top.column)
    return _Reader(source, domain).sequence(top, list(top.items))


class _Reader:
    def __init__(self, source: str, domain: Domain | None) -> None:
        self.source = source
        self.domain = domain

    def fail(self, node: Node, msg: str) -> PlanningParseError:
        return PlanningParseError(msg, self.source, node.line, node.column)

    def sequence(self, owner: Node, items: list[Node]) -> ConditionalPlan:
        """The plan ``items`` spell, read without recursion (any depth the reader gives).

        The nodes are checked in the order a recursive reader would visit them
        (each clause's observations, then its plan, then the next clause), so
        the first error is the one reported; the plans are then built bottom up.
        """
        # shells[i] = (actions, outcome, clause count); links[i] = (parent, slot, observations)
        Link = tuple[int, int, tuple[Observation, ...]]
        shells: list[tuple[tuple[tuple[str, ...], ...], str | None, int]] = []
        links: list[Link | None] = []
        todo: list[tuple[Node, Link | None]] = [(owner, None)]
        while todo:
            node, link = todo.pop()
            its = items
            if link is not None:  # a clause: a list, its observations first
                if not isinstance(node, SList):
                    raise self.fail(node, "expected a clause ((obs ... = v) action ... :success)")
                its, obs = self.observations(node, list(node.items))
                link = (link[0], link[1], obs)
            actions, outcome, clauses = self.level(node, its)
            index = len(shells)
            shells.append((actions, outcome, len(clauses)))
            links.append(link)
            todo.extend((clauses[s], (index, s, ())) for s in range(len(clauses) - 1, -1, -1))
        kids: list[list[Branch]] = [[] for _ in shells]
        plan = ConditionalPlan()
        for i in range(len(shells) - 1, -1, -1):  # children come after their parent
            actions, outcome, _ = shells[i]
            plan = ConditionalPlan(actions, tuple(reversed(kids[i])), outcome)
            kids[i] = []
            link = links[i]
            if link is not None:
                kids[link[0]].append(Branch(link[2], plan))
        return plan

    def level(
        self, owner: Node, items: list[Node]
    ) -> tuple[tuple[tuple[str, ...], ...], str | None, tuple[Node, ...]]:
        """One plan's actions and its leaf outcome or its ``cond``'s clause nodes."""
        actions: list[tuple[str, ...]] = []
        for i, x in enumerate(items):
            last = i == len(items) - 1
            if isinstance(x, Atom):
                if x.text in (":success", ":fail"):
                    if not last:
                        raise self.fail(items[i + 1], f"expected nothing after {x.text}")
                    return tuple(actions), x.text[1:], ()
                raise self.fail(
                    x, f"expected an action, (cond ...), :success or :fail, found '{x.text}'"
                )
            if x.head() == "cond":
                if not last:
                    raise self.fail(items[i + 1], "expected nothing after (cond ...)")
                if len(x.items) < 2:
                    raise self.fail(x, "expected at least one clause in (cond ...)")
                return tuple(actions), None, x.items[1:]
            actions.append(self.action(x))
        raise self.fail(owner, "expected the plan to end with (cond ...), :success or :fail")

    def action(self, x: SList) -> tuple[str, ...]:
        texts = []
        for t in x.items:
            if not isinstance(t, Atom):
                raise self.fail(t, "expected an action (name args ...) of atoms")
            texts.append(t.text)
        if not texts or "=" in texts:
            raise self.fail(x, "expected an action (name args ...); observations start a clause")
        if self.domain is not None:
            a = self.domain.action(texts[0])
            if a is None:
                raise UndefinedNameError(
                    f"{self.source}:{x.line}:{x.column}: undefined action '{texts[0]}'",
                    "action",
                    texts[0],
                )
            if len(a.params) != len(texts) - 1:
                raise self.fail(x, f"action '{a.name}' takes {len(a.params)} argument(s)")
        return tuple(texts)

    def observations(
        self, c: Node, items: list[Node]
    ) -> tuple[list[Node], tuple[Observation, ...]]:
        """A clause's leading observations, and the items after them."""
        obs: list[Observation] = []
        items = list(items)
        while items:
            head = items[0]
            if not (
                isinstance(head, SList)
                and any(isinstance(t, Atom) and t.text == "=" for t in head.items)
            ):
                break
            obs.append(self.observation(head))
            items.pop(0)
        if not obs:
            raise self.fail(
                c, "expected a clause starting with its observation (name args = value)"
            )
        return items, tuple(obs)

    def observation(self, x: SList) -> Observation:
        """One clause observation ``(name args = value)``, read from its nodes."""
        parts: list[str] = []
        for t in x.items:
            if not isinstance(t, Atom):
                raise self.fail(t, "expected an observation (name args = value) of atoms")
            parts.append(t.text)
        if len(parts) < 3 or parts[-2] != "=" or parts.count("=") != 1:
            raise self.fail(x, "expected an observation (name args = value)")
        try:
            return Observation(parts[0], tuple(parts[1:-2]), parts[-1])
        except BeliefError as e:
            raise self.fail(x, f"expected an observation (name args = value): {e}") from None
