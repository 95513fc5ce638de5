"""Readers for ``ptl-domain`` and ``ptl-problem`` texts (paper §4 syntax).

The texts are read with :func:`anchoring.sexpr.read`, so every node knows its
line and column. Syntax errors raise :class:`~planning.errors.PlanningParseError`
naming the file, line, column and what was expected; a fluent, action or
object that is not declared raises :class:`~planning.errors.UndefinedNameError`,
and a hypothesis with a non-positive weight raises
:class:`~planning.errors.InvalidProblemError`, both with the position too.
See ``docs/planning.md`` for the full syntax.
"""

from __future__ import annotations

import math
from pathlib import Path

from anchoring.errors import ParseError
from anchoring.sexpr import Atom, Node, SList, read, render
from planning.domain import (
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
from planning.errors import (
    InvalidDomainError,
    InvalidProblemError,
    PlanningParseError,
    UndefinedNameError,
)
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
    NumericTerm,
    Or,
    Poss,
    free_variables,
    is_var,
    iter_literals,
)
from planning.problem import BUILTIN_CONSTANTS, Fact, Hypothesis, Problem

__all__ = [
    "load_domain",
    "load_problem",
    "parse_domain",
    "parse_formula",
    "parse_problem",
]

_CONNECTIVES = ("and", "or", "not", "exists", "forall", "nec", "poss", "=")


def _number(text: str) -> float | None:
    try:
        x = float(text)
    except ValueError:
        return None
    return x if math.isfinite(x) else None


class _Reader:
    """Shared helpers: positioned errors and typed accessors."""

    def __init__(self, source: str) -> None:
        self.source = source

    def fail(self, node: Node, message: str) -> PlanningParseError:
        return PlanningParseError(message, self.source, node.line, node.column)

    def where(self, node: Node) -> str:
        return f"{self.source}:{node.line}:{node.column}"

    def slist(self, node: Node, what: str) -> SList:
        if not isinstance(node, SList):
            raise self.fail(node, f"expected {what} (a parenthesized list), found '{render(node)}'")
        return node

    def atom(self, node: Node, what: str) -> str:
        if not isinstance(node, Atom):
            raise self.fail(node, f"expected {what} (an atom), found a list '{render(node)}'")
        return node.text

    def keywords(
        self, items: tuple[Node, ...], allowed: tuple[str, ...], what: str
    ) -> dict[str, Node]:
        out: dict[str, Node] = {}
        i = 0
        while i < len(items):
            key = items[i]
            if not isinstance(key, Atom) or not key.text.startswith(":"):
                raise self.fail(key, f"expected a keyword of {what} ({' '.join(allowed)})")
            if key.text not in allowed:
                raise self.fail(
                    key,
                    f"unknown keyword {key.text} in {what}; expected one of {' '.join(allowed)}",
                )
            if key.text in out:
                raise self.fail(key, f"keyword {key.text} is given twice in {what}")
            if i + 1 >= len(items):
                raise self.fail(key, f"expected a value after {key.text}")
            out[key.text] = items[i + 1]
            i += 2
        return out

    # ----------------------------------------------------------------- formulas
    def formula(self, node: Node) -> Formula:
        if isinstance(node, Atom):
            if node.text in ("true", "t"):
                return Const(True)
            if node.text in ("false", "nil"):
                return Const(False)
            raise self.fail(node, f"expected a formula, found the atom '{node.text}'")
        if not node.items:
            raise self.fail(node, "expected a formula, found '()'")
        head = node.head()
        if head is None:
            raise self.fail(node, "expected a formula: a list starting with a name or connective")
        rest = node.items[1:]
        if head in ("and", "or"):
            items = tuple(self.formula(x) for x in rest)
            return And(items) if head == "and" else Or(items)
        if head in ("not", "nec", "poss"):
            if len(rest) != 1:
                raise self.fail(node, f"expected ({head} FORMULA) with exactly one formula")
            inner = self.formula(rest[0])
            return Not(inner) if head == "not" else Nec(inner) if head == "nec" else Poss(inner)
        if head in ("exists", "forall"):
            if len(rest) != 2:
                raise self.fail(node, f"expected ({head} (?x ...) FORMULA)")
            vs = self.variables(rest[0])
            body = self.formula(rest[1])
            return Exists(vs, body) if head == "exists" else Forall(vs, body)
        if head == "=":
            if len(rest) != 2:
                raise self.fail(node, "expected (= TERM TERM)")
            return Eq(self.atom(rest[0], "a term"), self.atom(rest[1], "a term"))
        return self.literal(node)

    def variables(self, node: Node) -> tuple[str, ...]:
        lst = self.slist(node, "a list of variables (?x ...)")
        out = []
        for v in lst:
            t = self.atom(v, "a variable")
            if not is_var(t):
                raise self.fail(v, f"expected a variable starting with '?', found '{t}'")
            out.append(t)
        return tuple(out)

    def literal(self, node: Node) -> Literal:
        lst = self.slist(node, "a fluent literal (f args = value)")
        texts = [self.atom(x, "a fluent name, argument or value") for x in lst]
        name = texts[0]
        if name in _CONNECTIVES:
            raise self.fail(node, f"'{name}' cannot be used as a fluent name")
        if "=" in texts:
            k = texts.index("=")
            if k == 0 or len(texts) != k + 2:
                raise self.fail(node, "expected (fluent args... = value) with one value after '='")
            return Literal(name, tuple(texts[1:k]), texts[k + 1])
        return Literal(name, tuple(texts[1:]), "t")


# ------------------------------------------------------------------- domains
class _DomainReader(_Reader):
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
            x = _number(node.text)
            if x is None or x < 0:
                raise self.fail(node, f"expected a cost >= 0 or (fluent args), found '{node.text}'")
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
                and _number(x[0].text) is not None
                for x in body
            ]
            if body and all(weighted):
                alts = []
                for x in body:
                    assert isinstance(x, SList)
                    w = _number(self.atom(x[0], "a weight"))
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
    forms = _read(text, source)
    r = _DomainReader(source)
    if len(forms) != 1:
        node = forms[1] if forms else Atom("", 1, 1)
        raise r.fail(node, "expected exactly one (ptl-domain NAME ...) form in the text")
    return r.domain(forms[0])


def _read(text: str, source: str) -> list[Node]:
    try:
        return read(text, source)
    except PlanningParseError:
        raise
    except ParseError as e:
        raise PlanningParseError(e.reason, e.source, e.line, e.column) from None


# ------------------------------------------------------------------- problems
class _ProblemReader(_Reader):
    def __init__(self, source: str, domain: Domain | None) -> None:
        super().__init__(source)
        self.domain = domain
        self.objects: set[str] = set()

    def constant(self, text: str, node: Node) -> None:
        if text in self.objects or text in BUILTIN_CONSTANTS or _number(text) is not None:
            return
        if is_var(text):
            return
        raise UndefinedNameError(
            f"{self.where(node)}: undefined object '{text}'; declare it in :objects",
            "object",
            text,
        )

    def fluent(self, lit: Literal, node: Node) -> None:
        if self.domain is None:
            return
        n = self.domain.arity(lit.fluent)
        if n is None:
            raise UndefinedNameError(
                f"{self.where(node)}: undefined fluent '{lit.fluent}': the domain "
                f"'{self.domain.name}' does not declare it",
                "fluent",
                lit.fluent,
            )
        if n != len(lit.args):
            raise self.fail(node, f"fluent '{lit.fluent}' takes {n} argument(s), found {lit}")

    def fact(self, node: Node) -> Fact:
        lit = self.literal(node)
        self.fluent(lit, node)
        for t in (*lit.args, lit.value):
            if is_var(t):
                raise self.fail(node, f"expected a ground fact, found the variable {t}")
            self.constant(t, node)
        return Fact(lit.fluent, lit.args, lit.value)

    def facts(self, items: tuple[Node, ...]) -> tuple[Fact, ...]:
        out: list[Fact] = []
        seen: dict[tuple[str, tuple[str, ...]], Fact] = {}
        for x in items:
            fc = self.fact(x)
            old = seen.get(fc.key)
            if old is not None and old.value != fc.value:
                raise InvalidProblemError(
                    f"{self.where(x)}: {fc} contradicts {old} given before in the same situation"
                )
            seen[fc.key] = fc
            out.append(fc)
        return tuple(out)

    def problem(self, form: Node) -> Problem:
        lst = self.slist(form, "(ptl-problem NAME ...)")
        if lst.head() != "ptl-problem" or len(lst) < 2:
            raise self.fail(form, "expected (ptl-problem NAME :domain NAME :objects (...) ...)")
        name = self.atom(lst[1], "the problem's name")
        kw = self.keywords(
            lst.items[2:], (":domain", ":objects", ":init", ":hypotheses", ":goal"), "ptl-problem"
        )
        for k in (":domain", ":goal"):
            if k not in kw:
                raise self.fail(form, f"expected {k} in ptl-problem")
        dom = self.atom(kw[":domain"], "the domain's name")
        if self.domain is not None and dom != self.domain.name:
            raise InvalidProblemError(
                f"{self.where(kw[':domain'])}: the problem is written for domain '{dom}', "
                f"but the domain given is '{self.domain.name}'"
            )
        objects: list[str] = []
        if ":objects" in kw:
            for o in self.slist(kw[":objects"], ":objects (name ...)"):
                t = self.atom(o, "an object name")
                if is_var(t) or _number(t) is not None or t in BUILTIN_CONSTANTS:
                    raise self.fail(o, f"expected an object name, found '{t}'")
                if t in self.objects:
                    raise self.fail(o, f"object '{t}' is declared twice")
                self.objects.add(t)
                objects.append(t)
        init = (
            self.facts(self.slist(kw[":init"], ":init (fact ...)").items) if ":init" in kw else ()
        )
        hyps: list[Hypothesis] = []
        if ":hypotheses" in kw:
            for h in self.slist(kw[":hypotheses"], ":hypotheses ((weight fact ...) ...)"):
                hyps.append(self.hypothesis(h, len(hyps)))
        if not hyps:
            hyps.append(Hypothesis(1.0, (), "h1"))
        goal_node = kw[":goal"]
        goal = self.formula(goal_node)
        for lit in iter_literals(goal):
            self.fluent(lit, goal_node)
            for t in (*lit.args, lit.value):
                self.constant(t, goal_node)
        free = sorted(free_variables(goal))
        if free:
            raise self.fail(goal_node, f"expected a closed goal; variable {free[0]} is not bound")
        return Problem(name, dom, tuple(objects), init, tuple(hyps), goal, self.source)

    def hypothesis(self, node: Node, index: int) -> Hypothesis:
        hl = self.slist(node, "a hypothesis (weight fact ...)")
        items = list(hl.items)
        name = f"h{index + 1}"
        if items and isinstance(items[0], Atom) and _number(items[0].text) is None:
            name = items.pop(0).text  # type: ignore[union-attr]
        if not items or not isinstance(items[0], Atom):
            raise self.fail(node, "expected a hypothesis ([name] weight fact ...) with a weight")
        w = _number(items[0].text)
        if w is None:
            raise self.fail(items[0], f"expected a weight (a number), found '{items[0].text}'")
        if w <= 0:
            raise InvalidProblemError(
                f"{self.where(items[0])}: hypothesis {name} has weight {w:g}; "
                "weights must be > 0 (leave impossible hypotheses out)"
            )
        return Hypothesis(w, self.facts(tuple(items[1:])), name)


def parse_problem(text: str, source: str = "<string>", domain: Domain | None = None) -> Problem:
    """Parse a ``(ptl-problem NAME ...)`` text.

    Parameters
    ----------
    text : str
        The problem text.
    source : str
        The file name used in error messages.
    domain : Domain, optional
        When given, fluents are checked against its declarations and its name
        against ``:domain``.

    Returns
    -------
    Problem

    Raises
    ------
    PlanningParseError, UndefinedNameError, InvalidProblemError
        Each message starts with ``file:line:column``.
    """
    forms = _read(text, source)
    r = _ProblemReader(source, domain)
    if len(forms) != 1:
        node = forms[1] if forms else Atom("", 1, 1)
        raise r.fail(node, "expected exactly one (ptl-problem NAME ...) form in the text")
    return r.problem(forms[0])


def parse_formula(text: str, source: str = "<string>") -> Formula:
    """Parse one formula (no declaration checks)."""
    forms = _read(text, source)
    r = _Reader(source)
    if len(forms) != 1:
        node = forms[1] if forms else Atom("", 1, 1)
        raise r.fail(node, "expected exactly one formula")
    return r.formula(forms[0])


def load_domain(path: str | Path) -> Domain:
    """Read and parse a domain file."""
    p = Path(path)
    return parse_domain(_text(p), str(p))


def load_problem(path: str | Path, domain: Domain | None = None) -> Problem:
    """Read and parse a problem file (checked against ``domain`` when given)."""
    p = Path(path)
    return parse_problem(_text(p), str(p), domain)


def _text(p: Path) -> str:
    try:
        return p.read_text(encoding="utf-8")
    except OSError as e:
        raise PlanningParseError(f"cannot read the file: {e.strerror}", str(p), 0, 0) from None
    except UnicodeDecodeError:
        raise PlanningParseError("expected a UTF-8 text file", str(p), 0, 0) from None
