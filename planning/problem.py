"""Planning problems: objects, initial facts, weighted hypotheses and a goal.

Paper §4, "Formulating the initial situations and goals". The initial belief
state is a set of hypotheses, each a situation with a weight: the facts in
``:init`` hold in every hypothesis and each hypothesis adds its own facts,
such as ``(mark pi2 = t) (mark-visible-from pi2 = r1_2) (anchor g1 = pi1)``.
Weights are normalized (to sum 1 for probabilities, to maximum 1 for
possibility degrees). A fluent with no value in a situation has the value
``f`` (closed world), so ``(anchor g1 = f)`` holds where no anchor is given.

The goal is a belief-level formula, e.g. ``(exists (?x) (nec (anchor g1 = ?x)))``
or, for case 1, ``(exists (?x) (nec (visible-from s = ?x)))``.

Problems come from ``ptl-problem`` files (:func:`planning.parser.parse_problem`)
or are built directly (the belief package builds the same values from an
ambiguous anchoring situation).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

from belief.worlds import FluentKey, WorldTable
from planning.formulas import Formula, literal_text

__all__ = [
    "BUILTIN_CONSTANTS",
    "Fact",
    "Hypothesis",
    "Problem",
    "format_problem",
    "problem_from_worlds",
]

BUILTIN_CONSTANTS = ("t", "f")
"""Constants every problem knows: the truth values (``f`` also means "no object")."""


@dataclass(frozen=True, slots=True)
class Fact:
    """A ground fluent value ``(fluent args = value)`` (a number for numeric fluents)."""

    fluent: str
    args: tuple[str, ...]
    value: str

    @property
    def key(self) -> tuple[str, tuple[str, ...]]:
        """The fluent instance ``(fluent, args)``."""
        return (self.fluent, self.args)

    def __str__(self) -> str:
        return literal_text(self.fluent, self.args, self.value)


@dataclass(frozen=True, slots=True)
class Hypothesis:
    """A weighted situation of the initial belief state."""

    weight: float
    facts: tuple[Fact, ...]
    name: str = ""


@dataclass(frozen=True, slots=True)
class Problem:
    """A ``ptl-problem``.

    Attributes
    ----------
    name, domain : str
        The problem's name and the name of the domain it is written for.
    objects : tuple of str
        Declared objects, in declaration order (ties are broken by it).
    init : tuple of Fact
        Facts true in every hypothesis.
    hypotheses : tuple of Hypothesis
        The weighted situations (at least one; one empty hypothesis when the
        file gives none).
    goal : Formula
        The belief-level goal.
    """

    name: str
    domain: str
    objects: tuple[str, ...]
    init: tuple[Fact, ...]
    hypotheses: tuple[Hypothesis, ...]
    goal: Formula
    source: str = field(default="<string>", compare=False)

    def constants(self) -> tuple[str, ...]:
        """Objects then the built-in constants, in order: the range of quantified variables."""
        return tuple(dict.fromkeys((*self.objects, *BUILTIN_CONSTANTS)))


def problem_from_worlds(
    name: str,
    table: WorldTable,
    known: Mapping[FluentKey, str],
    objects: Sequence[str],
    goal: Formula,
    domain: str = "anchoring",
) -> Problem:
    """Wrap weighted worlds (as the belief package formulates them) into a :class:`Problem`.

    Paper §4, "Formulating the initial situations and goals": ``belief/``
    builds the hypotheses of an ambiguous situation as a
    :class:`belief.worlds.WorldTable` (it never imports ``planning``); this
    gives the same problem a ``ptl-problem`` file would.

    Parameters
    ----------
    name : str
    table : WorldTable
        The hypotheses: hidden-fluent values and weights.
    known : mapping FluentKey -> str
        Facts true in every hypothesis (robot place, places, distances, percepts, symbols).
    objects : sequence of str
        Declared objects (their order breaks ties).
    goal : Formula
        E.g. ``parse_formula("(exists (?x) (nec (anchor g1 = ?x)))")``.
    domain : str
        The domain's name.
    """
    init = tuple(Fact(k[0], k[1], v) for k, v in known.items())
    hyps = tuple(
        Hypothesis(
            float(table.prior[w]),
            tuple(Fact(k[0], k[1], v) for k, v in table.situation(w).items()),
            table.names[w],
        )
        for w in range(table.n_worlds)
    )
    return Problem(name, domain, tuple(objects), init, hyps, goal, "<worlds>")


def format_problem(problem: Problem) -> str:
    """The ``ptl-problem`` text of a problem, for files, reports and replay.

    ``parse_problem(format_problem(p), domain=d) == p`` for every valid
    problem (weights print with ``repr``, so they read back exactly); the
    recovery loop builds its problems as values and never parses this text.
    """
    objects = " ".join(problem.objects)
    init = " ".join(str(f) for f in problem.init)
    hyps = " ".join(
        "("
        + " ".join([*([h.name] if h.name else []), repr(float(h.weight)), *map(str, h.facts)])
        + ")"
        for h in problem.hypotheses
    )
    return (
        f"(ptl-problem {problem.name}\n"
        f"  :domain {problem.domain}\n"
        f"  :objects ({objects})\n"
        f"  :init ({init})\n"
        f"  :hypotheses ({hyps})\n"
        f"  :goal {problem.goal})\n"
    )
