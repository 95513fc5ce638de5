"""The reader of ``ptl-domain`` texts: fluent declarations, actions and control rules (paper §4).

Syntax errors raise :class:`~planning.errors.PlanningParseError` naming the
file, line, column and what was expected; an undeclared fluent or action
raises :class:`~planning.errors.UndefinedNameError` with the position. See
``docs/planning.md`` for the syntax.
"""

from __future__ import annotations

from pathlib import Path

from anchoring.sexpr import Atom, Node, SList, render
from planning.domain import (
    MAX_COST,
    ActionSchema,
    Alternative,
    Assign,
    ControlRule,
    Domain,
    Effect,
    Generator,
    HistoryAtom,
    Observe,
    ResultClause,
)
from planning.errors import InvalidDomainError, UndefinedNameError
from planning.formulas import (
    And,
    Const,
    Formula,
    Literal,
    NumericTerm,
    free_variables,
    is_var,
    iter_literals,
)
from planning.problem import BUILTIN_CONSTANTS
from planning.reader import Reader, number, read_forms, read_text

__all__ = ["load_domain", "parse_domain"]


# ------------------------------------------------------------------- domains
class _DomainReader(Reader):
    def __init__(self, source: str) -> None:
        super().__init__(source)
        self.fluents: dict[str, int] = {}

    def check_literal(self, lit: Literal, node: Node, scope: set[str]) -> None:
        n = self.fluents.get(lit.fluent)
        if n is None:
            raise UndefinedNameError(
                f"{self.where(node)}: undefined fluent '{lit.fluent}' in {lit}; "
                "declare it in (:fluents ...)",
                "fluent",
                lit.fluent,
            )
        if n != len(lit.args):
            raise self.fail(node, f"fluent '{lit.fluent}' takes {n} argument(s), found {lit}")

    def check_formula(self, f: Formula, node: Node, scope: set[str], what: str) -> None:
        for lit in iter_literals(f):
            self.check_literal(lit, node, scope)
        unbound = sorted(free_variables(f) - scope)
        if unbound:
            raise self.fail(node, f"variable {unbound[0]} in {what} is not bound here")

    def domain(self, form: Node) -> Domain:
        lst = self.slist(form, "(ptl-domain NAME ...)")
        if lst.head() != "ptl-domain" or len(lst) < 2:
            raise self.fail(form, "expected (ptl-domain NAME (:fluents ...) (ptl-action ...) ...)")
        name = self.atom(lst[1], "the domain's name")
        actions: list[ActionSchema] = []
        controls: list[ControlRule] = []
        pending_controls: list[SList] = []
        for item in lst.items[2:]:
            it = self.slist(item, "(:fluents ...), (ptl-action ...) or (ptl-control ...)")
            head = it.head()
            if head == ":fluents":
                for decl in it.items[1:]:
                    d = self.slist(decl, "a fluent declaration (name ?arg ...)")
                    texts = [self.atom(x, "a fluent name or argument") for x in d]
                    if not texts:
                        raise self.fail(decl, "expected a fluent declaration (name ?arg ...)")
                    self.fluents[texts[0]] = len(texts) - 1
            elif head == "ptl-action":
                actions.append(self.action(it, len(actions)))
            elif head == "ptl-control":
                pending_controls.append(it)
            else:
                raise self.fail(
                    it, "expected (:fluents ...), (ptl-action ...) or (ptl-control ...)"
                )
        names = [a.name for a in actions]
        for a, node in zip(actions, lst.items[2:], strict=False):
            if names.count(a.name) > 1:
                raise self.fail(node, f"action '{a.name}' is defined twice")
        for c in pending_controls:
            controls.append(self.control(c, {a.name: a for a in actions}))
        if not actions:
            raise self.fail(form, "expected at least one (ptl-action ...) in the domain")
        return Domain(
            name, tuple(self.fluents.items()), tuple(actions), tuple(controls), self.source
        )

    def action(self, node: SList, index: int) -> ActionSchema:
        kw = self.keywords(
            node.items[1:],
            (":name", ":precond", ":results", ":cost", ":execute", ":decision", ":fail-when"),
            "ptl-action",
        )
        if ":name" not in kw:
            raise self.fail(node, "expected :name (action ?param ...) in ptl-action")
        nm = self.slist(kw[":name"], ":name (action ?param ...)")
        texts = [self.atom(x, "an action name or parameter") for x in nm]
        if not texts:
            raise self.fail(nm, "expected :name (action ?param ...)")
        name, params = texts[0], tuple(texts[1:])
        for p, pn in zip(params, nm.items[1:], strict=True):
            if not is_var(p):
                raise self.fail(pn, f"expected a parameter starting with '?', found '{p}'")
        scope: set[str] = set()
        gens: list[Generator] = []
        if ":precond" in kw:
            for g in self.slist(kw[":precond"], ":precond (((?vars) formula) ...)"):
                gl = self.slist(g, "a precondition ((?vars) formula)")
                if len(gl) != 2:
                    raise self.fail(g, "expected a precondition ((?vars) formula)")
                vs = self.variables(gl[0])
                scope |= set(vs)
                f = self.formula(gl[1])
                self.check_formula(f, gl[1], scope, f"the precondition of {name}")
                gens.append(Generator(vs, f))
        missing = [p for p in params if p not in scope]
        if missing:
            raise InvalidDomainError(
                f"{self.where(nm)}: parameter {missing[0]} of action '{name}' is not bound "
                "by any :precond generator ((?vars) formula)"
            )
        results = self.results(kw[":results"], scope, name) if ":results" in kw else ()
        cost = NumericTerm(number=1.0)
        if ":cost" in kw:
            cost = self.cost(kw[":cost"], scope)
        execute: tuple[str, ...] = ()
        if ":execute" in kw:
            execute = tuple(render(x) for x in self.slist(kw[":execute"], ":execute (task ...)"))
        decision = False
        if ":decision" in kw:
            d = self.atom(kw[":decision"], ":decision t or f")
            if d not in BUILTIN_CONSTANTS:
                raise self.fail(kw[":decision"], "expected :decision t or :decision f")
            decision = d == "t"
        fail_when: Formula = Const(False)
        if ":fail-when" in kw:
            fail_when = self.formula(kw[":fail-when"])
            self.check_formula(fail_when, kw[":fail-when"], scope, f":fail-when of {name}")
        return ActionSchema(
            name, params, tuple(gens), results, cost, execute, decision, fail_when, index
        )

    def cost(self, node: Node, scope: set[str]) -> NumericTerm:
        if isinstance(node, Atom):
            x = number(node.text)
            if x is None or x < 0:
                raise self.fail(node, f"expected a cost >= 0 or (fluent args), found '{node.text}'")
            if x > MAX_COST:
                raise InvalidDomainError(
                    f"{self.where(node)}: the cost {node.text} is larger than {MAX_COST:g}, "
                    "the largest cost the planner can add up without overflow"
                )
            return NumericTerm(number=x)
        texts = [self.atom(x, "a numeric fluent or argument") for x in node]
        if not texts:
            raise self.fail(node, "expected a cost: a number or (fluent args)")
        lit = Literal(texts[0], tuple(texts[1:]), "?cost")
        self.check_formula(lit, node, scope | {"?cost"}, "the cost")
        return NumericTerm(fluent=texts[0], args=tuple(texts[1:]))

    def results(self, node: Node, scope: set[str], name: str) -> tuple[ResultClause, ...]:
        lst = self.slist(node, ":results (cond (condition effect ...) ...)")
        if lst.head() != "cond":
            return (ResultClause(Const(True), (Alternative(1.0, self.effects(lst.items, scope)),)),)
        out = []
        for c in lst.items[1:]:
            cl = self.slist(c, "a result clause (condition effect ...)")
            if not cl.items:
                raise self.fail(c, "expected a result clause (condition effect ...)")
            head = cl[0]
            cvars: tuple[str, ...] = ()
            if isinstance(head, SList) and head.items and isinstance(head[0], SList):
                if len(head) != 2:
                    raise self.fail(head, "expected a generator condition ((?vars) formula)")
                cvars = self.variables(head[0])
                head = head[1]
            cond = self.formula(head)
            cscope = scope | set(cvars)
            self.check_formula(cond, head, cscope, f"a result condition of {name}")
            body = cl.items[1:]
            weighted = [
                isinstance(x, SList)
                and x.items
                and isinstance(x[0], Atom)
                and number(x[0].text) is not None
                for x in body
            ]
            if body and all(weighted):
                alts = []
                for x in body:
                    assert isinstance(x, SList)
                    w = number(self.atom(x[0], "a weight"))
                    assert w is not None
                    if w <= 0:
                        raise self.fail(x[0], f"expected a weight > 0, found {w:g}")
                    alts.append(Alternative(w, self.effects(x.items[1:], cscope)))
                total = sum(a.weight for a in alts)
                if abs(total - 1.0) > 1e-6:
                    raise self.fail(
                        c, f"expected alternative weights summing to 1, found {total:g}"
                    )
                out.append(ResultClause(cond, tuple(alts), cvars))
            elif any(weighted):
                raise self.fail(c, "expected either effects or weighted alternatives, not both")
            else:
                alt = Alternative(1.0, self.effects(body, cscope))
                out.append(ResultClause(cond, (alt,), cvars))
        return tuple(out)

    def effects(self, items: tuple[Node, ...], scope: set[str]) -> tuple[Effect, ...]:
        out: list[Effect] = []
        for x in items:
            xl = self.slist(x, "an effect (fluent args = value) or (obs (name args = value))")
            if xl.head() == "obs":
                for o in xl.items[1:]:
                    lit = self.literal(o)
                    unbound = sorted(free_variables(lit) - scope)
                    if unbound:
                        raise self.fail(o, f"variable {unbound[0]} in an observation is not bound")
                    out.append(Observe(lit.fluent, lit.args, lit.value))
                if len(xl) < 2:
                    raise self.fail(x, "expected (obs (name args = value) ...)")
            else:
                lit = self.literal(xl)
                self.check_formula(lit, xl, scope, "an effect")
                out.append(Assign(lit.fluent, lit.args, lit.value))
        return tuple(out)

    def pattern(self, node: Node, actions: dict[str, ActionSchema]) -> tuple[str, tuple[str, ...]]:
        lst = self.slist(node, "an action pattern (action args ...)")
        texts = [self.atom(x, "an action name or argument") for x in lst]
        if not texts:
            raise self.fail(node, "expected an action pattern (action args ...)")
        a = actions.get(texts[0])
        if a is None:
            raise UndefinedNameError(
                f"{self.where(node)}: undefined action '{texts[0]}' in a control rule",
                "action",
                texts[0],
            )
        if len(texts) - 1 != len(a.params):
            raise self.fail(node, f"action '{a.name}' takes {len(a.params)} argument(s)")
        return texts[0], tuple(texts[1:])

    def control(self, node: SList, actions: dict[str, ActionSchema]) -> ControlRule:
        kw = self.keywords(node.items[1:], (":name", ":forbid", ":when"), "ptl-control")
        if ":forbid" not in kw:
            raise self.fail(node, "expected :forbid (action args ...) in ptl-control")
        name = self.atom(kw[":name"], "the rule's name") if ":name" in kw else "rule"
        act, args = self.pattern(kw[":forbid"], actions)
        scope = {a for a in args if is_var(a)}
        hist: list[HistoryAtom] = []
        forms: list[Formula] = []
        if ":when" in kw:
            for c in self.slist(kw[":when"], ":when (condition ...)"):
                cl = self.slist(c, "a condition (last (action ...)), (since-obs (action ...)) or F")
                if cl.head() in ("last", "since-obs"):
                    if len(cl) != 2:
                        raise self.fail(c, f"expected ({cl.head()} (action args ...))")
                    a2, args2 = self.pattern(cl[1], actions)
                    scope |= {a for a in args2 if is_var(a)}
                    hist.append(HistoryAtom(str(cl.head()), a2, args2))
                else:
                    f = self.formula(cl)
                    self.check_formula(f, cl, scope, f"control rule {name}")
                    forms.append(f)
        formula: Formula = (
            Const(True) if not forms else forms[0] if len(forms) == 1 else And(tuple(forms))
        )
        return ControlRule(name, act, args, tuple(hist), formula)


def parse_domain(text: str, source: str = "<string>") -> Domain:
    """Parse a ``(ptl-domain NAME ...)`` text.

    Parameters
    ----------
    text : str
        The domain text.
    source : str
        The file name used in error messages.

    Returns
    -------
    Domain

    Raises
    ------
    PlanningParseError
        On any syntax error (file, line, column, what was expected).
    UndefinedNameError
        A fluent or action used but not declared.
    InvalidDomainError
        An action parameter no precondition binds.
    """
    forms = read_forms(text, source)
    r = _DomainReader(source)
    if len(forms) != 1:
        node = forms[1] if forms else Atom("", 1, 1)
        raise r.fail(node, "expected exactly one (ptl-domain NAME ...) form in the text")
    return r.domain(forms[0])


def load_domain(path: str | Path) -> Domain:
    """Read and parse a domain file."""
    p = Path(path)
    return parse_domain(read_text(p), str(p))
