"""Every row of the paper's table of cases (§3), definite and indefinite."""

from __future__ import annotations

import pytest

from anchoring import Case, Definiteness, RecoveryAction, Result, case_of, classify
from anchoring.cases import table

D, IND = Definiteness.DEFINITE, Definiteness.INDEFINITE
OK, FAIL, CONFLICT = Result.OK, Result.FAIL, Result.CONFLICT
NONE, SEARCH, OBSERVE = RecoveryAction.NONE, RecoveryAction.SEARCH, RecoveryAction.OBSERVE

# (full, partial, case, definite result/action, indefinite result/action) straight from the paper
ROWS = [
    (0, 0, 1, (FAIL, SEARCH), (FAIL, SEARCH)),
    (0, 1, 2, (FAIL, OBSERVE), (FAIL, OBSERVE)),
    (0, 4, 2, (FAIL, OBSERVE), (FAIL, OBSERVE)),
    (1, 0, 3, (OK, NONE), (OK, NONE)),
    (1, 1, 4, (OK, NONE), (OK, NONE)),
    (1, 3, 4, (OK, NONE), (OK, NONE)),
    (2, 0, 5, (CONFLICT, NONE), (OK, NONE)),
    (3, 2, 5, (CONFLICT, NONE), (OK, NONE)),
]


@pytest.mark.parametrize(("full", "partial", "case", "definite", "indefinite"), ROWS)
def test_row(full: int, partial: int, case: int, definite: tuple, indefinite: tuple) -> None:
    assert case_of(full, partial) is Case(case)
    d = classify(full, partial, D)
    i = classify(full, partial, IND)
    assert (d.case, d.result, d.action) == (Case(case), *definite)
    assert (i.case, i.result, i.action) == (Case(case), *indefinite)


def test_case_4_cautious_observes_the_partial_candidates() -> None:
    out = classify(1, 2, D, cautious=True)
    assert (out.case, out.result, out.action) == (Case.FULL_AND_PARTIAL, FAIL, OBSERVE)
    # cautiousness changes nothing for indefinite descriptions, nor for other rows
    assert classify(1, 2, IND, cautious=True).result is OK
    for full, partial, _, definite, _ in ROWS:
        if case_of(full, partial) is not Case.FULL_AND_PARTIAL:
            out = classify(full, partial, D, cautious=True)
            assert (out.result, out.action) == definite


def test_negative_counts_are_rejected() -> None:
    with pytest.raises(ValueError, match=">= 0"):
        case_of(-1, 0)


def test_table_lists_the_five_rows() -> None:
    rows = table()
    assert [r[0] for r in rows] == [1, 2, 3, 4, 5]
    assert str(rows[4][3]) == "case 5: conflict, -"
    assert str(rows[0][4]) == "case 1: fail, search"
    assert table(cautious=True)[3][3].action is OBSERVE
