"""Readers for ``ptl-problem`` texts and formulas; domains come from :mod:`planning.domain_parser`.

Paper §4 syntax. The texts are read with :func:`anchoring.sexpr.read`, so every node knows its
line and column. Syntax errors raise :class:`~planning.errors.PlanningParseError` naming the
file, line, column and what was expected; a fluent or object that is not declared raises
:class:`~planning.errors.UndefinedNameError`, and a hypothesis with a non-positive weight
raises :class:`~planning.errors.InvalidProblemError`, both with the position too.
See ``docs/planning.md`` for the full syntax.
"""

from __future__ import annotations

from pathlib import Path

from anchoring.sexpr import Atom, Node
from planning.domain import Domain
from planning.domain_parser import load_domain, parse_domain
from planning.errors import InvalidProblemError, UndefinedNameError
from planning.formulas import Formula, Literal, free_variables, is_var, iter_literals
from planning.problem import BUILTIN_CONSTANTS, Fact, Hypothesis, Problem
from planning.reader import Reader, number, read_forms, read_text

__all__ = [
    "load_domain",
    "load_problem",
    "parse_domain",
    "parse_formula",
    "parse_problem",
]


# ------------------------------------------------------------------- problems
class _ProblemReader(Reader):
    def __init__(self, source: str, domain: Domain | None) -> None:
        super().__init__(source)
        self.domain = domain
        self.objects: set[str] = set()

    def constant(self, text: str, node: Node) -> None:
        if text in self.objects or text in BUILTIN_CONSTANTS or number(text) is not None:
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
                if is_var(t) or number(t) is not None or t in BUILTIN_CONSTANTS:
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
        if items and isinstance(items[0], Atom) and number(items[0].text) is None:
            name = items.pop(0).text  # type: ignore[union-attr]
        if not items or not isinstance(items[0], Atom):
            raise self.fail(node, "expected a hypothesis ([name] weight fact ...) with a weight")
        w = number(items[0].text)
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
    forms = read_forms(text, source)
    r = _ProblemReader(source, domain)
    if len(forms) != 1:
        node = forms[1] if forms else Atom("", 1, 1)
        raise r.fail(node, "expected exactly one (ptl-problem NAME ...) form in the text")
    return r.problem(forms[0])


def parse_formula(text: str, source: str = "<string>") -> Formula:
    """Parse one formula (no declaration checks)."""
    forms = read_forms(text, source)
    r = Reader(source)
    if len(forms) != 1:
        node = forms[1] if forms else Atom("", 1, 1)
        raise r.fail(node, "expected exactly one formula")
    return r.formula(forms[0])


def load_problem(path: str | Path, domain: Domain | None = None) -> Problem:
    """Read and parse a problem file (checked against ``domain`` when given)."""
    p = Path(path)
    return parse_problem(read_text(p), str(p), domain)
