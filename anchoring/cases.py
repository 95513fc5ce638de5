"""The paper's table of anchoring cases (§3, "Anchoring with Ambiguities").

The anchoring module detects ambiguity from the number of complete (full) and
partial anchoring candidates and from whether the description is definite:

======  ======  =======  =================  ===================  ==========  ======
case    full    partial  definite result    definite action      indef. res  action
======  ======  =======  =================  ===================  ==========  ======
1       0       0        Fail               Search               Fail        Search
2       0       1+       Fail               Observe              Fail        Observe
3       1       0        Ok                 --                   Ok          --
4       1       1+       Ok / Fail          -- / Observe         Ok          --
5       2+      any      Conflict           --                   Ok          --
======  ======  =======  =================  ===================  ==========  ======

Case 4 with a definite description is the one choice in the table: taking the
complete candidate is "Ok", while the *cautious* approach observes the
missing properties of the partial candidates to rule them out ("Fail",
"Observe"). :func:`classify` takes that choice as its ``cautious`` argument.
Case 5 with a definite description cannot be resolved by observing: the
description is insufficient.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import Enum, IntEnum

from anchoring.description import Definiteness
from anchoring.errors import InvalidParameterError

__all__ = ["Case", "CaseOutcome", "RecoveryAction", "Result", "case_of", "classify", "table"]


class Case(IntEnum):
    """The five rows of the paper's table, numbered as in the paper."""

    NO_CANDIDATES = 1
    """No full and no partial candidate."""
    PARTIAL_ONLY = 2
    """No full candidate, one or more partial ones."""
    UNIQUE_FULL = 3
    """Exactly one full candidate and no partial one: the ideal case."""
    FULL_AND_PARTIAL = 4
    """Exactly one full candidate and one or more partial ones."""
    MULTIPLE_FULL = 5
    """Two or more full candidates (any number of partial ones)."""


class Result(Enum):
    """The anchoring result column."""

    OK = "ok"
    FAIL = "fail"
    CONFLICT = "conflict"


class RecoveryAction(Enum):
    """The action column: what the recovery module should do."""

    NONE = "-"
    SEARCH = "search"
    OBSERVE = "observe"


@dataclass(frozen=True, slots=True)
class CaseOutcome:
    """A row of the table applied to one situation."""

    case: Case
    result: Result
    action: RecoveryAction

    @property
    def ok(self) -> bool:
        """True when anchoring may proceed without recovery."""
        return self.result is Result.OK

    def __str__(self) -> str:
        return f"case {int(self.case)}: {self.result.value}, {self.action.value}"


def case_of(n_full: int, n_partial: int) -> Case:
    """The row of the table for ``n_full`` complete and ``n_partial`` partial candidates."""
    if n_full < 0 or n_partial < 0:
        raise InvalidParameterError(
            f"candidate counts must be >= 0, got full={n_full} partial={n_partial}"
        )
    if n_full == 0:
        return Case.NO_CANDIDATES if n_partial == 0 else Case.PARTIAL_ONLY
    if n_full == 1:
        return Case.UNIQUE_FULL if n_partial == 0 else Case.FULL_AND_PARTIAL
    return Case.MULTIPLE_FULL


def classify(
    n_full: int,
    n_partial: int,
    definiteness: Definiteness,
    *,
    cautious: bool = False,
) -> CaseOutcome:
    """Apply the paper's table of cases.

    Parameters
    ----------
    n_full, n_partial : int
        Number of complete and of partial anchoring candidates.
    definiteness : Definiteness
        Whether the description is definite ("the") or indefinite ("a").
    cautious : bool
        Case 4, definite: observe the partial candidates to rule them out
        (``FAIL``/``OBSERVE``) instead of taking the complete one (``OK``).

    Returns
    -------
    CaseOutcome
        The case with its result and recovery action.

    Examples
    --------
    >>> str(classify(0, 2, Definiteness.DEFINITE))
    'case 2: fail, observe'
    >>> str(classify(2, 0, Definiteness.INDEFINITE))
    'case 5: ok, -'
    """
    case = case_of(n_full, n_partial)
    definite = definiteness is Definiteness.DEFINITE
    if case is Case.NO_CANDIDATES:
        return CaseOutcome(case, Result.FAIL, RecoveryAction.SEARCH)
    if case is Case.PARTIAL_ONLY:
        return CaseOutcome(case, Result.FAIL, RecoveryAction.OBSERVE)
    if case is Case.FULL_AND_PARTIAL and definite and cautious:
        return CaseOutcome(case, Result.FAIL, RecoveryAction.OBSERVE)
    if case is Case.MULTIPLE_FULL and definite:
        return CaseOutcome(case, Result.CONFLICT, RecoveryAction.NONE)
    return CaseOutcome(case, Result.OK, RecoveryAction.NONE)


def table(*, cautious: bool = False) -> list[tuple[int, str, str, CaseOutcome, CaseOutcome]]:
    """The whole table as rows ``(case, full, partial, definite, indefinite)``.

    Useful to print the table in a notebook, and to test it row by row.
    """
    counts = {1: (0, 0, "0", "0"), 2: (0, 1, "0", "1+"), 3: (1, 0, "1", "0"),
              4: (1, 1, "1", "1+"), 5: (2, 0, "2+", "any")}  # fmt: skip
    rows = []
    for c, (nf, np_, f, p) in counts.items():
        rows.append(
            (
                c,
                f,
                p,
                classify(nf, np_, Definiteness.DEFINITE, cautious=cautious),
                classify(nf, np_, Definiteness.INDEFINITE, cautious=cautious),
            )
        )
    return rows
